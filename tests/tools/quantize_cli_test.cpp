// `earshot quantize`, `earshot model --int8-vs-float` and `earshot localize --precision`
// end to end on the shipped CNN-GCCFB and a reference recording.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "earshot/io/audio_file.hpp"
#include "support/test_support.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using testing::run_cli;

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(QuantizeCli, QuantizesAModelThatLocalizesInInt8) {
  testing::TempDir dir;
  const std::string model = testing::source_tree("models/cnn-gccfb.eshm").string();
  const std::string clip = testing::test_data("ref_one_speaker.wav").string();
  const std::string out = (dir / "cnn-int8.eshm").string();
  const CliRun quantize =
      run_cli("quantize " + model + " --calibration " + clip + " --out " + out, dir);
  ASSERT_EQ(quantize.exit_code, 0) << quantize.err;
  EXPECT_THAT(quantize.out, HasSubstr("cnn-gccfb quantized on 34 frames of 1 file(s)"));

  const CliRun described = run_cli("model " + out, dir);
  ASSERT_EQ(described.exit_code, 0) << described.err;
  EXPECT_THAT(described.out, HasSubstr("int8 tensors: yes"));
  EXPECT_THAT(described.out, HasSubstr("calibration_frames = 34"));

  const CliRun compared = run_cli("model " + out + " --int8-vs-float " + clip, dir);
  ASSERT_EQ(compared.exit_code, 0) << compared.err;
  EXPECT_THAT(compared.out, HasSubstr("int8 vs float: 34 frames of 1 file(s)"));

  // Both precisions give a prediction in every frame at threshold 0.
  for (const char* precision : {"int8", "float"}) {
    const CliRun localized = run_cli("localize --method cnn --model " + out + " --precision " +
                                         precision + " --threshold 0 " + clip,
                                     dir);
    ASSERT_EQ(localized.exit_code, 0) << localized.err;
    EXPECT_GE(lines(localized.out), 35u) << precision;  // header + >= 1 row per frame
  }
}

// Frames the signal gate closes on never reach a network at run time, so calibration
// leaves them out: a reference clip followed by 2 s of digital silence calibrates on its
// 34 frames and the 2 that overlap its end; the 21 frames wholly in the silence are
// counted as gated.
TEST(QuantizeCli, CalibrationLeavesOutTheFramesTheSignalGateClosesOn) {
  testing::TempDir dir;
  io::AudioRequirements pepper;
  pepper.channels = 4;
  io::AudioClip clip = io::read_audio_file(testing::test_data("ref_one_speaker.wav"), pepper);
  clip.interleaved.resize(clip.interleaved.size() + 4 * 96000, 0.0f);
  io::write_wav16(dir / "then_silence.wav", clip.interleaved, 4, 48000);
  const std::string model = testing::source_tree("models/cnn-gccfb.eshm").string();
  const CliRun quantize =
      run_cli("quantize " + model + " --calibration " + (dir / "then_silence.wav").string() +
                  " --out " + (dir / "cnn-int8.eshm").string(),
              dir);
  ASSERT_EQ(quantize.exit_code, 0) << quantize.err;
  EXPECT_THAT(quantize.out,
              HasSubstr("quantized on 36 frames of 1 file(s) (21 left out by the signal gate)"));
}

TEST(QuantizeCli, CalibrationPathsWithQuotesAndBackslashesKeepTheMetadataValid) {
  testing::TempDir dir;
  const std::filesystem::path odd = dir / "cal \"x\\y\".wav";  // cal "x\y".wav
  std::filesystem::copy_file(testing::test_data("ref_noise_only.wav"), odd);
  const std::string out = (dir / "q.eshm").string();
  // Many calibration names (the metadata must not be cut short); 20 frames of them, so that
  // the emulated builds stay quick.
  std::string calibration;
  for (int i = 0; i < 40; ++i) calibration += " '" + odd.string() + "'";
  const CliRun quantize =
      run_cli("quantize " + testing::source_tree("models/mlp-gcc.eshm").string() +
                  " --calibration" + calibration + " --max-frames 20 --out " + out,
              dir);
  ASSERT_EQ(quantize.exit_code, 0) << quantize.err;
  const CliRun described = run_cli("model " + out, dir);
  ASSERT_EQ(described.exit_code, 0) << described.err;
  EXPECT_THAT(described.out, HasSubstr("calibration_frames = 20"));
  EXPECT_THAT(described.out, HasSubstr("cal \\\"x\\\\y\\\".wav"));  // TOML-escaped in the metadata
}

