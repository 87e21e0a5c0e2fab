#pragma once
// Multichannel audio files (WAV 16/24/32-bit integer or float, FLAC, and whatever
// else libsndfile reads) as float samples in [-1, 1) for integer formats.

#include <cstddef>
#include <filesystem>
#include <span>
#include <vector>

#include "earshot/io/error.hpp"

namespace earshot::io {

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

// Reads the whole file. Throws FileError naming the file when it cannot be opened,
// has another rate or channel count, holds fewer than min_frames, is truncated
// (fewer samples than its header declares, or a decoding error) or holds
// non-finite samples.
AudioClip read_audio_file(const std::filesystem::path& path, const AudioRequirements& required);

// Writes a 16-bit PCM WAV whole or not at all (a temporary file renamed at the end).
// Samples are clipped to [-1, 1]. Throws FileError naming the file.
void write_wav16(const std::filesystem::path& path, std::span<const float> interleaved,
                 int channels, int sample_rate_hz);

}  // namespace earshot::io
