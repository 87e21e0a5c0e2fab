#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace earshot::io {

// A file that cannot be used: the message names the file, what was found and what
// was expected, ready to print as it is.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// 'path', as every FileError message starts.
inline std::string quoted(const std::filesystem::path& path) { return "'" + path.string() + "'"; }

}  // namespace earshot::io
