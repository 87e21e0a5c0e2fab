#pragma once
// A localization method: one frame of audio in, a 360-bin azimuth score out (bin i is
// azimuth i degrees), decoded by the shared peak rule. Baselines and networks both
// implement it, so tools and the daemon choose a method by name.

#include <cstddef>
#include <optional>
#include <span>
#include <string>

namespace earshot {

class Localizer {
 public:
  virtual ~Localizer() = default;
  virtual std::string name() const = 0;
  // Samples per frame, interleaved (window * channels).
  virtual std::size_t input_size() const = 0;
  // Writes kAzimuthBins scores; higher means more likely a source. No allocation.
  virtual void localize(std::span<const float> interleaved_window, std::span<float> scores) = 0;
  // The detection threshold chosen for these scores when the method was made (a network's
  // model file holds one chosen on its validation split); none: kDefaultDetectionThreshold.
  virtual std::optional<float> detection_threshold() const { return std::nullopt; }
  // How many frames' maps that threshold was chosen for, averaged (core/likelihood_average
  // .hpp; the model file's, as its threshold); none: 1, each frame alone.
  virtual std::optional<std::size_t> average_frames() const { return std::nullopt; }
};

}  // namespace earshot
