#pragma once
// cos/sin of the steering phase 2*pi*k*t/N for every GCCFB bin k and every delay
// t = 0..max_delay. Negative delays come from symmetry (cos even, sin odd), so the
// table holds half of them. Rows are padded to a multiple of 16 floats for SIMD.

#include <cstddef>
#include <vector>

#include "earshot/core/feature_config.hpp"

namespace earshot {

class SteeringTable {
 public:
  explicit SteeringTable(const FeatureConfig& config);

  std::size_t bin_count() const { return bin_count_; }
  std::size_t delay_count() const { return delay_count_; }  // max_delay + 1
  std::size_t stride() const { return stride_; }            // floats per row
  const float* cos_row(std::size_t bin) const { return cos_.data() + bin * stride_; }
  const float* sin_row(std::size_t bin) const { return sin_.data() + bin * stride_; }

 private:
  std::size_t bin_count_ = 0;
  std::size_t delay_count_ = 0;
  std::size_t stride_ = 0;
  std::vector<float> cos_;
  std::vector<float> sin_;
};

}  // namespace earshot
