#include "earshot/io/audio_windows.hpp"

#include <algorithm>
#include <stdexcept>

#include "earshot/core/framing.hpp"

namespace earshot::io {

AudioWindows::AudioWindows(AudioFileReader file, const FeatureConfig& framing)
    : file_(std::move(file)),
      window_(framing.window),
      hop_(framing.hop),
      channels_(static_cast<std::size_t>(file_.channels())),
      frames_(frame_count(file_.frames(), framing)),
      buffer_(window_ * channels_) {
  if (hop_ == 0 || hop_ > window_)
    throw std::invalid_argument("AudioWindows: hop outside (0, window]");
}

std::span<const float> AudioWindows::next() {
  if (next_frame_ >= frames_) return {};
  if (next_frame_ == 0) {
    (void)file_.read(buffer_);  // frames_ > 0: the file holds a whole window
  } else {
    // Slide by one hop: the overlap stays, the hop's new samples are read behind it.
    const std::size_t keep = (window_ - hop_) * channels_;
    std::copy(buffer_.end() - static_cast<std::ptrdiff_t>(keep), buffer_.end(), buffer_.begin());
    (void)file_.read(std::span<float>(buffer_).subspan(keep));
  }
  ++next_frame_;
  return buffer_;
}

}  // namespace earshot::io
