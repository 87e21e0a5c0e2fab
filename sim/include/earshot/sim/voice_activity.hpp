#pragma once
// When a dry source signal is active: an energy detector over 10 ms frames with a
// threshold relative to the loudest frame, holes shorter than the hangover bridged,
// and bursts shorter than the minimum dropped. Used for the simulator's ground truth
// (on the clean signal, so noise does not enter into it).

#include <cstddef>
#include <span>
#include <vector>

#include "earshot/core/feature_config.hpp"

namespace earshot::sim {

struct Interval {
  std::size_t start = 0;  // first sample
  std::size_t end = 0;    // one past the last
};

struct VadOptions {
  double frame_s = 0.010;
  double threshold_db = -35.0;  // below the loudest frame's energy
  double hangover_s = 0.150;    // gaps shorter than this are bridged
  double min_duration_s = 0.050;
};

std::vector<Interval> voice_activity(std::span<const float> signal, double sample_rate_hz,
                                     const VadOptions& options = {});

// One row of docs/DESIGN.md's per-frame ground truth.
struct SourceActivity {
  std::size_t id = 0;  // the source's id in the clip (sources.csv)
  double azimuth_deg = 0;
  std::vector<Interval> active;  // in clip samples
  // A source that moves (or a head that turns): its azimuth in each frame, which then
  // replaces azimuth_deg (frames past its end keep the last).
  std::vector<double> azimuth_per_frame_deg;
};
struct FrameTruthRow {
  std::size_t frame = 0;
  std::vector<double> azimuths_deg;      // the sources active for at least half of the frame
  std::vector<std::size_t> speaker_ids;  // their ids, in the same order
};
std::vector<FrameTruthRow> frame_truth(const std::vector<SourceActivity>& sources,
                                       std::size_t clip_samples, const FeatureConfig& framing);

}  // namespace earshot::sim
