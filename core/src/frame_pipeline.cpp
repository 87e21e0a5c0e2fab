#include "earshot/core/frame_pipeline.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace earshot {

FramePipeline::FramePipeline(std::unique_ptr<Localizer> localizer, std::size_t channels,
                             const FeatureConfig& framing, const DecodeOptions& decode,
                             const SignalGateOptions& gate,
                             const std::optional<TrackerOptions>& tracking,
                             std::size_t average_frames)
    : localizer_(std::move(localizer)),
      channels_(channels),
      framing_(framing),
      decode_(decode),
      gate_(gate),
      average_(average_frames),
      window_(framing.window * channels) {
  if (tracking) tracker_.emplace(*tracking);
  framing_.validate();
  if (channels_ == 0) throw std::invalid_argument("frame pipeline: no channel");
  if (framing_.window % framing_.hop != 0) {
    throw std::invalid_argument("frame pipeline: the window must be a whole number of hops");
  }
  if (!localizer_ || localizer_->input_size() != window_.size()) {
    throw std::invalid_argument("frame pipeline: the method expects " +
                                std::to_string(localizer_ ? localizer_->input_size() : 0) +
                                " samples per frame, the framing gives " +
                                std::to_string(window_.size()));
  }
}

void FramePipeline::restart_at(std::uint64_t first_frame) {
  if (started_) ++restarts_;
  average_.clear();  // the audio before the gap is not this frame's past
  // The new window starts on the hop grid: the first hop boundary at or after the chunk.
  const std::uint64_t hop = framing_.hop;
  window_end_ = (first_frame + hop - 1) / hop * hop;
  filled_ = 0;
  started_ = true;
}

std::size_t FramePipeline::append(std::span<const float> chunk, std::uint64_t first_frame) {
  if (chunk.size() % channels_ != 0) {
    throw std::invalid_argument("frame pipeline: a chunk of " + std::to_string(chunk.size()) +
                                " samples is not whole frames of " + std::to_string(channels_) +
                                " channels");
  }
  const std::size_t frames = chunk.size() / channels_;
  if (frames == 0 || window_ready()) return 0;
  if (!started_ || first_frame != next_frame_) restart_at(first_frame);

  std::size_t taken = 0;
  if (first_frame < window_end_) {  // only right after a restart: before the grid starts
    taken = static_cast<std::size_t>(std::min<std::uint64_t>(frames, window_end_ - first_frame));
  }
  const std::size_t copied = std::min(frames - taken, framing_.window - filled_);
  std::copy_n(chunk.data() + taken * channels_, copied * channels_,
              window_.data() + filled_ * channels_);
  filled_ += copied;
  window_end_ += copied;
  taken += copied;
  next_frame_ = first_frame + taken;
  return taken;
}

void FramePipeline::process(FrameResult& out, const std::optional<HeadPose>& pose) {
  if (!window_ready()) throw std::logic_error("frame pipeline: process() without a whole window");
  out.last_sample_index = window_end_ - 1;
  out.frame_index = (window_end_ - framing_.window) / framing_.hop;
  out.gate = gate_frame(window_, channels_, gate_);
  if (out.gate.verdict == GateVerdict::open) {
    localizer_->localize(window_, out.likelihood);
    average_.add(out.likelihood, pose);
    out.count = decode_likelihood(out.likelihood, decode_, out.predictions);
    if (pose) {
      for (std::size_t k = 0; k < out.count; ++k) {
        out.predictions[k].azimuth_deg =
            head_to_base_azimuth_deg(out.predictions[k].azimuth_deg, *pose);
      }
    }
  } else {
    average_.clear();
    out.likelihood.fill(0.0f);
    out.count = 0;
  }
  out.base_frame = pose.has_value();
  out.tracked = tracker_.has_value();
  out.track_count = 0;
  if (tracker_) {
    const double time_s = static_cast<double>(out.last_sample_index) / framing_.sample_rate_hz;
    if (time_s < tracker_->last_time_s()) tracker_->reset();       // a stream that started again
    if (out.base_frame != base_frame_) tracker_->forget_tracks();  // azimuths in another frame
    base_frame_ = out.base_frame;
    const bool coasting = tracker_->options().report_coasting;
    for (const TrackedSource& t : tracker_->update({out.predictions.data(), out.count}, time_s)) {
      if (coasting || t.state == TrackState::active) out.tracks[out.track_count++] = t;
    }
  }
  // Slide by one hop: the newer hops become the start of the next window.
  const std::size_t hop_samples = framing_.hop * channels_;
  std::move(window_.begin() + static_cast<std::ptrdiff_t>(hop_samples), window_.end(),
            window_.begin());
  filled_ -= framing_.hop;
}

}  // namespace earshot
