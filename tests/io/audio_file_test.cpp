#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "earshot/core/feature_config.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/audio_windows.hpp"
#include "support/test_support.hpp"

namespace earshot::io {
namespace {

using ::testing::HasSubstr;

// A 16-bit ramp over the whole range, -32000..32000.
int ramp_value(std::size_t n) { return static_cast<int>(n % 2001) * 32 - 32000; }

// Writes `frames` frames of a known ramp with libsndfile.
void write_test_file(const std::filesystem::path& path, int format, int rate, int channels,
                     std::size_t frames) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  // Integers scaled to the top 16 bits, written as int so that libsndfile stores them
  // exactly in every integer width (it writes doubles with a 32767 scale).
  std::vector<int> samples(frames * static_cast<std::size_t>(channels));
  for (std::size_t n = 0; n < samples.size(); ++n) samples[n] = ramp_value(n) * 65536;
  if ((format & SF_FORMAT_SUBMASK) == SF_FORMAT_FLOAT) {
    std::vector<float> floats(samples.size());
    for (std::size_t n = 0; n < samples.size(); ++n)
      floats[n] = static_cast<float>(ramp_value(n)) / 32768.0f;
    ASSERT_EQ(sf_writef_float(f, floats.data(), static_cast<sf_count_t>(frames)),
              static_cast<sf_count_t>(frames));
  } else {
    ASSERT_EQ(sf_writef_int(f, samples.data(), static_cast<sf_count_t>(frames)),
              static_cast<sf_count_t>(frames));
  }
  sf_close(f);
}

std::string error_of(const std::filesystem::path& path, const AudioRequirements& required = {}) {
  try {
    read_audio_file(path, required);
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

struct FormatCase {
  const char* name;
  int format;
};

void PrintTo(const FormatCase& c, std::ostream* os) { *os << c.name; }

class AudioFormats : public ::testing::TestWithParam<FormatCase> {};

TEST_P(AudioFormats, ReadsExactSamples) {
  testing::TempDir dir;
  const auto path = dir / (std::string(GetParam().name) + ".audio");
  write_test_file(path, GetParam().format, 48000, 4, 5000);
  const AudioClip clip = read_audio_file(path, {});
  EXPECT_EQ(clip.frames, 5000u);
  EXPECT_EQ(clip.channels, 4);
  ASSERT_EQ(clip.interleaved.size(), 20000u);
  for (std::size_t n = 0; n < clip.interleaved.size(); ++n) {
    // int16 / 32768, as the authors' pipeline reads 16-bit audio, in every format.
    const float expected = static_cast<float>(ramp_value(n)) / 32768.0f;
    ASSERT_EQ(clip.interleaved[n], expected) << "sample " << n;
  }
}

INSTANTIATE_TEST_SUITE_P(WavAndFlac, AudioFormats,
                         ::testing::Values(FormatCase{"wav16", SF_FORMAT_WAV | SF_FORMAT_PCM_16},
                                           FormatCase{"wav24", SF_FORMAT_WAV | SF_FORMAT_PCM_24},
                                           FormatCase{"wav32", SF_FORMAT_WAV | SF_FORMAT_PCM_32},
                                           FormatCase{"wavfloat", SF_FORMAT_WAV | SF_FORMAT_FLOAT},
                                           FormatCase{"flac16", SF_FORMAT_FLAC | SF_FORMAT_PCM_16},
                                           FormatCase{"flac24", SF_FORMAT_FLAC | SF_FORMAT_PCM_24}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(AudioFileErrors, WrongSampleRate) {
  testing::TempDir dir;
  const auto path = dir / "rate.wav";
  write_test_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 4, 100);
  const std::string message = error_of(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("sample rate 16000 Hz, expected 48000 Hz"));
}

TEST(AudioFileErrors, WrongChannelCount) {
  testing::TempDir dir;
  const auto path = dir / "stereo.flac";
  write_test_file(path, SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 48000, 2, 100);
  const std::string message = error_of(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("2 channel(s), expected 4"));
}

TEST(AudioFileErrors, EmptyFile) {
  testing::TempDir dir;
  const auto header_only = dir / "empty.wav";
  write_test_file(header_only, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 48000, 4, 0);
  EXPECT_THAT(error_of(header_only), HasSubstr("holds no samples"));
  const auto zero_bytes = dir / "zero.wav";
  std::ofstream{zero_bytes};
  const std::string message = error_of(zero_bytes);
  EXPECT_THAT(message, HasSubstr(zero_bytes.string()));
  EXPECT_THAT(message, HasSubstr("cannot read as audio"));
}

TEST(AudioFileErrors, TooShortForOneWindow) {
  testing::TempDir dir;
  const auto path = dir / "short.wav";
  write_test_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 48000, 4, 1000);
  AudioRequirements required;
  required.min_frames = 8192;
  EXPECT_THAT(error_of(path, required), HasSubstr("1000 frames, expected at least 8192"));
}

TEST(AudioFileErrors, TruncatedWav) {
  testing::TempDir dir;
  const auto path = dir / "cut.wav";
  write_test_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 48000, 4, 10000);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 8000 * 8);
  const std::string message = error_of(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("truncated"));
  EXPECT_THAT(message, HasSubstr("declares 10000 frames"));
  EXPECT_THAT(message, HasSubstr("the file holds 2000"));
}

TEST(AudioFileErrors, TruncatedFlac) {
  testing::TempDir dir;
  const auto path = dir / "cut.flac";
  write_test_file(path, SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 48000, 4, 48000);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  const std::string message = error_of(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("truncated"));
}

TEST(AudioFileErrors, UnreadablePaths) {
  testing::TempDir dir;
  EXPECT_THAT(error_of(dir / "missing.wav"), HasSubstr("no such file"));
  EXPECT_THAT(error_of(dir.path()), HasSubstr("is a directory, expected an audio file"));
  const auto text = dir / "notes.wav";
  std::ofstream(text) << "this is not audio\n";
  EXPECT_THAT(error_of(text), HasSubstr("cannot read as audio"));
}

// A 4-channel 48 kHz float WAV of `samples` as they are (NaN and huge values included:
// libsndfile's float writer does not check).
void write_float_wav(const std::filesystem::path& path, const std::vector<float>& samples) {
  SF_INFO info{};
  info.samplerate = 48000;
  info.channels = 4;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  const auto frames = static_cast<sf_count_t>(samples.size() / 4);
  ASSERT_EQ(sf_writef_float(f, samples.data(), frames), frames);
  sf_close(f);
}

TEST(AudioFileErrors, NonFiniteSamples) {
  testing::TempDir dir;
  const auto path = dir / "nan.wav";
  std::vector<float> samples(400, 0.1f);
  samples[7 * 4 + 2] = NAN;
  write_float_wav(path, samples);
  EXPECT_THAT(error_of(path), HasSubstr("non-finite sample at frame 7"));
}

// Huge but finite samples (they made MUSIC drop every frame without a word) are no audio.
TEST(AudioFileErrors, AbsurdlyLargeSamples) {
  testing::TempDir dir;
  const auto path = dir / "huge.wav";
  std::vector<float> samples(400, 2.0f);  // over full scale, still audio
  samples[9 * 4 + 1] = 1e30f;
  write_float_wav(path, samples);
  EXPECT_THAT(error_of(path),
              HasSubstr("huge.wav': sample 1e+30 at frame 9, beyond +-1000 (full scale is +-1)"));
}

// Streaming: read in blocks of an odd size, the file gives the same samples as read whole,
// and the reader stops at the header's frame count.
TEST(AudioFileReader, ReadsInBlocksWhatReadingWholeGives) {
  testing::TempDir dir;
  const auto path = dir / "ramp.wav";
  write_test_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 48000, 4, 10000);
  AudioRequirements four;
  const AudioClip whole = read_audio_file(path, four);
  AudioFileReader reader(path, four);
  EXPECT_EQ(reader.frames(), 10000u);
  std::vector<float> streamed, block(999 * 4);
  while (const std::size_t got = reader.read(block)) {
    streamed.insert(streamed.end(), block.begin(), block.begin() + static_cast<long>(got * 4));
  }
  EXPECT_EQ(reader.position(), 10000u);
  EXPECT_EQ(streamed, whole.interleaved);
  EXPECT_EQ(reader.read(block), 0u);
}

