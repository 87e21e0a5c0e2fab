#include "earshot/core/steering_table.hpp"

#include <cmath>
#include <numbers>

namespace earshot {

SteeringTable::SteeringTable(const FeatureConfig& config)
    : bin_count_(config.gccfb_bins()),
      delay_count_(static_cast<std::size_t>(config.max_delay) + 1),
      stride_((delay_count_ + 15) / 16 * 16),
      cos_(bin_count_ * stride_, 0.0f),
      sin_(bin_count_ * stride_, 0.0f) {
  const std::size_t n = config.window;
  for (std::size_t k = 0; k < bin_count_; ++k) {
    for (std::size_t t = 0; t < delay_count_; ++t) {
      // Reduce k*t modulo N in integers so the phase keeps full precision.
      const double phase =
          2.0 * std::numbers::pi * static_cast<double>((k * t) % n) / static_cast<double>(n);
      cos_[k * stride_ + t] = static_cast<float>(std::cos(phase));
      sin_[k * stride_ + t] = static_cast<float>(std::sin(phase));
    }
  }
}

}  // namespace earshot
