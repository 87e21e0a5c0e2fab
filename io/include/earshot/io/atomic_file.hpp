#pragma once
// Output files that appear whole or not at all: `write` fills a temporary file in the
// same folder, which is renamed over `path` only once complete and flushed.

#include <filesystem>
#include <functional>
#include <ostream>

#include "earshot/io/error.hpp"

namespace earshot::io {

// Throws FileError naming `path` when the file cannot be created, written or moved. An
// exception from `write` removes the temporary file and passes through.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

}  // namespace earshot::io
