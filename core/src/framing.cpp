#include "earshot/core/framing.hpp"

namespace earshot {

std::size_t frame_count(std::size_t samples, const FeatureConfig& config) {
  if (samples < config.window) return 0;
  return (samples - config.window) / config.hop + 1;
}

std::size_t frame_start(std::size_t frame, const FeatureConfig& config) {
  return frame * config.hop;
}

double frame_time_s(std::size_t frame, const FeatureConfig& config) {
  return static_cast<double>(frame_start(frame, config) + config.window - 1) /
         static_cast<double>(config.sample_rate_hz);
}

double frame_middle_s(std::size_t frame, const FeatureConfig& config) {
  return (static_cast<double>(frame_start(frame, config)) +
          0.5 * static_cast<double>(config.window - 1)) /
         static_cast<double>(config.sample_rate_hz);
}

}  // namespace earshot
