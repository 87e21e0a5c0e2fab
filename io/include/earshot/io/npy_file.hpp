#pragma once
// NumPy .npy files (format 1.0, little-endian float32, C order): what the feature
// tool writes and what train/ reads.

#include <cstddef>
#include <filesystem>
#include <functional>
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

// The same for an array too large to hold: `fill(append)` hands the values over in C
// order, in runs of any length, and must hand exactly the shape's count (else
// std::logic_error). Anything `fill` throws passes through, and no file is left.
using NpyAppend = std::function<void(std::span<const float>)>;
void write_npy_streamed(const std::filesystem::path& path, std::span<const std::size_t> shape,
                        const std::function<void(const NpyAppend&)>& fill);

// Throws FileError naming the file for anything but a complete '<f4' C-order array.
NpyArray read_npy(const std::filesystem::path& path);

}  // namespace earshot::io
