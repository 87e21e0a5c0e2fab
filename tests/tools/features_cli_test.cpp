// `earshot features` end to end, as a user runs it: the real binary, real files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/npy_file.hpp"
#include "support/test_support.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using ::testing::HasSubstr;

using testing::CliRun;
using testing::run_cli;

TEST(FeaturesCli, ReproducesTheReferenceFeatures) {
  testing::TempDir dir;
  for (const std::string kind : {"gccfb", "gcc"}) {
    const auto out = dir / ("f_" + kind + ".npy");
    const CliRun run =
        run_cli("features --kind " + kind + " " +
                    testing::test_data("ref_two_speakers.wav").string() + " --out " + out.string(),
                dir);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_THAT(run.out, HasSubstr("ref_two_speakers.wav: 4 channels, 48000 Hz, 3.000 s"));
    const io::NpyArray ours = io::read_npy(out);
    const io::NpyArray reference =
        io::read_npy(testing::test_data("ref_two_speakers_" + kind + ".npy"));
    ASSERT_EQ(ours.shape, reference.shape);
    const std::size_t per_frame = ours.values.size() / ours.shape[0];
    EXPECT_LE(
        testing::compare_frames(ours.values, reference.values, per_frame).worst_relative_error,
        1e-4);
  }
}

TEST(FeaturesCli, CustomArrayFile) {
  testing::TempDir dir;
  const auto out = dir / "f.npy";
  const CliRun run = run_cli(
      "features --kind gcc --array " + testing::source_tree("data/arrays/pepper.toml").string() +
          " " + testing::test_data("ref_one_speaker.wav").string() + " -o " + out.string(),
      dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(io::read_npy(out).shape, (std::vector<std::size_t>{34, 6, 51}));
}

void write_wav(const std::filesystem::path& path, int rate, int channels, std::size_t frames) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  std::vector<float> zeros(frames * static_cast<std::size_t>(channels), 0.0f);
  sf_writef_float(f, zeros.data(), static_cast<sf_count_t>(frames));
  sf_close(f);
}

// Each bad input: non-zero exit, a message naming the file, nothing on stdout and no
// output file.
TEST(FeaturesCli, BadInputsFailCleanly) {
  testing::TempDir dir;
  write_wav(dir / "stereo.wav", 48000, 2, 10000);
  write_wav(dir / "slow.wav", 44100, 4, 10000);
  write_wav(dir / "short.wav", 48000, 4, 100);
  std::ofstream(dir / "bad.toml") << "[[microphones]]\nposition = [1]\n";
  const auto out = dir / "out.npy";
  struct Case {
    std::string arguments;
    std::string message;
  };
  const std::string wav = testing::test_data("ref_one_speaker.wav").string();
  const std::vector<Case> cases = {
      {(dir / "missing.wav").string(), "missing.wav': no such file"},
      {(dir / "stereo.wav").string(), "2 channel(s), expected 4"},
      {(dir / "slow.wav").string(), "sample rate 44100 Hz, expected 48000 Hz"},
      {(dir / "short.wav").string(), "100 frames, expected at least 8192"},
      {"--array " + (dir / "bad.toml").string() + " " + wav, "bad.toml':2: key"},
      {"--array nowhere.toml " + wav, "'nowhere.toml': no such geometry file"},
      {"--kind mfcc " + wav, "mfcc"},
  };
  for (const Case& c : cases) {
    const CliRun run = run_cli("features " + c.arguments + " --out " + out.string(), dir);
    EXPECT_NE(run.exit_code, 0) << c.arguments;
    EXPECT_THAT(run.err, HasSubstr(c.message)) << c.arguments;
    EXPECT_EQ(run.out, "") << c.arguments;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.arguments;
  }
  // An output folder that does not exist: the features are computed, the write fails.
  const CliRun run = run_cli("features " + wav + " --out " + (dir / "no/dir/x.npy").string(), dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_THAT(run.err, HasSubstr("cannot create the output file"));
  EXPECT_EQ(run.out, "");
}

// A plane wave from 60 degrees on the Pepper array, `seconds` long, as a 16-bit WAV.
std::filesystem::path write_plane_wave(const testing::TempDir& dir, const std::string& name,
                                       std::size_t seconds) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const std::vector<float> clip = testing::plane_wave(
      pepper, direction_from_angles(std::numbers::pi / 3, 0.0), 3u, seconds * 48000, -1, 0.05f);
  io::write_wav16(dir / name, clip, static_cast<int>(pepper.size()), 48000);
  return dir / name;
}

// Streamed a frame at a time: 3 s and 90 s of audio take the same memory (read whole, the
// 90 s of floats alone would add 66 MB, and the GCCFB features of its 1,053 frames 52 MB).
// Host only: under qemu the emulator's own memory is measured.
TEST(FeaturesCli, MemoryDoesNotGrowWithTheFile) {
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "qemu's memory, not ours";
  testing::TempDir dir;
  const auto short_clip = write_plane_wave(dir, "short.wav", 3);
  const auto long_clip = write_plane_wave(dir, "long.wav", 90);
  const long short_kb = testing::peak_rss_kb(
      EARSHOT_CLI, "features " + short_clip.string() + " --out " + (dir / "s.npy").string());
  const long long_kb = testing::peak_rss_kb(
      EARSHOT_CLI, "features " + long_clip.string() + " --out " + (dir / "l.npy").string());
  EXPECT_LT(long_kb, short_kb + 4 * 1024)
      << short_kb << " kB for 3 s, " << long_kb << " kB for 90 s";
  // What was streamed is all there: (90 s - one window) / hop + 1 = 1,053 frames.
  const io::NpyArray features = io::read_npy(dir / "l.npy");
  EXPECT_EQ(features.shape, (std::vector<std::size_t>{1053, 6, 40, 51}));
  const long localize_short_kb =
      testing::peak_rss_kb(EARSHOT_CLI, "localize --method srp-phat " + short_clip.string() +
                                            " --out " + (dir / "s.csv").string());
  const long localize_long_kb =
      testing::peak_rss_kb(EARSHOT_CLI, "localize --method srp-phat " + long_clip.string() +
                                            " --out " + (dir / "l.csv").string());
  EXPECT_LT(localize_long_kb, localize_short_kb + 4 * 1024)
      << localize_short_kb << " kB for 3 s, " << localize_long_kb << " kB for 90 s";
}

// A file that ends before its header said: found only when the stream gets there, after
// frames were written; the error names the file and no .npy (or temporary) is left.
TEST(FeaturesCli, AFileTruncatedHalfWayLeavesNoOutput) {
  testing::TempDir dir;
  const auto clip = write_plane_wave(dir, "cut.wav", 3);
  std::filesystem::resize_file(clip, std::filesystem::file_size(clip) / 2);
  const CliRun run =
      run_cli("features " + clip.string() + " --out " + (dir / "x.npy").string(), dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_THAT(run.err, HasSubstr("cut.wav"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.npy"));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().extension() == ".npy" ||
                  entry.path().filename().string().find("x.npy") != std::string::npos,
              false)
        << entry.path();
  }
}

TEST(FeaturesCli, HelpAndVersion) {
  testing::TempDir dir;
  CliRun run = run_cli("--version", dir);
  EXPECT_EQ(run.exit_code, 0);
  testing::expect_version_line(run.out, "earshot");
  run = run_cli("--help", dir);
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_THAT(run.out, HasSubstr("features"));
  run = run_cli("", dir);
  EXPECT_NE(run.exit_code, 0);
}

}  // namespace
}  // namespace earshot