// A bad sample far into a file is found when the reading gets there, and named by its
// frame; what came before it was read.
TEST(AudioFileReader, FindsANonFiniteSampleWhenItGetsThere) {
  testing::TempDir dir;
  const auto path = dir / "late-nan.wav";
  std::vector<float> samples(20000 * 4, 0.1f);
  samples[15000 * 4 + 1] = INFINITY;
  write_float_wav(path, samples);
  AudioFileReader reader(path, AudioRequirements{});
  std::vector<float> block(10000 * 4);
  EXPECT_EQ(reader.read(block), 10000u);
  try {
    (void)reader.read(block);
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("late-nan.wav': non-finite sample at frame 15000"));
  }
}

// The windows of a streamed file are the slices [k * hop, k * hop + window) of the whole
// clip, and there are as many as frame_count says.
TEST(AudioWindows, AreTheSlicesOfTheWholeClip) {
  testing::TempDir dir;
  const auto path = dir / "ramp.wav";
  write_test_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 48000, 4, 30000);
  const AudioClip whole = read_audio_file(path, AudioRequirements{});
  FeatureConfig framing;  // window 8192, hop 4096: (30000 - 8192) / 4096 + 1 = 6 frames
  AudioWindows windows(AudioFileReader(path, AudioRequirements{}), framing);
  ASSERT_EQ(windows.frames(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    const std::span<const float> window = windows.next();
    ASSERT_EQ(window.size(), 8192u * 4);
    const auto first = whole.interleaved.begin() + static_cast<long>(k * 4096 * 4);
    EXPECT_TRUE(std::equal(window.begin(), window.end(), first)) << "frame " << k;
  }
  EXPECT_TRUE(windows.next().empty());
}

}  // namespace
}  // namespace earshot::io
