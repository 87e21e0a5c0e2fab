#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "earshot/io/npy_file.hpp"
#include "support/test_support.hpp"

namespace earshot::io {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& path) {
  try {
    read_npy(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Npy, RoundTripsShapesAndValues) {
  testing::TempDir dir;
  for (const std::vector<std::size_t>& shape :
       {std::vector<std::size_t>{7}, {3, 6, 51}, {2, 6, 40, 51}, {0, 6, 51}}) {
    std::size_t n = 1;
    for (std::size_t d : shape) n *= d;
    std::vector<float> values(n);
    for (std::size_t i = 0; i < n; ++i) values[i] = static_cast<float>(i) * 0.5f - 3.0f;
    const auto path = dir / "a.npy";
    write_npy(path, shape, values);
    const NpyArray back = read_npy(path);
    EXPECT_EQ(back.shape, shape);
    EXPECT_EQ(back.values, values);
    // numpy aligns the data to 64 bytes; so do we.
    EXPECT_EQ((std::filesystem::file_size(path) - n * 4) % 64, 0u);
  }
}

TEST(Npy, HeaderIsWhatNumpyWrites) {
  testing::TempDir dir;
  const auto path = dir / "h.npy";
  const std::vector<std::size_t> shape{2, 3};
  write_npy(path, shape, std::vector<float>(6, 1.0f));
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_THAT(bytes, HasSubstr("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
  // The header ends with '\n' where the data's 64-byte-aligned start begins.
  const std::size_t end = bytes.find('\n');
  EXPECT_EQ((end + 1) % 64, 0u);
  EXPECT_EQ(bytes.size(), end + 1 + 6 * 4);
}

TEST(Npy, ReadsNumpysOwnFiles) {
  const NpyArray reference = read_npy(testing::test_data("ref_one_speaker_gcc.npy"));
  EXPECT_EQ(reference.shape, (std::vector<std::size_t>{34, 6, 51}));
}

TEST(Npy, RejectsTruncatedAndForeignFiles) {
  testing::TempDir dir;
  const auto path = dir / "t.npy";
  const std::vector<std::size_t> shape{100};
  write_npy(path, shape, std::vector<float>(100, 2.0f));
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 10);
  EXPECT_THAT(error_of(path), HasSubstr("truncated"));
  const auto text = dir / "x.npy";
  std::ofstream(text) << "hello";
  EXPECT_THAT(error_of(text), HasSubstr("not a .npy file"));
  const auto doubles = dir / "d.npy";
  {
    std::ofstream out(doubles, std::ios::binary);
    std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }";
    header.resize(117, ' ');
    header.push_back('\n');
    out.write("\x93NUMPY\x01\x00\x76\x00", 10);
    out << header;
    out.write("\0\0\0\0\0\0\0\0", 8);
  }
  EXPECT_THAT(error_of(doubles), HasSubstr("dtype <f8, expected float32"));
  EXPECT_THAT(error_of(dir / "missing.npy"), HasSubstr("missing.npy': no such file"));
}

// A float32 .npy of the given shape text and `data_bytes` bytes of data.
std::filesystem::path npy_claiming(const testing::TempDir& dir, const std::string& name,
                                   const std::string& shape, std::size_t data_bytes) {
  const auto path = dir / name;
  std::ofstream out(path, std::ios::binary);
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + shape + "), }";
  header.resize(117, ' ');
  header.push_back('\n');
  out.write("\x93NUMPY\x01\x00\x76\x00", 10);
  out << header << std::string(data_bytes, '\0');
  return path;
}

// Headers that lie about the size (found by reading read_npy with the fuzzer's eyes):
// before, a shape whose product overflowed gave a short array that claimed the shape, a
// dimension of 25 digits threw std::out_of_range, and a claimed gigabyte was allocated
// before the file was found short. Now each is refused before any allocation.
TEST(Npy, RejectsShapesTheFileDoesNotHold) {
  testing::TempDir dir;
  EXPECT_THAT(error_of(npy_claiming(dir, "wrap.npy", "4294967296, 4294967296, 4", 64)),
              HasSubstr("shape (4294967296, 4294967296, 4) is too large"));
  EXPECT_THAT(error_of(npy_claiming(dir, "digits.npy", "1234567890123456789012345,", 4)),
              HasSubstr("is too large"));
  EXPECT_THAT(error_of(npy_claiming(dir, "giga.npy", "16384, 16384", 16)),
              HasSubstr("truncated: shape needs 1073741824 data bytes, found 16"));
  EXPECT_THAT(error_of(npy_claiming(dir, "long.npy", "2, 2", 20)),
              HasSubstr("4 bytes after the data the shape (2, 2) describes, expected none"));
  EXPECT_EQ(read_npy(npy_claiming(dir, "fits.npy", "2, 2", 16)).values.size(), 4u);
  EXPECT_EQ(read_npy(npy_claiming(dir, "empty.npy", "0, 5", 0)).values.size(), 0u);
}

TEST(Npy, FailedWriteLeavesNothingBehind) {
  testing::TempDir dir;
  const std::vector<std::size_t> shape{1};
  EXPECT_THROW(write_npy(dir / "no/such/dir/out.npy", shape, std::vector<float>(1)), FileError);
  // An existing file is replaced only by a complete one.
  const auto path = dir / "keep.npy";
  write_npy(path, shape, std::vector<float>{42.0f});
  EXPECT_THROW(write_npy(path, shape, std::vector<float>(2)), std::invalid_argument);
  EXPECT_EQ(read_npy(path).values, std::vector<float>{42.0f});
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u);
}

// Streamed in runs of any length, the file is the one write_npy makes of the whole; a
// run too many or too few, or a failure of the producer, leaves the old file as it was.
TEST(Npy, StreamedWritesMatchAWholeWriteAndFailWhole) {
  testing::TempDir dir;
  const std::vector<std::size_t> shape{5, 3};
  std::vector<float> values(15);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(i) - 7.25f;
  write_npy(dir / "whole.npy", shape, values);
  write_npy_streamed(dir / "streamed.npy", shape, [&](const NpyAppend& append) {
    const std::span<const float> all(values);
    append(all.subspan(0, 4));
    append(all.subspan(4, 0));
    append(all.subspan(4, 11));
  });
  const auto bytes_of = [](const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes_of(dir / "whole.npy"), bytes_of(dir / "streamed.npy"));

  const auto path = dir / "keep.npy";
  write_npy(path, std::vector<std::size_t>{1}, std::vector<float>{42.0f});
  const std::vector<std::size_t> two{2};
  EXPECT_THROW(
      write_npy_streamed(path, two, [](const NpyAppend& append) { append(std::vector<float>(3)); }),
      std::logic_error);
  EXPECT_THROW(
      write_npy_streamed(path, two, [](const NpyAppend& append) { append(std::vector<float>(1)); }),
      std::logic_error);
  EXPECT_THROW(write_npy_streamed(path, two,
                                  [](const NpyAppend& append) {
                                    append(std::vector<float>(1));
                                    throw FileError("the input ended");
                                  }),
               FileError);
  EXPECT_EQ(read_npy(path).values, std::vector<float>{42.0f});
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 3u);  // whole, streamed, keep: no temporary left
}

}  // namespace
}  // namespace earshot::io
