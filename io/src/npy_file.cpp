#include "earshot/io/npy_file.hpp"

#include "earshot/io/atomic_file.hpp"

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <regex>
#include <stdexcept>
#include <string>

namespace earshot::io {

static_assert(std::endian::native == std::endian::little, "npy I/O assumes a little-endian host");

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicSize = 6;

std::size_t element_count(std::span<const std::size_t> shape) {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

std::string header_for(std::span<const std::size_t> shape) {
  std::string dims;
  for (std::size_t d : shape) dims += std::to_string(d) + ", ";
  if (shape.size() > 1)
    dims.erase(dims.size() - 2);  // "(3, 4)"; 1-D keeps "(3,)"
  else if (shape.size() == 1)
    dims.pop_back();
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Pad with spaces and end with '\n' so the data starts on a 64-byte boundary.
  const std::size_t prefix = kMagicSize + 2 + 2;
  const std::size_t total = (prefix + header.size() + 1 + 63) / 64 * 64;
  header.append(total - prefix - header.size() - 1, ' ');
  header.push_back('\n');
  return header;
}

}  // namespace

void write_npy(const std::filesystem::path& path, std::span<const std::size_t> shape,
               std::span<const float> values) {
  if (element_count(shape) != values.size()) {
    throw std::invalid_argument("write_npy: shape holds " + std::to_string(element_count(shape)) +
                                " values, got " + std::to_string(values.size()));
  }
  const std::string header = header_for(shape);
  if (header.size() > 0xffff) throw std::invalid_argument("write_npy: too many dimensions");

  const auto header_size = static_cast<std::uint16_t>(header.size());
  const char version_and_size[4] = {1, 0, static_cast<char>(header_size & 0xff),
                                    static_cast<char>(header_size >> 8)};
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(kMagic, kMagicSize);
    out.write(version_and_size, 4);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(values.data()),
              static_cast<std::streamsize>(values.size_bytes()));
  });
}

NpyArray read_npy(const std::filesystem::path& path) {
  require_file(path, "a .npy file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(quoted(path) + ": cannot open (" + std::strerror(errno) + ")");
  char magic[kMagicSize + 4] = {};
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, kMagicSize) != 0) {
    throw FileError(quoted(path) + ": not a .npy file (bad magic)");
  }
  if (magic[6] != 1) {
    throw FileError(quoted(path) + ": .npy format version " + std::to_string(magic[6]) +
                    ", expected 1");
  }
  const std::size_t header_size =
      static_cast<unsigned char>(magic[8]) |
      (static_cast<std::size_t>(static_cast<unsigned char>(magic[9])) << 8);
  std::string header(header_size, '\0');
  if (!in.read(header.data(), static_cast<std::streamsize>(header_size))) {
    throw FileError(quoted(path) + ": truncated .npy header");
  }
  const std::regex descr(R"('descr'\s*:\s*'([^']*)')");
  const std::regex order(R"('fortran_order'\s*:\s*(True|False))");
  const std::regex shape_re(R"('shape'\s*:\s*\(([^)]*)\))");
  std::smatch m;
  if (!std::regex_search(header, m, descr) || m[1] != "<f4") {
    throw FileError(quoted(path) + ": dtype " + (m.empty() ? std::string("?") : m[1].str()) +
                    ", expected float32 ('<f4')");
  }
  if (!std::regex_search(header, m, order) || m[1] != "False") {
    throw FileError(quoted(path) + ": Fortran-ordered array, expected C order");
  }
  if (!std::regex_search(header, m, shape_re)) {
    throw FileError(quoted(path) + ": .npy header has no shape");
  }
  NpyArray array;
  const std::string dims = m[1];
  const std::regex number(R"(\d+)");
  for (auto it = std::sregex_iterator(dims.begin(), dims.end(), number);
       it != std::sregex_iterator(); ++it) {
    const unsigned long long dim = std::stoull(it->str());
    if (dim > std::numeric_limits<std::size_t>::max() / sizeof(float)) {
      throw FileError(quoted(path) + ": dimension " + it->str() + " is too large");
    }
    array.shape.push_back(static_cast<std::size_t>(dim));
  }
  array.values.resize(element_count(array.shape));
  in.read(reinterpret_cast<char*>(array.values.data()),
          static_cast<std::streamsize>(array.values.size() * sizeof(float)));
  if (static_cast<std::size_t>(in.gcount()) != array.values.size() * sizeof(float)) {
    throw FileError(quoted(path) + ": truncated: shape needs " +
                    std::to_string(array.values.size() * sizeof(float)) + " data bytes, found " +
                    std::to_string(in.gcount()));
  }
  return array;
}

}  // namespace earshot::io
