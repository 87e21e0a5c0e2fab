#pragma once
// What every fuzz target shares: the input bytes as a file (our parsers read files, as
// users hand them files), and the rule that a parser may refuse an input only with one
// of our own errors. Anything else escaping (std::bad_alloc from a size read off the
// input, std::out_of_range, a library's exception) aborts: libFuzzer reports it.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "earshot/io/error.hpp"

namespace earshot::fuzz {

// A per-process file in /dev/shm (memory: thousands of inputs a second).
inline std::filesystem::path input_file(const char* extension) {
  const char* folder = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
  return std::string(folder) + "/earshot-fuzz-" + std::to_string(::getpid()) + extension;
}

inline void write_input(const std::filesystem::path& path, const std::uint8_t* data,
                        std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) {
    std::perror("earshot fuzz: cannot write the input file");
    std::abort();
  }
}

// Runs `parse` on the input written to a file; a refusal is fine only as one of `Refusals`.
template <typename... Refusals, typename Parse>
void parse_input(const std::uint8_t* data, std::size_t size, const char* extension, Parse parse) {
  const std::filesystem::path path = input_file(extension);
  write_input(path, data, size);
  try {
    parse(path);
  } catch (const io::FileError&) {
  } catch (const std::invalid_argument&) {  // core's checks (geometry, tensors)
  } catch (const std::exception& e) {
    bool expected = false;
    ((expected = expected || dynamic_cast<const Refusals*>(&e) != nullptr), ...);
    if (!expected) {
      std::fprintf(stderr, "earshot fuzz: unexpected exception: %s\n", e.what());
      std::abort();
    }
  }
}

}  // namespace earshot::fuzz
