#pragma once
// Standard normal samples, fast, for the simulator's bulk noise (fan, diffuse field,
// sensor noise: millions of samples per clip). The ziggurat method of Marsaglia & Tsang
// (2000) with 128 layers, on xoshiro256** (Blackman & Vigna), taking the layer index and
// the value from separate bits of each 64-bit draw (Doornik, 2005, found the original's
// shared bits correlated). About five times faster than std::normal_distribution on
// std::mt19937_64; deterministic for a seed on every platform.

#include <array>
#include <cstdint>
#include <span>

namespace earshot::sim {

class NormalNoise {
 public:
  explicit NormalNoise(std::uint64_t seed);
  double operator()() {
    const std::uint64_t bits = next();
    const auto layer = static_cast<std::size_t>(bits & 127u);
    const auto value = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits >> 32));
    // Inside the layer's rectangle (about 99 % of draws): no further test.
    if (static_cast<std::uint32_t>(value < 0 ? -static_cast<std::int64_t>(value) : value) <
        table().k[layer]) {
      return value * table().w[layer];
    }
    return slow(value, layer);
  }
  // out[k] = stddev * a normal sample, in order.
  void fill(std::span<float> out, double stddev);
  // A uniform double in [0, 1) from the same stream.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  struct Table {
    std::array<std::uint32_t, 128> k;
    std::array<double, 128> w, f;
  };
  static const Table& table();
  double slow(std::int32_t value, std::size_t layer);
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace earshot::sim