// Quantizing again replaces the [quantization] table and keeps what follows it: a
// [detection] table set after quantizing, as the shipped models' are (before: cut off with
// it, the threshold lost without a word), with a warning that the threshold was chosen on
// the int8 tensors just replaced.
TEST(QuantizeCli, QuantizingAgainKeepsTheThresholdAndSaysToCheckIt) {
  testing::TempDir dir;
  const std::string clip = testing::test_data("ref_noise_only.wav").string();
  std::string from = (dir / "with-threshold.eshm").string();
  const CliRun set = run_cli("model " + testing::source_tree("models/mlp-gcc.eshm").string() +
                                 " --set-threshold 0.41 --chosen-on here --average-frames 2 "
                                 "--out " +
                                 from,
                             dir);
  ASSERT_EQ(set.exit_code, 0) << set.err;
  for (const char* out : {"once.eshm", "twice.eshm"}) {
    const std::string to = (dir / out).string();
    const CliRun quantize = run_cli(
        "quantize " + from + " --calibration " + clip + " --max-frames 20 --out " + to, dir);
    ASSERT_EQ(quantize.exit_code, 0) << quantize.err;
    EXPECT_THAT(quantize.err, HasSubstr("keeps its detection threshold 0.41, chosen with the "
                                        "int8 tensors it had before"));
    const CliRun described = run_cli("model " + to, dir);
    ASSERT_EQ(described.exit_code, 0) << described.err;
    EXPECT_THAT(described.out,
                HasSubstr("detection threshold: 0.41 (chosen on here, for maps averaged over 2 "
                          "frames)"));
    EXPECT_THAT(described.out, HasSubstr("calibration_frames = 20"));
    // One [quantization] table, which says MLP-GCC's input takes two bytes.
    const std::string& text = described.out;
    std::size_t tables = 0;
    for (auto at = text.find("[quantization]"); at != std::string::npos;
         at = text.find("[quantization]", at + 1)) {
      ++tables;
    }
    EXPECT_EQ(tables, 1u) << text;
    EXPECT_THAT(text, HasSubstr("7-bit activations per tensor, the input in two bytes"));
    from = to;
  }
}

TEST(QuantizeCli, BadInputIsNamed) {
  testing::TempDir dir;
  const std::string model = testing::source_tree("models/cnn-gccfb.eshm").string();
  const CliRun missing =
      run_cli("quantize " + model + " --calibration " + (dir / "nowhere").string() + " --out " +
                  (dir / "x.eshm").string(),
              dir);
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_THAT(missing.err, HasSubstr("nowhere': no such file or folder"));

  const CliRun isa = run_cli(
      "localize --method cnn --isa avx3 " + testing::test_data("ref_one_speaker.wav").string(),
      dir);
  EXPECT_NE(isa.exit_code, 0);
  EXPECT_THAT(isa.err, HasSubstr("unknown instruction set 'avx3'"));

  const CliRun forced = testing::run_program(
      EARSHOT_CLI, "localize --method cnn " + testing::test_data("ref_one_speaker.wav").string(),
      dir, "EARSHOT_ISA=avx3");
  EXPECT_NE(forced.exit_code, 0);
  EXPECT_THAT(forced.err, HasSubstr("EARSHOT_ISA: unknown instruction set 'avx3'"));
}

// Counts are whole numbers in range, said so with the value given (before: a value past
// 64 bits was clamped to the largest without a word, and 2.5 frames taken as 2).
TEST(QuantizeCli, CountsOutOfRangeOrNotWholeAreRefusedWithTheValue) {
  testing::TempDir dir;
  const std::string model = testing::source_tree("models/cnn-gccfb.eshm").string();
  const std::string calibration = testing::test_data("ref_one_speaker.wav").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"quantize " + model + " --calibration " + calibration + " --out " +
           (dir / "x.eshm").string() + " --max-frames 99999999999999999999",
       "'99999999999999999999' is out of range (at most 18446744073709551615)"},
      {"quantize " + model + " --calibration " + calibration + " --out " +
           (dir / "x.eshm").string() + " --max-frames 0",
       "'0' is not a whole number of at least 1"},
      {"model " + model + " --int8-vs-float " + calibration + " --max-frames 2.5",
       "'2.5' is not a whole number of at least 0"},
      {"listen --count -3 --timeout 1", "'-3' is not a whole number of at least 0"},
      {"listen --count 99999999999999999999 --timeout 1", "is out of range"},
  };
  for (const auto& [arguments, expected] : cases) {
    const CliRun run = run_cli(arguments, dir);
    EXPECT_NE(run.exit_code, 0) << arguments;
    EXPECT_THAT(run.err, HasSubstr(expected)) << arguments;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.eshm"));
}

}  // namespace
}  // namespace earshot
