#pragma once
// Sample-rate conversion of mono signals (libsamplerate), for speech recorded at 16 or
// 22.05 kHz that the simulator needs at the array's 48 kHz (best-quality sinc), and for
// the speed changes of voice_change.hpp (medium quality: four times as fast, and far
// cleaner than the speech it changes).

#include <span>
#include <vector>

namespace earshot::sim {

enum class ResampleQuality { best, medium };

// Throws std::runtime_error with libsamplerate's reason on failure.
std::vector<float> resample(std::span<const float> mono, double from_hz, double to_hz,
                            ResampleQuality quality = ResampleQuality::best);

}  // namespace earshot::sim
