#pragma once
// A spherically isotropic (diffuse) sound field sampled at a set of points: the field of
// infinitely many uncorrelated plane waves from every direction. Between two points d
// apart its coherence is sin(k d) / (k d) (Cook et al., 1955); every frequency bin is
// made with exactly that coherence matrix. The simulator uses it for diffuse background
// noise and for the statistical late tail of room impulse responses.

#include <cstddef>
#include <random>
#include <span>
#include <vector>

#include "earshot/core/array_geometry.hpp"

namespace earshot::sim {

// `length` samples at each of `points` (interleaved, points.size() channels), unit
// variance per channel on average.
std::vector<float> diffuse_field(std::span<const Vec3> points, std::size_t length,
                                 double sample_rate_hz, std::mt19937_64& rng,
                                 double speed_of_sound = 343.0);

}  // namespace earshot::sim
