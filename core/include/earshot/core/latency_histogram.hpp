#pragma once
// Per-frame processing times for the daemon's status: fixed log-spaced buckets (no
// allocation after construction), percentiles read off the buckets with 2 % resolution.

#include <array>
#include <cstddef>
#include <cstdint>

namespace earshot {

class LatencyHistogram {
 public:
  void record(double seconds);
  std::uint64_t count() const { return count_; }
  double max_seconds() const { return max_; }
  // The smallest bucket upper edge below which at least `fraction` of the samples lie
  // (0 with no samples).
  double percentile_seconds(double fraction) const;

  // Buckets: 1 us to ~100 s, 2 % wide.
  static constexpr double kFirstEdge = 1e-6;
  static constexpr double kGrowth = 1.02;
  static constexpr std::size_t kBuckets = 932;  // 1.02^932 * 1e-6 ~ 100 s

 private:
  std::array<std::uint64_t, kBuckets + 1> buckets_{};  // the last one: above the range
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

}  // namespace earshot
