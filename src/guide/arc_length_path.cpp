// Arc-length reparametrisation of the swing-leg path (docs/design.md, "Virtual guide").
#include "exorehab/guide/arc_length_path.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exorehab::guide {
namespace {

// Five-point Gauss-Legendre rule on [0, 1]: nodes and weights.
constexpr std::array<double, 5> kGaussNodes = {
    0.5 * (1.0 - 0.9061798459386640), 0.5 * (1.0 - 0.5384693101056831), 0.5,
    0.5 * (1.0 + 0.5384693101056831), 0.5 * (1.0 + 0.9061798459386640)};
constexpr std::array<double, 5> kGaussWeights = {0.5 * 0.2369268850561891, 0.5 * 0.4786286704993665,
                                                 0.5 * 0.5688888888888889, 0.5 * 0.4786286704993665,
                                                 0.5 * 0.2369268850561891};

// Inversion of s on one interval: stop when the residual is below this fraction of the
// interval's arc length, or the bracket below this fraction of the sample period.
constexpr double kArcTolerance = 1e-14;
constexpr double kTimeTolerance = 1e-14;

// Below this fraction of the mean path speed L_max / duration, the speed counts as zero and
// the tangent is taken from the velocity a vanishing time later (earlier at the end).
constexpr double kRestSpeedFraction = 1e-9;
// That vanishing time, as a fraction of the sample period.
constexpr double kRestProbeFraction = 1e-6;

void checkInput(double sample_period, const JointSamples& samples, const char* what) {
  if (!(sample_period > 0.0) || !std::isfinite(sample_period)) {
    throw std::invalid_argument("ArcLengthPath: sample_period must be positive and finite, got " +
                                std::to_string(sample_period));
  }
  if (samples.cols() < 2) {
    throw std::invalid_argument(std::string("ArcLengthPath: ") + what +
                                " needs at least 2 samples, got " + std::to_string(samples.cols()));
  }
  if (!samples.allFinite()) {
    throw std::invalid_argument(std::string("ArcLengthPath: ") + what + " are not all finite");
  }
}

}  // namespace

ArcLengthPath ArcLengthPath::fromSamples(double sample_period, const JointSamples& samples,
                                         const Vector6d& start_velocity,
                                         const Vector6d& end_velocity) {
  checkInput(sample_period, samples, "samples");
  if (!start_velocity.allFinite() || !end_velocity.allFinite()) {
    throw std::invalid_argument("ArcLengthPath: end velocities are not all finite");
  }
  // Clamped cubic spline on a uniform grid: knot slopes m_i solve
  //   m_{i-1} + 4 m_i + m_{i+1} = 3 (y_{i+1} - y_{i-1}) / h,  m_0, m_{n-1} given,
  // by the Thomas algorithm (diagonally dominant, no pivoting needed).
  const Eigen::Index n = samples.cols();
  const double h = sample_period;
  JointSamples slopes = JointSamples::Zero(6, n);
  slopes.col(0) = start_velocity;
  slopes.col(n - 1) = end_velocity;
  if (n > 2) {
    const Eigen::Index m = n - 2;  // unknowns m_1 .. m_{n-2}
    std::vector<double> upper(static_cast<std::size_t>(m));
    JointSamples rhs(6, m);
    for (Eigen::Index i = 0; i < m; ++i) {
      rhs.col(i) = 3.0 / h * (samples.col(i + 2) - samples.col(i));
    }
    rhs.col(0) -= start_velocity;
    rhs.col(m - 1) -= end_velocity;
    // Forward sweep.
    double diagonal = 4.0;
    upper[0] = 1.0 / diagonal;
    rhs.col(0) /= diagonal;
    for (Eigen::Index i = 1; i < m; ++i) {
      diagonal = 4.0 - upper[static_cast<std::size_t>(i - 1)];
      upper[static_cast<std::size_t>(i)] = 1.0 / diagonal;
      rhs.col(i) = (rhs.col(i) - rhs.col(i - 1)) / diagonal;
    }
    // Back substitution.
    for (Eigen::Index i = m - 2; i >= 0; --i) {
      rhs.col(i) -= upper[static_cast<std::size_t>(i)] * rhs.col(i + 1);
    }
    slopes.middleCols(1, m) = rhs;
  }
  return build(sample_period, samples, slopes);
}

ArcLengthPath ArcLengthPath::fromHermite(double sample_period, const JointSamples& samples,
                                         const JointSamples& velocities) {
  checkInput(sample_period, samples, "samples");
  if (velocities.cols() != samples.cols()) {
    throw std::invalid_argument("ArcLengthPath: velocities must have one column per sample (" +
                                std::to_string(samples.cols()) + "), got " +
                                std::to_string(velocities.cols()));
  }
  checkInput(sample_period, velocities, "velocities");
  return build(sample_period, samples, velocities);
}

ArcLengthPath ArcLengthPath::build(double sample_period, const JointSamples& samples,
                                   const JointSamples& velocities) {
  ArcLengthPath path;
  const Eigen::Index n = samples.cols();
  const double h = sample_period;
  path.period_ = h;
  path.duration_ = static_cast<double>(n - 1) * h;
  path.segments_.resize(static_cast<std::size_t>(n - 1));
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    const Vector6d y0 = samples.col(k);
    const Vector6d y1 = samples.col(k + 1);
    const Vector6d m0 = velocities.col(k);
    const Vector6d m1 = velocities.col(k + 1);
    Segment& seg = path.segments_[static_cast<std::size_t>(k)];
    seg.c0 = y0;
    seg.c1 = m0;
    seg.c2 = (3.0 * (y1 - y0) / h - 2.0 * m0 - m1) / h;
    seg.c3 = (2.0 * (y0 - y1) / h + m0 + m1) / (h * h);
  }
  path.arc_.resize(static_cast<std::size_t>(n));
  path.arc_[0] = 0.0;
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    path.arc_[i + 1] = path.arc_[i] + path.segmentArc(static_cast<int>(k), h);
  }
  path.length_ = path.arc_.back();
  return path;
}

