#include "earshot/io/npy_file.hpp"

#include "earshot/io/atomic_file.hpp"

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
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
  write_npy_streamed(path, shape, [&](const NpyAppend& append) { append(values); });
}

void write_npy_streamed(const std::filesystem::path& path, std::span<const std::size_t> shape,
                        const std::function<void(const NpyAppend&)>& fill) {
  const std::string header = header_for(shape);
  if (header.size() > 0xffff) throw std::invalid_argument("write_npy: too many dimensions");

  const auto header_size = static_cast<std::uint16_t>(header.size());
  const char version_and_size[4] = {1, 0, static_cast<char>(header_size & 0xff),
                                    static_cast<char>(header_size >> 8)};
  const std::size_t expected = element_count(shape);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(kMagic, kMagicSize);
    out.write(version_and_size, 4);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    std::size_t written = 0;
    fill([&](std::span<const float> values) {
      if (values.size() > expected - written) {
        throw std::logic_error("write_npy: more values than the shape holds (" +
                               std::to_string(expected) + ")");
      }
      out.write(reinterpret_cast<const char*>(values.data()),
                static_cast<std::streamsize>(values.size_bytes()));
      // Stop at the first failed write rather than compute the rest for nothing.
      if (!out) throw FileError(quoted(path) + ": writing failed (disk full?)");
      written += values.size();
    });
    if (written != expected) {
      throw std::logic_error("write_npy: " + std::to_string(written) + " values for a shape of " +
                             std::to_string(expected));
    }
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
  // The shape is checked against the file before anything is allocated: a header may
  // claim any size (a product that overflows, terabytes the file does not hold).
  std::size_t count = 1;
  for (auto it = std::sregex_iterator(dims.begin(), dims.end(), number);
       it != std::sregex_iterator(); ++it) {
    const std::string text = it->str();
    std::size_t dim = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), dim);
    if (ec != std::errc() || end != text.data() + text.size() ||
        (dim != 0 && count > std::numeric_limits<std::size_t>::max() / sizeof(float) / dim)) {
      throw FileError(quoted(path) + ": shape (" + dims + ") is too large");
    }
    count *= dim;
    array.shape.push_back(dim);
  }
  const std::size_t data_bytes = count * sizeof(float);
  std::error_code size_error;
  const auto file_bytes = std::filesystem::file_size(path, size_error);
  const auto data_start = static_cast<std::uintmax_t>(kMagicSize + 4 + header_size);
  const std::uintmax_t present =
      size_error || file_bytes < data_start ? 0 : file_bytes - data_start;
  if (present < data_bytes) {
    throw FileError(quoted(path) + ": truncated: shape needs " + std::to_string(data_bytes) +
                    " data bytes, found " + std::to_string(present));
  }
  if (present > data_bytes) {
    throw FileError(quoted(path) + ": " + std::to_string(present - data_bytes) +
                    " bytes after the data the shape (" + dims + ") describes, expected none");
  }
  array.values.resize(count);
  in.read(reinterpret_cast<char*>(array.values.data()), static_cast<std::streamsize>(data_bytes));
  if (static_cast<std::size_t>(in.gcount()) != data_bytes) {
    throw FileError(quoted(path) + ": truncated: shape needs " + std::to_string(data_bytes) +
                    " data bytes, found " + std::to_string(in.gcount()));
  }
  return array;
}

}  // namespace earshot::io
