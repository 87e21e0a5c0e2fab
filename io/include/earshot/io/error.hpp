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

// Throws a FileError unless `path` names something that is not a directory: "no such
// file", or "is a directory, expected <expected>". Streams and parsers opened on a
// directory fail with messages that name neither the path nor the reason (or, as toml++,
// read it as empty), so every reader of a named input asks this first.
inline void require_file(const std::filesystem::path& path, const std::string& expected) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw FileError(quoted(path) + ": no such file");
  if (std::filesystem::is_directory(status)) {
    throw FileError(quoted(path) + ": is a directory, expected " + expected);
  }
}

}  // namespace earshot::io
