// The simulator's fast normal samples against the normal distribution itself: moments,
// the CDF at many points (a Kolmogorov-Smirnov bound), the tails beyond the ziggurat's
// base layer, and determinism per seed.

#include "earshot/sim/normal_noise.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace earshot::sim {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(NormalNoise, HasTheMomentsAndTheCdfOfTheStandardNormal) {
  NormalNoise normal(42);
  const std::size_t n = 1'000'000;
  std::vector<double> x(n);
  double sum = 0, sum2 = 0, sum4 = 0;
  for (double& v : x) {
    v = normal();
    sum += v;
    sum2 += v * v;
    sum4 += v * v * v * v;
  }
  const double mean = sum / n, variance = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.005);  // the standard error is 0.001
  EXPECT_NEAR(variance, 1.0, 0.006);
  EXPECT_NEAR(sum4 / n, 3.0, 0.03);  // kurtosis; its standard error is 0.005
  std::sort(x.begin(), x.end());
  double ks = 0;
  for (std::size_t k = 0; k < n; k += 97) {
    ks = std::max(ks, std::abs(normal_cdf(x[k]) - static_cast<double>(k) / n));
  }
  EXPECT_LT(ks, 1.95 / std::sqrt(static_cast<double>(n)));  // KS at the 0.1 % level
  // Beyond 3.44 the base layer's tail takes over: P(|x| > 3.5) = 4.65e-4, P(|x| > 4) = 6.33e-5.
  const auto beyond = [&](double t) {
    return static_cast<double>(
               std::count_if(x.begin(), x.end(), [t](double v) { return std::abs(v) > t; })) /
           n;
  };
  EXPECT_NEAR(beyond(3.5), 4.65e-4, 0.7e-4);
  EXPECT_NEAR(beyond(4.0), 6.33e-5, 2.5e-5);
  EXPECT_NEAR(beyond(1.0), 0.3173, 0.002);
}

TEST(NormalNoise, TheSameSeedGivesTheSameSamples) {
  NormalNoise a(7), b(7), c(8);
  std::vector<float> x(1000), y(1000), z(1000);
  a.fill(x, 2.0);
  b.fill(y, 2.0);
  c.fill(z, 2.0);
  EXPECT_EQ(x, y);
  EXPECT_NE(x, z);
  // Consecutive samples are uncorrelated.
  double lag1 = 0, power = 0;
  NormalNoise d(9);
  double previous = d();
  for (int k = 0; k < 200000; ++k) {
    const double v = d();
    lag1 += v * previous;
    power += v * v;
    previous = v;
  }
  EXPECT_NEAR(lag1 / power, 0.0, 0.01);
}

}  // namespace
}  // namespace earshot::sim
