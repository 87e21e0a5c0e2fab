#pragma once
// Array geometry files (TOML), so that the same code serves Pepper, a ReSpeaker or a
// custom array:
//
//   name = "pepper"
//   [[microphones]]
//   position = [-0.0267, 0.0343, 0.0]   # metres, array frame (x forward, y left, z up)
//   look = [1.0, 0.0, 0.0]              # optional unit axis; omit for omnidirectional
//
// One [[microphones]] table per channel, in channel order.

#include <filesystem>
#include <string>

#include "earshot/core/array_geometry.hpp"
#include "earshot/io/error.hpp"

namespace earshot::io {

// Throws FileError naming the file, the key and what was expected.
ArrayGeometry load_geometry_file(const std::filesystem::path& path);

// "pepper" for the built-in array, anything else is a geometry file's path.
ArrayGeometry resolve_array(const std::string& name_or_path);

}  // namespace earshot::io
