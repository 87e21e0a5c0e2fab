#pragma once
// Frame k covers samples [k * hop, k * hop + window) (docs/DESIGN.md); a frame's time is
// the time of its last sample.

#include <cstddef>

#include "earshot/core/feature_config.hpp"

namespace earshot {

// Whole frames in a signal of `samples` samples per channel (0 if shorter than a window).
std::size_t frame_count(std::size_t samples, const FeatureConfig& config);
std::size_t frame_start(std::size_t frame, const FeatureConfig& config);
// Time of the frame's last sample, in seconds from the first sample.
double frame_time_s(std::size_t frame, const FeatureConfig& config);
// Time of the middle of the frame's window, in seconds from the first sample: where a
// frame's audio is centred (the head's pose and a moving source's truth are taken there).
double frame_middle_s(std::size_t frame, const FeatureConfig& config);

}  // namespace earshot
