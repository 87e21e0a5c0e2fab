// Every reader of a named input, given a directory or nothing at all: an error naming the
// path and the reason (before, a directory gave "basic_filebuf::underflow error reading
// the file: Is a directory" for a model, "empty file" for a CSV, and an empty table for a
// TOML file).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "earshot/io/audio_file.hpp"
#include "earshot/io/error.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/io/model_file.hpp"
#include "earshot/io/npy_file.hpp"
#include "support/test_support.hpp"

namespace earshot::io {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DirectoryInputs, EveryReaderNamesThePathAndWhatItExpected) {
  testing::TempDir dir;
  const std::filesystem::path d = dir.path();
  struct Reader {
    std::string expected;
    std::function<void(const std::filesystem::path&)> read;
    std::string missing = "no such file";
  };
  const std::vector<Reader> readers = {
      {"a model file (.eshm)", [](const auto& p) { read_model_file(p); }},
      {"a .npy file", [](const auto& p) { read_npy(p); }},
      {"a CSV file", [](const auto& p) { read_ground_truth(p); }},
      {"an array geometry file (TOML)", [](const auto& p) { load_geometry_file(p); },
       "no such geometry file (expected 'pepper' or the path"},
      {"an audio file (WAV or FLAC)", [](const auto& p) { read_audio_file(p, {}); }},
  };
  for (const Reader& r : readers) {
    EXPECT_THAT(error_of([&] { r.read(d); }),
                HasSubstr("'" + d.string() + "': is a directory, expected " + r.expected));
    EXPECT_THAT(error_of([&] { r.read(d / "missing"); }),
                HasSubstr("'" + (d / "missing").string() + "': " + r.missing))
        << r.expected;
  }
}

}  // namespace
}  // namespace earshot::io
