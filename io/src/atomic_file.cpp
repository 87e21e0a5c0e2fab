#include "earshot/io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

namespace earshot::io {

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write) {
  std::filesystem::path temporary = path;
  temporary += ".partial-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw FileError(quoted(path) + ": cannot create the output file (" + std::strerror(errno) +
                      ")");
    }
    try {
      write(out);
    } catch (...) {
      out.close();
      std::filesystem::remove(temporary);  // nothing half-written stays behind
      throw;
    }
    out.close();
    if (!out) {
      std::filesystem::remove(temporary);
      throw FileError(quoted(path) + ": writing failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary);
    throw FileError(quoted(path) + ": cannot move the finished file into place: " + ec.message());
  }
}

}  // namespace earshot::io
