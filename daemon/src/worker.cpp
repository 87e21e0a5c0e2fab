#include "earshot/daemon/worker.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <thread>

namespace earshot::daemon {

Worker::Worker(io::AudioRing& ring, FramePipeline& pipeline, FrameSink& sink,
               const WorkerOptions& options)
    : ring_(ring),
      pipeline_(pipeline),
      sink_(sink),
      options_(options),
      hop_frames_(pipeline.hop_frames()),
      channels_(ring.channels()),
      chunk_(options.max_chunk_frames * ring.channels()) {
  if (pipeline.channels() != channels_) {
    throw std::invalid_argument("worker: the ring has " + std::to_string(channels_) +
                                " channels, the pipeline " + std::to_string(pipeline.channels()));
  }
}

void Worker::burn(std::uint64_t iterations) {
  volatile std::uint64_t sink = 0;  // volatile: the loop cannot be optimized away
  for (std::uint64_t k = 0; k < iterations; ++k) sink = sink + k;
}

void Worker::wait_for_audio() {
  (void)ring_.wait_for_frames(pipeline_.frames_to_next_hop(), kWaitTimeout);
}

void Worker::skip_backlog() {
  // Keep the newest window (two hops) plus the chunk being assembled; skip the rest.
  io::ChunkStamp next;
  while (ring_.peek(next) && ring_.frames_available() >= next.frames + 2 * hop_frames_) {
    if (!ring_.try_read(next, chunk_)) break;
    skipped_frames_ += next.frames;  // the pipeline sees the gap and restarts its window
  }
  const std::uint64_t hops = skipped_frames_ / hop_frames_;
  if (hops > stats_.hops_dropped.load()) stats_.hops_dropped.store(hops);
}

bool Worker::step() {
  const std::uint64_t backlog = ring_.frames_available();
  if (backlog > stats_.max_backlog_frames.load()) stats_.max_backlog_frames.store(backlog);
  if (options_.skip_to_newest) skip_backlog();
  io::ChunkStamp stamp;
  if (!ring_.peek(stamp)) return false;
  if (stamp.frames > options_.max_chunk_frames) {
    throw std::runtime_error("worker: a chunk of " + std::to_string(stamp.frames) +
                             " frames exceeds the " + std::to_string(options_.max_chunk_frames) +
                             "-frame maximum");
  }
  if (!ring_.try_read(stamp, chunk_)) return false;
  take(stamp);
  return true;
}

void Worker::take(const io::ChunkStamp& stamp) {
  const std::span<const float> chunk(chunk_.data(), stamp.frames * channels_);
  if (options_.health) options_.health->observe(chunk, stamp.first_frame);
  std::size_t used = 0;
  while (used < stamp.frames) {
    used += pipeline_.append(chunk.subspan(used * channels_), stamp.first_frame + used);
    if (pipeline_.window_ready()) process_frame(stamp);
  }
}

void Worker::process_frame(const io::ChunkStamp& stamp) {
  // The frame's last sample lies in this chunk.
  const auto f = static_cast<double>(pipeline_.ready_last_frame() - stamp.first_frame);
  const double ns_per_frame = 1e9 / options_.sample_rate_hz;
  const double time_s =
      (static_cast<double>(stamp.time_ns + options_.wall_clock_offset_ns) + f * ns_per_frame) *
      1e-9;
  const double now_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const auto start = std::chrono::steady_clock::now();
  // The head's pose in the middle of the window: the audio the frame is computed from
  // spans the window, and a head turning at 60 deg/s moves 5 deg from its middle to its end.
  const double middle_s =
      time_s - 0.5 * static_cast<double>(pipeline_.window_frames() - 1) / options_.sample_rate_hz;
  pipeline_.process(result_, options_.head_pose ? options_.head_pose->pose_at(middle_s)
                                                : std::optional<HeadPose>());
  if (result_.gate.verdict == GateVerdict::quiet) stats_.frames_quiet.fetch_add(1);
  if (result_.gate.verdict == GateVerdict::dead_channel) {
    stats_.frames_dead_channel.fetch_add(1);
    stats_.dead_channel.store(static_cast<int>(result_.gate.channel));
  }
  // Only wall-clock stamps (live, real-time replay) say how long the frame waited.
  if (options_.wall_clock_offset_ns != 0) waiting_.record(std::max(0.0, now_s - time_s));
  if (options_.extra_delay_per_frame.count() > 0) {
    std::this_thread::sleep_for(options_.extra_delay_per_frame);
  }
  if (options_.extra_work_per_frame > 0) burn(options_.extra_work_per_frame);
  latency_.record(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  const auto micros = [](double seconds) { return static_cast<std::uint32_t>(seconds * 1e6); };
  stats_.latency_p50_us.store(micros(latency_.percentile_seconds(0.5)));
  stats_.latency_p99_us.store(micros(latency_.percentile_seconds(0.99)));
  stats_.latency_max_us.store(micros(latency_.max_seconds()));
  sink_.publish(result_, time_s);
  stats_.frames.fetch_add(1);
}

}  // namespace earshot::daemon
