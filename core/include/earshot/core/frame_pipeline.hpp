#pragma once
// The per-hop pipeline of the daemon and of replay (DESIGN.md data flow), with no I/O,
// threads or clocks: hops of 4096 samples in, each completing an 8192-sample window;
// the window goes through a localization method and the peak decoding. Samples carry
// their stream position, so a gap (an xrun, a skipped hop) restarts the window rather
// than gluing unrelated audio together.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/localizer.hpp"

namespace earshot {

struct FrameResult {
  std::uint64_t frame_index = 0;       // frame k covers samples [k*hop, k*hop + window)
  std::uint64_t last_sample_index = 0;  // the frame's time is its last sample's
  std::size_t count = 0;               // predictions[0..count), best first
  std::array<Prediction, 10> predictions{};
  std::array<float, kAzimuthBins> likelihood{};
};

class FramePipeline {
 public:
  FramePipeline(std::unique_ptr<Localizer> localizer, std::size_t channels,
                const FeatureConfig& framing = {}, const DecodeOptions& decode = {});

  std::size_t hop_samples() const { return framing_.hop * channels_; }  // interleaved
  const Localizer& localizer() const { return *localizer_; }

  // One hop of interleaved samples whose first sample has stream index
  // `first_sample_index` (a multiple of the hop). Returns true and fills `out` when it
  // completes a frame. A hop that does not follow the previous one starts a new window.
  // No allocation.
  bool push_hop(std::span<const float> hop, std::uint64_t first_sample_index, FrameResult& out);

  // Forget the window (e.g. after a capture discontinuity).
  void reset() { filled_hops_ = 0; }

 private:
  std::unique_ptr<Localizer> localizer_;
  std::size_t channels_;
  FeatureConfig framing_;
  DecodeOptions decode_;
  std::vector<float> window_;  // window * channels, oldest hop first
  std::size_t filled_hops_ = 0;
  std::uint64_t next_sample_index_ = 0;
};

}  // namespace earshot
