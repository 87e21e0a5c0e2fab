#pragma once
// Multichannel audio files (WAV 16/24/32-bit integer or float, FLAC, and whatever
// else libsndfile reads) as float samples in [-1, 1) for integer formats.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "earshot/io/error.hpp"

namespace earshot::io {

// A float file's samples may exceed full scale (1.0) but not by this much (60 dB).
inline constexpr float kMaxSampleMagnitude = 1000.0f;

struct AudioRequirements {
  int sample_rate_hz = 48000;  // 0: any rate
  int channels = 4;
  std::size_t min_frames = 1;  // e.g. one analysis window
};

struct AudioClip {
  int sample_rate_hz = 0;
  int channels = 0;
  std::size_t frames = 0;          // samples per channel
  std::vector<float> interleaved;  // frames * channels
};

// An audio file read a block at a time, so that memory does not grow with its length.
// The constructor checks the header (throws FileError naming the file when it cannot be
// opened, has another rate or channel count, holds fewer than min_frames, or its data
// chunk is cut short); read() checks what it decodes.
class AudioFileReader {
 public:
  AudioFileReader(const std::filesystem::path& path, const AudioRequirements& required);
  ~AudioFileReader();
  AudioFileReader(AudioFileReader&&) noexcept;
  AudioFileReader& operator=(AudioFileReader&&) noexcept;

  int sample_rate_hz() const { return sample_rate_hz_; }
  int channels() const { return channels_; }
  std::size_t frames() const { return frames_; }      // as the header declares
  std::size_t position() const { return position_; }  // frames read so far
  const std::filesystem::path& path() const { return path_; }

  // Fills `interleaved` (a whole number of frames) with the next frames and returns how
  // many; fewer only at the end of the file, 0 after it. Throws FileError naming the file
  // and the frame when the file ends before its header said, fails to decode, or holds a
  // non-finite sample or one beyond kMaxSampleMagnitude.
  std::size_t read(std::span<float> interleaved);
  // Back to the first frame (a replay that repeats the file). Throws FileError naming
  // the file when it cannot seek.
  void rewind();

 private:
  struct File;
  std::filesystem::path path_;
  std::unique_ptr<File> file_;
  int sample_rate_hz_ = 0;
  int channels_ = 0;
  std::size_t frames_ = 0;
  std::size_t position_ = 0;
};

// Reads the whole file (with AudioFileReader's checks). Throws FileError naming the file when it
// cannot be opened, has another rate or channel count, holds fewer than min_frames, is truncated
// (fewer samples than its header declares, or a decoding error) or holds
// non-finite samples.
AudioClip read_audio_file(const std::filesystem::path& path, const AudioRequirements& required);

// Writes a 16-bit PCM WAV whole or not at all (a temporary file renamed at the end).
// Samples are clipped to [-1, 1]. Throws FileError naming the file.
void write_wav16(const std::filesystem::path& path, std::span<const float> interleaved,
                 int channels, int sample_rate_hz);

}  // namespace earshot::io
