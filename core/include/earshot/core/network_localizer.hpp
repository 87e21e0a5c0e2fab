#pragma once
// A network as a localization method: the frame's features (the same extractor the
// training data came from) into the network; its 360 likelihoods are the scores.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/localizer.hpp"
#include "earshot/core/networks.hpp"

namespace earshot {

class NetworkLocalizer final : public Localizer {
 public:
  // Throws std::invalid_argument when the network's input does not match the features
  // this array and configuration give.
  NetworkLocalizer(std::unique_ptr<Network> network, const ArrayGeometry& array,
                   const FeatureConfig& config = {},
                   const FeatureKernels& kernels = feature_kernels(default_isa()));

  std::string name() const override { return to_string(network_->architecture()); }
  Network& network() { return *network_; }
  std::size_t input_size() const override { return extractor_.input_size(); }
  void localize(std::span<const float> interleaved_window, std::span<float> scores) override;
  std::optional<float> detection_threshold() const override { return detection_threshold_; }
  void set_detection_threshold(std::optional<float> threshold) { detection_threshold_ = threshold; }
  std::optional<std::size_t> average_frames() const override { return average_frames_; }
  void set_average_frames(std::optional<std::size_t> frames) { average_frames_ = frames; }

  const Network& network() const { return *network_; }
  const FeatureExtractor& extractor() const { return extractor_; }

 private:
  std::unique_ptr<Network> network_;
  FeatureExtractor extractor_;
  std::vector<float> features_;
  std::optional<float> detection_threshold_;
  std::optional<std::size_t> average_frames_;
};

}  // namespace earshot
