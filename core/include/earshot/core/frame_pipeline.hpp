#pragma once
// The one owner of "stream position -> hop -> window" (docs/DESIGN.md, frames and timing),
// with no I/O, threads or clocks. Chunks of any size arrive with their stream position;
// the pipeline lays them on the stream's hop grid (frame k covers samples [k*hop,
// k*hop + window)) and, whenever a window is complete, runs the localization method and
// the peak decoding on it. A chunk that does not follow the previous one (an xrun, a
// skipped backlog, a restart) starts a new window on the grid instead of gluing unrelated
// audio together; those restarts are counted.
//
//   std::size_t used = 0;
//   while (used < frames) {
//     used += pipeline.append(chunk.subspan(used * channels), first_frame + used);
//     if (pipeline.window_ready()) pipeline.process(result);
//   }

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/head_pose.hpp"
#include "earshot/core/likelihood_average.hpp"
#include "earshot/core/localizer.hpp"
#include "earshot/core/signal_gate.hpp"
#include "earshot/core/speaker_tracker.hpp"

namespace earshot {

struct FrameResult {
  std::uint64_t frame_index = 0;        // frame k covers samples [k*hop, k*hop + window)
  std::uint64_t last_sample_index = 0;  // the frame's time is its last sample's
  std::size_t count = 0;                // predictions[0..count), best first
  std::array<Prediction, 10> predictions{};
  // The map the predictions were decoded from: the method's, averaged with the frames
  // before it when the pipeline averages (likelihood_average.hpp).
  std::array<float, kAzimuthBins> likelihood{};
  GateResult gate;  // not open: the method did not run, the likelihood is all zero
  // Whether the predictions and tracks are in the robot's base frame (process() was given
  // the head's pose) or in the array's; the likelihood is always the array's.
  bool base_frame = false;
  // With tracking on: the confirmed speakers after this frame, by id: the active ones, and
  // the coasting ones too when TrackerOptions::report_coasting.
  bool tracked = false;
  std::size_t track_count = 0;
  std::array<TrackedSource, SpeakerTracker::kMaxTracks> tracks{};
};

// One source a frame reports (on DDS, in JSON lines): a track when tracking is on, else a
// raw peak (track id 0, no velocity, state kUntrackedState).
struct ReportedSource {
  double azimuth_deg = 0;
  double velocity_deg_s = 0;
  float score = 0;
  std::uint32_t track_id = 0;
  const char* state = kUntrackedState;
};
inline std::size_t reported_source_count(const FrameResult& frame) {
  return frame.tracked ? frame.track_count : frame.count;
}
inline ReportedSource reported_source(const FrameResult& frame, std::size_t k) {
  if (!frame.tracked) {
    const Prediction& p = frame.predictions[k];
    return {p.azimuth_deg, 0.0, p.score, 0, kUntrackedState};
  }
  const TrackedSource& t = frame.tracks[k];
  return {t.azimuth_deg, t.velocity_deg_s, t.score, t.id, to_string(t.state)};
}

class FramePipeline {
 public:
  FramePipeline(std::unique_ptr<Localizer> localizer, std::size_t channels,
                const FeatureConfig& framing = {}, const DecodeOptions& decode = {},
                const SignalGateOptions& gate = {},
                const std::optional<TrackerOptions>& tracking = std::nullopt,
                std::size_t average_frames = 1);

  std::size_t channels() const { return channels_; }
  std::size_t hop_frames() const { return framing_.hop; }
  std::size_t window_frames() const { return framing_.window; }
  const Localizer& localizer() const { return *localizer_; }
  const DecodeOptions& decode_options() const { return decode_; }
  std::size_t average_frames() const { return average_.frames(); }

  // Takes interleaved frames from the start of `chunk`, whose first frame has stream
  // index `first_frame`, until the chunk ends or a window is complete; returns how many
  // frames it took (all of them, or fewer when window_ready()). Frames before the grid's
  // first hop boundary (after a restart) are taken and dropped. No allocation.
  std::size_t append(std::span<const float> chunk, std::uint64_t first_frame);

  // A whole window is waiting for process().
  bool window_ready() const { return filled_ == framing_.window; }
  // The ready window's last frame: where in the appended chunk the frame ends.
  std::uint64_t ready_last_frame() const { return window_end_ - 1; }

  // Runs the signal gate, and unless it closes, the method, the average over the frames
  // before (with average_frames > 1; emptied by a closed gate, a restart and reset(), and
  // turned by the head's `pose`) and the decoding on the ready window into `out`, then
  // the tracker (if on) with the frame's peaks at its last
  // sample's stream time (a closed gate: no peaks, the tracks coast); then slides the
  // window by one hop. With the head's `pose` at the frame's time, the peaks are turned
  // into the robot's base frame before tracking (head_pose.hpp), so tracks stay put while
  // the head turns; the tracks start again (with new identities) whenever the frame
  // changes (a pose comes or goes): azimuths of the two frames cannot be followed as one.
  // A prediction's bin stays its likelihood bin, in the array's frame. Throws
  // std::logic_error when no window is ready. No allocation.
  void process(FrameResult& out, const std::optional<HeadPose>& pose = std::nullopt);

  // Frames still missing to complete the hop being filled (at least 1): what a caller
  // waiting for audio waits for.
  std::size_t frames_to_next_hop() const {
    return started_ ? framing_.hop - filled_ % framing_.hop : 1;
  }

  // Forget the window and the maps averaged (the next chunk starts a new one, wherever it
  // is). The tracks are kept: the stream goes on.
  void reset() {
    started_ = false;
    average_.clear();
  }
  // Windows restarted because a chunk did not follow the previous one.
  std::uint64_t restarts() const { return restarts_; }

 private:
  void restart_at(std::uint64_t first_frame);

  std::unique_ptr<Localizer> localizer_;
  std::size_t channels_;
  FeatureConfig framing_;
  DecodeOptions decode_;
  SignalGateOptions gate_;
  std::optional<SpeakerTracker> tracker_;
  LikelihoodAverage average_;
  std::vector<float> window_;     // window * channels, oldest frame first
  std::size_t filled_ = 0;        // frames in window_
  std::uint64_t window_end_ = 0;  // stream index one past window_'s last filled frame
  std::uint64_t next_frame_ = 0;  // where the next chunk must start to continue the stream
  bool started_ = false;
  std::uint64_t restarts_ = 0;
  bool base_frame_ = false;  // the frame the tracks are in
};

}  // namespace earshot
