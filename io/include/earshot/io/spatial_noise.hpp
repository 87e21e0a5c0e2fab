#pragma once
// The long-term spatial covariance of a noise-only recording (GEVD-MUSIC's noise model).

#include <filesystem>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/spatial_covariance.hpp"
#include "earshot/io/error.hpp"

namespace earshot::io {

// Reads the recording (the array's channel count, the covariance's rate, at least one
// block) and averages over every block. Throws FileError naming the file.
std::vector<CovarianceMatrix> noise_covariance_of_recording(const std::filesystem::path& path,
                                                            const ArrayGeometry& array,
                                                            const CovarianceConfig& covariance);

}  // namespace earshot::io
