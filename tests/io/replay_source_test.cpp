// ReplaySource: a file played several times back to back is one unbroken stream, each
// chunk stamped with its stream position and time, and its samples those of the file at
// that position modulo the file's length.
#include "earshot/io/replay_source.hpp"

#include <gtest/gtest.h>
#include <sndfile.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <thread>
#include <vector>

#include "support/test_support.hpp"

namespace earshot::io {
namespace {

constexpr std::size_t kChannels = 4;
constexpr std::size_t kFileFrames = 10'000;  // not a multiple of the chunk: a short last chunk

// Sample (frame k, channel c) encodes both, exactly representable in float.
float sample_at(std::size_t k, std::size_t c) {
  return static_cast<float>(k) / 16384.0f + static_cast<float>(c) / 4.0f - 0.5f;
}

void write_counting_wav(const std::filesystem::path& path) {
  std::vector<float> samples(kFileFrames * kChannels);
  for (std::size_t k = 0; k < kFileFrames; ++k) {
    for (std::size_t c = 0; c < kChannels; ++c) samples[k * kChannels + c] = sample_at(k, c);
  }
  SF_INFO info{};
  info.samplerate = 48000;
  info.channels = static_cast<int>(kChannels);
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  ASSERT_EQ(sf_writef_float(f, samples.data(), static_cast<sf_count_t>(kFileFrames)),
            static_cast<sf_count_t>(kFileFrames));
  sf_close(f);
}

AudioFileReader open_counting_wav(const std::filesystem::path& path) {
  AudioRequirements required;
  required.sample_rate_hz = 48000;
  required.channels = static_cast<int>(kChannels);
  return AudioFileReader(path, required);
}

TEST(ReplaySource, RepeatsTheFileAsOneUnbrokenStream) {
  testing::TempDir dir;
  const auto path = dir / "count.wav";
  write_counting_wav(path);
  constexpr std::size_t kChunk = 1024;
  constexpr std::uint64_t kRepeats = 3;
  ReplaySource source(open_counting_wav(path), kChunk, ReplayPace::fast, kRepeats);
  // A ring smaller than the stream: the fast replay waits for the reader.
  AudioRing ring(kChannels, 4 * kChunk, 256);
  std::atomic<bool> stop{false};
  std::thread producer([&] { source.run(ring, stop); });

  std::uint64_t expected_first = 0;
  std::size_t chunks = 0, wrong_samples = 0;
  std::vector<float> chunk(kChunk * kChannels);
  while (expected_first < kRepeats * kFileFrames) {
    ChunkStamp stamp;
    if (!ring.try_read(stamp, chunk)) {
      std::this_thread::yield();
      continue;
    }
    ++chunks;
    ASSERT_EQ(stamp.first_frame, expected_first) << "chunk " << chunks;
    // Fast replay stamps the time from the start of the stream.
    EXPECT_EQ(stamp.time_ns,
              static_cast<std::int64_t>(static_cast<double>(stamp.first_frame) / 48000.0 * 1e9));
    for (std::size_t k = 0; k < stamp.frames; ++k) {
      const std::size_t in_file = static_cast<std::size_t>((stamp.first_frame + k) % kFileFrames);
      for (std::size_t c = 0; c < kChannels; ++c) {
        wrong_samples += chunk[k * kChannels + c] != sample_at(in_file, c);
      }
    }
    expected_first += stamp.frames;
  }
  producer.join();
  EXPECT_EQ(expected_first, kRepeats * kFileFrames);
  EXPECT_EQ(wrong_samples, 0u);
  // Each pass: nine full chunks and one of 784 frames.
  EXPECT_EQ(chunks, kRepeats * 10);
  EXPECT_EQ(source.chunks_written(), kRepeats * 10);
  ChunkStamp extra;
  EXPECT_FALSE(ring.peek(extra)) << "nothing after the last pass";
}

TEST(ReplaySource, RefusesZeroRepeats) {
  testing::TempDir dir;
  const auto path = dir / "count.wav";
  write_counting_wav(path);
  EXPECT_THROW(ReplaySource(open_counting_wav(path), 1024, ReplayPace::fast, 0),
               std::invalid_argument);
}

TEST(AudioFileReader, RewindReadsTheFileAgainFromItsStart) {
  testing::TempDir dir;
  const auto path = dir / "count.wav";
  write_counting_wav(path);
  AudioFileReader reader = open_counting_wav(path);
  std::vector<float> all(kFileFrames * kChannels);
  ASSERT_EQ(reader.read(all), kFileFrames);
  EXPECT_EQ(reader.read(all), 0u);
  reader.rewind();
  EXPECT_EQ(reader.position(), 0u);
  std::vector<float> first(8 * kChannels);
  ASSERT_EQ(reader.read(first), 8u);
  for (std::size_t c = 0; c < kChannels; ++c) EXPECT_EQ(first[7 * kChannels + c], sample_at(7, c));
}

}  // namespace
}  // namespace earshot::io
