// The swing leg's nominal path reparametrised by its arc length in joint space (docs/design.md,
// "Virtual guide"): the set-point P(sigma) and unit tangent T(sigma) the virtual guide of
// eqs. (1)-(2) tracks, and the maps s and s^-1 between the nominal time and the progress variable
// sigma.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace exorehab::guide {

/// A swing-leg joint vector, in the model's per-leg joint order (hip flexion, hip abduction,
/// hip rotation, knee, ankle flexion, ankle inversion) [rad].
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Samples of the swing leg's joint trajectory T_sw(t) in R^6, uniformly spaced in time.
using JointSamples = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// One evaluation of the path at a progress value sigma.
struct PathPoint {
  double sigma = 0.0;                    ///< progress, clamped to [0, L_max] [rad]
  double time = 0.0;                     ///< nominal time s^-1(sigma) [s]
  Vector6d position = Vector6d::Zero();  ///< P(sigma) = T_sw(s^-1(sigma)) [rad]
  Vector6d tangent = Vector6d::Zero();   ///< T(sigma) = dP/dsigma, unit norm [-]
};

/// The path P = T_sw o s^-1 (docs/design.md, "Virtual guide"), with
///   s(tau) = int_0^tau ||T_sw'(t)|| dt in [0, L_max],  T(sigma) = dP/dsigma.
///
/// T_sw is represented by a C^1 piecewise-cubic Hermite interpolant of the samples (C^2 when
/// built from a clamped cubic spline); s is integrated exactly enough (five-point Gauss-Legendre
/// per sample interval, exact for the speed of a quadratic-velocity segment up to O(h^10)) and
/// tabulated at the samples, so that s^-1 is a binary search over the table followed by a
/// bracketed Newton iteration on one interval.
///
/// The nominal swing starts and ends at rest (||T_sw'|| = 0 at take-off and touch-down), so s is
/// strictly increasing only inside (0, duration). s^-1 is still well defined there: near an end
/// s grows quadratically, the bracketed Newton iteration converges to the unique root, and
/// P(sigma) stays smooth (P is linear in sigma to first order at a rest point). At a point of
/// zero speed the tangent is the limit of T_sw'/||T_sw'||, taken as the direction of the chord
/// over a vanishing interval in the direction of motion.
///
/// Built at configuration time (allocates, throws std::invalid_argument on bad input); every
/// evaluation is noexcept, allocation-free and O(1) in time or O(log n) in sigma.
class ArcLengthPath {
 public:
  /// An empty path (length 0); evaluations return the zero vector. Use a factory below.
  ArcLengthPath() = default;

  /// The path through `samples` (6 x n, n >= 2, column k at time k * sample_period [s]),
  /// interpolated by the clamped cubic spline (C^2) with the given end velocities [rad/s]
  /// (zero by default: the swing starts and ends at rest). Cost: O(n) (tridiagonal solve).
  /// Throws std::invalid_argument on a non-positive period, fewer than two samples, or a
  /// non-finite value.
  static ArcLengthPath fromSamples(double sample_period, const JointSamples& samples,
                                   const Vector6d& start_velocity = Vector6d::Zero(),
                                   const Vector6d& end_velocity = Vector6d::Zero());

  /// The path through `samples` with the given velocities at the samples (6 x n each) [rad/s],
  /// interpolated by the cubic Hermite interpolant (C^1). Cost: O(n). Throws like fromSamples().
  static ArcLengthPath fromHermite(double sample_period, const JointSamples& samples,
                                   const JointSamples& velocities);

  /// L_max = s(duration) [rad]. O(1).
  double length() const noexcept { return length_; }

  /// Duration of the single-support phase covered by the samples [s]. O(1).
  double duration() const noexcept { return duration_; }

  /// Number of samples the path was built from. O(1).
  int sampleCount() const noexcept { return static_cast<int>(arc_.size()); }

  /// s(t) = int_0^t ||T_sw'(tau)|| dtau [rad], t [s] clamped to [0, duration]. O(1).
  double arcLength(double time) const noexcept;

  /// s^-1(sigma) [s]: the nominal time at which the arc length reaches sigma [rad] (clamped to
  /// [0, L_max]). O(log n) search plus at most kMaxNewtonIterations bracketed Newton steps.
  double timeAt(double sigma) const noexcept;

  /// P(sigma) = T_sw(s^-1(sigma)) [rad]. Cost of timeAt().
  Vector6d position(double sigma) const noexcept;

  /// T(sigma) = dP/dsigma = T_sw'/||T_sw'|| at s^-1(sigma), unit norm [-]. Cost of timeAt().
  Vector6d tangent(double sigma) const noexcept;

  /// P(sigma), T(sigma) and s^-1(sigma) at once (one inversion). Cost of timeAt().
  void evaluate(double sigma, PathPoint& point) const noexcept;

  /// The interpolated trajectory T_sw(t) [rad], t [s] clamped to [0, duration]. O(1).
  Vector6d trajectory(double time) const noexcept;

  /// Its time derivative T_sw'(t) [rad/s]. O(1).
  Vector6d trajectoryVelocity(double time) const noexcept;

  /// Nominal path speed ds/dt = ||T_sw'(t)|| [rad/s]: the nominal sigma'. O(1).
  double speed(double time) const noexcept;

  /// Unit tangent at nominal time t [s] (see tangent()). O(1).
  Vector6d tangentAtTime(double time) const noexcept;

  /// Iteration cap of the inversion s^-1 (bracketed Newton, bisection fallback).
  static constexpr int kMaxNewtonIterations = 60;

 private:
  /// Cubic of one interval: q(t_k + tau) = c0 + c1 tau + c2 tau^2 + c3 tau^3.
  struct Segment {
    Vector6d c0, c1, c2, c3;
  };

  static ArcLengthPath build(double sample_period, const JointSamples& samples,
                             const JointSamples& velocities);
  int segmentIndex(double time) const noexcept;
  double segmentSpeed(int k, double tau) const noexcept;
  double segmentArc(int k, double tau) const noexcept;

  double period_ = 0.0;
  double duration_ = 0.0;
  double length_ = 0.0;
  std::vector<Segment> segments_;  ///< n - 1 intervals
  std::vector<double> arc_;        ///< s(t_k) at the n samples [rad]
};

}  // namespace exorehab::guide