int ArcLengthPath::segmentIndex(double time) const noexcept {
  const int last = static_cast<int>(segments_.size()) - 1;
  if (!(time > 0.0)) return 0;  // also NaN
  const int k = static_cast<int>(time / period_);
  return std::clamp(k, 0, last);
}

double ArcLengthPath::segmentSpeed(int k, double tau) const noexcept {
  const Segment& seg = segments_[static_cast<std::size_t>(k)];
  return (seg.c1 + tau * (2.0 * seg.c2 + 3.0 * tau * seg.c3)).norm();
}

double ArcLengthPath::segmentArc(int k, double tau) const noexcept {
  double sum = 0.0;
  for (std::size_t i = 0; i < kGaussNodes.size(); ++i) {
    sum += kGaussWeights[i] * segmentSpeed(k, kGaussNodes[i] * tau);
  }
  return sum * tau;
}

double ArcLengthPath::arcLength(double time) const noexcept {
  if (segments_.empty()) return 0.0;
  if (!(time > 0.0)) return 0.0;
  if (time >= duration_) return length_;
  const int k = segmentIndex(time);
  const double tau = std::clamp(time - k * period_, 0.0, period_);
  return arc_[static_cast<std::size_t>(k)] + segmentArc(k, tau);
}

double ArcLengthPath::timeAt(double sigma) const noexcept {
  if (segments_.empty()) return 0.0;
  if (!(sigma > 0.0)) return 0.0;  // also NaN
  if (sigma >= length_) return duration_;
  // Last sample whose arc length does not exceed sigma: sigma lies in [arc_k, arc_{k+1}).
  const auto upper = std::upper_bound(arc_.begin(), arc_.end(), sigma);
  const int last = static_cast<int>(segments_.size()) - 1;
  const int k = std::clamp(static_cast<int>(upper - arc_.begin()) - 1, 0, last);
  const double base = arc_[static_cast<std::size_t>(k)];
  const double span = arc_[static_cast<std::size_t>(k) + 1] - base;
  const double target = sigma - base;
  if (!(span > 0.0)) return k * period_;
  // Bracketed Newton on g(tau) = s(t_k + tau) - sigma, g' = ||T_sw'||, tau in [0, h].
  double lo = 0.0;
  double hi = period_;
  double tau = std::clamp(target / span, 0.0, 1.0) * period_;
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    const double g = segmentArc(k, tau) - target;
    if (std::abs(g) <= kArcTolerance * span) break;
    if (g > 0.0) {
      hi = tau;
    } else {
      lo = tau;
    }
    if (hi - lo <= kTimeTolerance * period_) break;
    const double slope = segmentSpeed(k, tau);
    double next = slope > 0.0 ? tau - g / slope : lo - 1.0;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket
    tau = next;
  }
  return k * period_ + tau;
}

Vector6d ArcLengthPath::trajectory(double time) const noexcept {
  if (segments_.empty()) return Vector6d::Zero();
  const int k = segmentIndex(time);
  const double tau = std::clamp(time - k * period_, 0.0, period_);
  const Segment& seg = segments_[static_cast<std::size_t>(k)];
  return seg.c0 + tau * (seg.c1 + tau * (seg.c2 + tau * seg.c3));
}

Vector6d ArcLengthPath::trajectoryVelocity(double time) const noexcept {
  if (segments_.empty()) return Vector6d::Zero();
  const int k = segmentIndex(time);
  const double tau = std::clamp(time - k * period_, 0.0, period_);
  const Segment& seg = segments_[static_cast<std::size_t>(k)];
  return seg.c1 + tau * (2.0 * seg.c2 + 3.0 * tau * seg.c3);
}

double ArcLengthPath::speed(double time) const noexcept {
  return trajectoryVelocity(time).norm();
}

Vector6d ArcLengthPath::tangentAtTime(double time) const noexcept {
  if (segments_.empty() || !(length_ > 0.0)) return Vector6d::Zero();
  const double t = std::clamp(std::isnan(time) ? 0.0 : time, 0.0, duration_);
  Vector6d velocity = trajectoryVelocity(t);
  double norm = velocity.norm();
  const double rest_speed = kRestSpeedFraction * length_ / duration_;
  if (norm <= rest_speed) {
    // At rest: the tangent is the limit of T_sw'/||T_sw'|| from the side the path moves on,
    // i.e. the velocity a vanishing time later (or, at touch-down, earlier).
    const double probe = kRestProbeFraction * period_;
    velocity =
        t + probe <= duration_ ? trajectoryVelocity(t + probe) : trajectoryVelocity(t - probe);
    norm = velocity.norm();
    if (!(norm > 0.0)) return Vector6d::Zero();
  }
  return velocity / norm;
}

Vector6d ArcLengthPath::position(double sigma) const noexcept {
  return trajectory(timeAt(sigma));
}

Vector6d ArcLengthPath::tangent(double sigma) const noexcept {
  return tangentAtTime(timeAt(sigma));
}

void ArcLengthPath::evaluate(double sigma, PathPoint& point) const noexcept {
  point.sigma = std::clamp(std::isnan(sigma) ? 0.0 : sigma, 0.0, length_);
  point.time = timeAt(point.sigma);
  point.position = trajectory(point.time);
  point.tangent = tangentAtTime(point.time);
}

}  // namespace exorehab::guide
