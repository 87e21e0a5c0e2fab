#pragma once
// NumPy .npy files (format 1.0, little-endian float32, C order): what the feature
// tool writes and what train/ reads.

#include <cstddef>
#include <filesystem>
#include <span>
#include <vector>

#include "earshot/io/error.hpp"

namespace earshot::io {

struct NpyArray {
  std::vector<std::size_t> shape;
  std::vector<float> values;  // C order
};

// Writes atomically: the data goes to a temporary file in the same folder that is
// renamed over `path` only once complete, so a failure never leaves a partial file.
// Throws FileError naming the file; std::invalid_argument if shape and values differ.
void write_npy(const std::filesystem::path& path, std::span<const std::size_t> shape,
               std::span<const float> values);

// Throws FileError naming the file for anything but a complete '<f4' C-order array.
NpyArray read_npy(const std::filesystem::path& path);

}  // namespace earshot::io
