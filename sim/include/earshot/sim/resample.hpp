#pragma once
// Sample-rate conversion of mono signals (libsamplerate, best-quality sinc), for speech
// recorded at 16 or 22.05 kHz that the simulator needs at the array's 48 kHz.

#include <span>
#include <vector>

namespace earshot::sim {

// Throws std::runtime_error with libsamplerate's reason on failure.
std::vector<float> resample(std::span<const float> mono, double from_hz, double to_hz);

}  // namespace earshot::sim
