#pragma once
// Sample-rate conversion of mono signals (libsamplerate), for speech recorded at 16 or
// 22.05 kHz that the simulator needs at the array's 48 kHz (best-quality sinc), and for
// the speed changes of voice_change.hpp (medium quality: 3.3 times as fast, 0.036 s against
// 0.120 s for 6 s of 48 kHz audio on the 2-core workstation, 2026-12-24; libsamplerate
// describes both as 97 dB SNR, the medium one over 90 % of the band instead of 97 %).

#include <span>
#include <vector>

namespace earshot::sim {

enum class ResampleQuality { best, medium };

// Throws std::runtime_error with libsamplerate's reason on failure.
std::vector<float> resample(std::span<const float> mono, double from_hz, double to_hz,
                            ResampleQuality quality = ResampleQuality::best);

}  // namespace earshot::sim
