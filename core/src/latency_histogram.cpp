#include "earshot/core/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace earshot {

void LatencyHistogram::record(double seconds) {
  seconds = std::max(seconds, 0.0);
  std::size_t bucket = 0;
  if (seconds > kFirstEdge) {
    // Bucket b holds (edge(b-1), edge(b)] with edge(b) = kFirstEdge * kGrowth^b.
    bucket =
        static_cast<std::size_t>(std::ceil(std::log(seconds / kFirstEdge) / std::log(kGrowth)));
    bucket = std::min(bucket, kBuckets);
  }
  ++buckets_[bucket];
  ++count_;
  max_ = std::max(max_, seconds);
}

double LatencyHistogram::percentile_seconds(double fraction) const {
  if (count_ == 0) return 0.0;
  const auto needed = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b <= kBuckets; ++b) {
    seen += buckets_[b];
    if (seen >= std::max<std::uint64_t>(needed, 1)) {
      return b == kBuckets ? max_ : std::min(max_, kFirstEdge * std::pow(kGrowth, double(b)));
    }
  }
  return max_;
}

}  // namespace earshot
