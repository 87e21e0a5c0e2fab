#pragma once
// The analysis windows of an audio file, one after another, read as they are needed:
// frame k covers samples [k * hop, k * hop + window), and only one window is in memory.

#include <cstddef>
#include <span>
#include <vector>

#include "earshot/core/feature_config.hpp"
#include "earshot/io/audio_file.hpp"

namespace earshot::io {

class AudioWindows {
 public:
  AudioWindows(AudioFileReader file, const FeatureConfig& framing);

  std::size_t frames() const { return frames_; }  // whole windows in the file
  std::size_t channels() const { return channels_; }
  const std::filesystem::path& path() const { return file_.path(); }

  // The next window (interleaved, window * channels samples), or an empty span after the
  // last. Throws io::FileError when the file turns out truncated or corrupt.
  std::span<const float> next();

 private:
  AudioFileReader file_;
  std::size_t window_, hop_, channels_, frames_;
  std::size_t next_frame_ = 0;
  std::vector<float> buffer_;
};

}  // namespace earshot::io
