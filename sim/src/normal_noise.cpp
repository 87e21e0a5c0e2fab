#include "earshot/sim/normal_noise.hpp"

#include <cmath>

namespace earshot::sim {

namespace {

constexpr double kTail = 3.442619855899;       // r: where the base layer's tail starts
constexpr double kArea = 9.91256303526217e-3;  // v: the area of every layer
constexpr double kScale = 2147483648.0;        // 2^31: values are signed 32-bit

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

NormalNoise::NormalNoise(std::uint64_t seed) {
  for (std::uint64_t& s : s_) s = splitmix64(seed);  // never all zero
}

const NormalNoise::Table& NormalNoise::table() {
  // Marsaglia & Tsang's layers of equal area under exp(-x^2 / 2): k holds the scaled
  // ratio x[i-1] / x[i] (inside that, the point is under the curve for sure), w the
  // scale from a 32-bit value to x, f the density at each layer's edge.
  static const Table layers = [] {
    Table t{};
    double dn = kTail, tn = kTail;
    const double q = kArea / std::exp(-0.5 * dn * dn);
    t.k[0] = static_cast<std::uint32_t>(dn / q * kScale);
    t.k[1] = 0;
    t.w[0] = q / kScale;
    t.w[127] = dn / kScale;
    t.f[0] = 1.0;
    t.f[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(kArea / dn + std::exp(-0.5 * dn * dn)));
      t.k[static_cast<std::size_t>(i + 1)] = static_cast<std::uint32_t>(dn / tn * kScale);
      tn = dn;
      t.f[static_cast<std::size_t>(i)] = std::exp(-0.5 * dn * dn);
      t.w[static_cast<std::size_t>(i)] = dn / kScale;
    }
    return t;
  }();
  return layers;
}

double NormalNoise::slow(std::int32_t value, std::size_t layer) {
  const Table& t = table();
  while (true) {
    const double x = value * t.w[layer];
    if (layer == 0) {
      // The base layer's tail beyond r: Marsaglia's exponential rejection.
      double tail, y;
      do {
        tail = -std::log(1.0 - uniform()) / kTail;
        y = -std::log(1.0 - uniform());
      } while (y + y < tail * tail);
      return value > 0 ? kTail + tail : -kTail - tail;
    }
    // The wedge between the rectangle and the curve.
    if (t.f[layer] + uniform() * (t.f[layer - 1] - t.f[layer]) < std::exp(-0.5 * x * x)) return x;
    const std::uint64_t bits = next();
    layer = static_cast<std::size_t>(bits & 127u);
    value = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits >> 32));
    if (static_cast<std::uint32_t>(value < 0 ? -static_cast<std::int64_t>(value) : value) <
        t.k[layer]) {
      return value * t.w[layer];
    }
  }
}

void NormalNoise::fill(std::span<float> out, double stddev) {
  for (float& v : out) v = static_cast<float>(stddev * (*this)());
}

}  // namespace earshot::sim
