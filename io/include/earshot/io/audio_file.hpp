#pragma once
// Multichannel audio files (WAV 16/24/32-bit integer or float, FLAC, and whatever
// else libsndfile reads) as float samples in [-1, 1) for integer formats.

#include <cstddef>
#include <filesystem>
#include <vector>

#include "earshot/io/error.hpp"

namespace earshot::io {

struct AudioRequirements {
  int sample_rate_hz = 48000;
  int channels = 4;
  std::size_t min_frames = 1;  // e.g. one analysis window
};

struct AudioClip {
  int sample_rate_hz = 0;
  int channels = 0;
  std::size_t frames = 0;             // samples per channel
  std::vector<float> interleaved;     // frames * channels
};

// Reads the whole file. Throws FileError naming the file when it cannot be opened,
// has another rate or channel count, holds fewer than min_frames, is truncated
// (fewer samples than its header declares, or a decoding error) or holds
// non-finite samples.
AudioClip read_audio_file(const std::filesystem::path& path, const AudioRequirements& required);

}  // namespace earshot::io
