#pragma once
// The frames of a set of recordings (WAV files, or folders searched for them), for the
// commands that run a network over many frames: `earshot quantize` (calibration) and
// `earshot model --int8-vs-float`.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/core/signal_gate.hpp"
#include "earshot/io/audio_file.hpp"

namespace earshot::tools {

class RecordingFrames {
 public:
  // Every .wav under the given files and folders (sorted within a folder), read whole;
  // the frames the signal gate lets through (as at run time, where a network never sees
  // the others: calibrating on digital silence or a dead microphone would only widen the
  // int8 steps), at most max_frames of them, spread evenly over the set (0: all). Throws
  // FileError naming a missing path, a folder without WAVs or a bad file.
  RecordingFrames(const std::vector<std::string>& inputs, const ArrayGeometry& array,
                  const FeatureConfig& framing, std::size_t max_frames = 0,
                  const SignalGateOptions& gate = {});

  std::size_t size() const { return frames_.size(); }
  std::size_t gated() const { return gated_; }  // frames left out by the gate
  std::size_t file_count() const { return clips_.size(); }
  // The interleaved window of frame i.
  std::span<const float> window(std::size_t i) const;
  // "clip frame k" of frame i, for messages.
  std::string describe(std::size_t i) const;

 private:
  struct Frame {
    std::size_t clip;
    std::size_t index;
  };
  FeatureConfig framing_;
  std::size_t channels_;
  std::vector<std::filesystem::path> paths_;
  std::vector<io::AudioClip> clips_;
  std::vector<Frame> frames_;
  std::size_t gated_ = 0;
};

// |int8 - float| likelihood over every bin of every frame, the largest with where it was.
struct LikelihoodDifference {
  double largest = 0.0;
  double mean = 0.0;
  std::size_t frame = 0;  // index into the RecordingFrames
  std::size_t azimuth = 0;
};

// Both networks over every frame's features (`extractor` computes them), with a progress
// bar labelled `label`.
LikelihoodDifference int8_float_difference(const RecordingFrames& frames,
                                           FeatureExtractor& extractor, Network& reference,
                                           Network& quantized, const std::string& label);

}  // namespace earshot::tools
