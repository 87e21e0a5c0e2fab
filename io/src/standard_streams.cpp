#include "earshot/io/standard_streams.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "earshot/io/error.hpp"

namespace earshot::io {

std::string reopen_closed_standard_streams() {
  static const char* const kNames[] = {"standard input", "standard output", "standard error"};
  std::string closed;
  for (int fd = 0; fd <= 2; ++fd) {
    if (fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // open() returns the lowest free descriptor: this one, as the lower ones are open.
    const int opened = open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
    if (opened != fd) {
      if (opened >= 0) close(opened);
      continue;  // nothing better to do: the check below reports lost output
    }
    closed += (closed.empty() ? "" : ", ") + std::string(kNames[fd]);
  }
  return closed;
}

std::string flush_failure(std::FILE* stream) {
  errno = 0;
  const bool flushed = std::fflush(stream) == 0;
  const int error = errno;
  if (flushed && !std::ferror(stream)) return {};
  return !flushed && error != 0 ? std::strerror(error) : "a write failed";
}

void check_standard_output() {
  const std::string why = flush_failure(stdout);
  if (!why.empty()) throw FileError("standard output: " + why + "; the output is incomplete");
}

}  // namespace earshot::io
