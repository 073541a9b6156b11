// GaussianNoise: reproducible per seed, and N(0, 1) as a distribution: moments, the
// Kolmogorov-Smirnov distance to the normal CDF (written here from erfc), and the tail that the
// ziggurat draws apart from its layers.
#include "exorehab/sim/gaussian_noise.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using exorehab::sim::GaussianNoise;

constexpr int kDraws = 2'000'000;

double normalCdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

std::vector<double> draws(std::uint64_t seed, int count) {
  GaussianNoise noise(seed);
  std::vector<double> x(static_cast<std::size_t>(count));
  for (double& v : x) v = noise.draw();
  return x;
}

TEST(GaussianNoise, TheSameSeedGivesTheSameStreamAndAnotherSeedAnother) {
  EXPECT_EQ(draws(7, 1000), draws(7, 1000));
  const std::vector<double> a = draws(7, 1000);
  const std::vector<double> b = draws(8, 1000);
  int equal = 0;
  for (std::size_t i = 0; i < a.size(); ++i) equal += a[i] == b[i] ? 1 : 0;
  EXPECT_EQ(equal, 0);
}

TEST(GaussianNoise, MomentsAreThoseOfTheStandardNormal) {
  const std::vector<double> x = draws(1, kDraws);
  double sum = 0, sum2 = 0, sum3 = 0, sum4 = 0;
  for (const double v : x) {
    sum += v;
    sum2 += v * v;
    sum3 += v * v * v;
    sum4 += v * v * v * v;
  }
  const double n = kDraws;
  // Five standard errors of each sample moment of N(0, 1): sqrt(Var(x^k) / n) with
  // Var(x) = 1, Var(x^2) = 2, Var(x^3) = 15, Var(x^4) = 96.
  EXPECT_NEAR(sum / n, 0.0, 5 * std::sqrt(1 / n));
  EXPECT_NEAR(sum2 / n, 1.0, 5 * std::sqrt(2 / n));
  EXPECT_NEAR(sum3 / n, 0.0, 5 * std::sqrt(15 / n));
  EXPECT_NEAR(sum4 / n, 3.0, 5 * std::sqrt(96 / n));
}

TEST(GaussianNoise, KolmogorovSmirnovDistanceToTheNormalIsSmall) {
  std::vector<double> x = draws(2, kDraws);
  std::sort(x.begin(), x.end());
  double distance = 0.0;
  const double n = kDraws;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = normalCdf(x[i]);
    distance =
        std::max({distance, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  // The 0.1 % critical value of the KS statistic: 1.95 / sqrt(n).
  EXPECT_LT(distance, 1.95 / std::sqrt(n));
}

TEST(GaussianNoise, TailsBeyondTheBaseLayerHaveTheNormalsMass) {
  const std::vector<double> x = draws(3, kDraws);
  for (const double edge : {2.0, 3.0, 3.442619855899, 4.0}) {
    const double p = 2.0 * normalCdf(-edge);
    const double expected = p * kDraws;
    const double seen = static_cast<double>(
        std::count_if(x.begin(), x.end(), [edge](double v) { return std::abs(v) > edge; }));
    EXPECT_NEAR(seen, expected, 5 * std::sqrt(expected * (1 - p))) << "|x| > " << edge;
  }
  const double positive = static_cast<double>(
      std::count_if(x.begin(), x.end(), [](double v) { return v > 3.442619855899; }));
  const double negative = static_cast<double>(
      std::count_if(x.begin(), x.end(), [](double v) { return v < -3.442619855899; }));
  EXPECT_NEAR(positive, negative, 5 * std::sqrt(positive + negative));  // symmetric tails
}

TEST(GaussianNoise, ANoiseFreeChannelTakesNoDraw) {
  GaussianNoise a(5);
  GaussianNoise b(5);
  EXPECT_EQ(a.scaled(0.0), 0.0);
  EXPECT_EQ(a.scaled(2.0), 2.0 * b.draw());
}

}  // namespace
