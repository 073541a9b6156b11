#include "exorehab/sim/gaussian_noise.hpp"

#include <cmath>

namespace exorehab::sim {
namespace {

/// The 128-layer ziggurat of the standard normal (Marsaglia and Tsang 2000): the start of the
/// tail r and the common area v of every layer (the base layer's rectangle plus the tail).
constexpr double kTailStart = 3.442619855899;
constexpr double kLayerArea = 9.91256303526217e-3;
/// 2^-53: a 53-bit integer times this is a double in [0, 1).
constexpr double kUnitStep = 0x1.0p-53;
/// Low bits of a draw that pick the layer (the uniform uses the top 53).
constexpr std::uint64_t kLayerMask = GaussianNoise::kLayers - 1;

double unnormalisedDensity(double x) noexcept {
  return std::exp(-0.5 * x * x);
}

std::uint64_t rotateLeft(std::uint64_t x, int k) noexcept {
  return (x << k) | (x >> (64 - k));
}

/// splitmix64 (Steele, Lea and Flood 2014): spreads one seed over the four state words.
std::uint64_t splitMix(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

GaussianNoise::GaussianNoise(std::uint64_t seed) noexcept {
  for (std::uint64_t& word : state_) word = splitMix(seed);
  // x_0 is the base layer's virtual width (its area v over f(r)); each next edge closes a layer
  // of area v: x_i (f(x_{i+1}) - f(x_i)) = v.
  edge_[0] = kLayerArea / unnormalisedDensity(kTailStart);
  edge_[1] = kTailStart;
  for (int i = 2; i < kLayers; ++i) {
    edge_[i] =
        std::sqrt(-2.0 * std::log(kLayerArea / edge_[i - 1] + unnormalisedDensity(edge_[i - 1])));
  }
  edge_[kLayers] = 0.0;
  for (int i = 0; i <= kLayers; ++i) density_[i] = unnormalisedDensity(edge_[i]);
}

std::uint64_t GaussianNoise::nextBits() noexcept {
  std::array<std::uint64_t, 4>& s = state_;
  const std::uint64_t result = rotateLeft(s[0] + s[3], 23) + s[0];
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotateLeft(s[3], 45);
  return result;
}

double GaussianNoise::openUniform(std::uint64_t bits) noexcept {
  return static_cast<double>((bits >> 11) + 1) * kUnitStep;
}

double GaussianNoise::tail() noexcept {
  // x = r + a with a ~ Exp(r), accepted with probability exp(-a^2 / 2): a draw of f beyond r.
  for (;;) {
    const double a = -std::log(openUniform(nextBits())) / kTailStart;
    const double b = -std::log(openUniform(nextBits()));
    if (2.0 * b >= a * a) return kTailStart + a;
  }
}

double GaussianNoise::draw() noexcept {
  // Each pass returns with probability above 0.98; the loop ends after about 1.02 passes.
  for (;;) {
    const std::uint64_t bits = nextBits();
    const int layer = static_cast<int>(bits & kLayerMask);
    const double u = 2.0 * static_cast<double>(bits >> 11) * kUnitStep - 1.0;  // [-1, 1)
    const double x = u * edge_[layer];
    if (std::abs(x) < edge_[layer + 1]) return x;  // inside the layer's core rectangle
    if (layer == 0) return u < 0.0 ? -tail() : tail();
    const double height =
        density_[layer] + openUniform(nextBits()) * (density_[layer + 1] - density_[layer]);
    if (height < unnormalisedDensity(x)) return x;
  }
}

}  // namespace exorehab::sim
