// Seeded Gaussian sensor noise for the simulator: a xoshiro256++ generator (Blackman and Vigna
// 2018) seeded through splitmix64, and normal draws by the ziggurat method (Marsaglia and Tsang
// 2000, 128 layers). It replaces std::normal_distribution over std::mt19937_64 (a polar method
// that calls log and sqrt for every pair), which took 3.5 % of a campaign worker's time for the
// ~57 draws of each simulated tick; the 10-step `bench sim` walk got about 4 % faster with it.
#pragma once

#include <array>
#include <cstdint>

namespace exorehab::sim {

/// A reproducible stream of standard normal draws: the same seed gives the same sequence on
/// every machine (integer arithmetic and IEEE doubles, no library distribution).
/// Construction fills the ziggurat's tables (a few hundred flops); draw() allocates nothing
/// and throws nothing.
class GaussianNoise {
 public:
  static constexpr int kLayers = 128;

  explicit GaussianNoise(std::uint64_t seed) noexcept;

  /// One draw of N(0, 1). Cost: one 64-bit generator step and a table comparison in 97 % of
  /// the draws; an exp in most of the rest, two logs in the tail beyond 3.44 (0.06 %).
  double draw() noexcept;

  /// sigma times draw(); 0, and no draw, when sigma is 0 (a noise-free channel leaves the
  /// stream of the others unchanged).
  double scaled(double sigma) noexcept { return sigma > 0.0 ? sigma * draw() : 0.0; }

 private:
  /// The generator's next 64 random bits (xoshiro256++).
  std::uint64_t nextBits() noexcept;
  /// A uniform draw in (0, 1] from the top 53 bits of `bits`.
  static double openUniform(std::uint64_t bits) noexcept;
  /// A draw of the normal's tail beyond kTailStart, by Marsaglia's exponential rejection.
  double tail() noexcept;

  std::array<std::uint64_t, 4> state_{};
  /// Layer edges x_0 > x_1 = r > ... > x_128 = 0 and the density at each, f(x) = exp(-x^2/2).
  std::array<double, kLayers + 1> edge_{};
  std::array<double, kLayers + 1> density_{};
};

}  // namespace exorehab::sim
