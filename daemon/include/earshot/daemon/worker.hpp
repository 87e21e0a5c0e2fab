#pragma once
// The worker thread's loop, a plain one: ring -> frame pipeline -> publish queue. Each
// chunk of the capture ring goes to the FramePipeline (which owns hops, windows and gaps),
// each finished frame to the sink. With fixed latency on (live capture), whenever more
// than the newest window is waiting, older chunks are skipped and the skipped hops
// counted, so latency never grows. With nothing to do it sleeps on the ring.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "earshot/core/frame_pipeline.hpp"
#include "earshot/core/head_pose.hpp"
#include "earshot/core/latency_histogram.hpp"
#include "earshot/daemon/health_watch.hpp"
#include "earshot/io/audio_ring.hpp"

namespace earshot::daemon {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // `time_s`: the time of the frame's last sample (wall clock, or a fast replay's file time).
  virtual void publish(const FrameResult& frame, double time_s) = 0;
};

// Where the head was at a frame's time (daemon/head_frame.hpp): the middle of its
// window; asked on the worker thread, once per frame. None: the frame stays in the
// array's (head's) frame.
class HeadPoseSource {
 public:
  virtual ~HeadPoseSource() = default;
  virtual std::optional<HeadPose> pose_at(double time_s) = 0;
};

struct WorkerOptions {
  bool skip_to_newest = true;
  int sample_rate_hz = 48000;
  std::size_t max_chunk_frames = 4096;
  // Added to the ring's stamps for the published times (AudioInput::wall_clock_offset_ns).
  std::int64_t wall_clock_offset_ns = 0;
  // Measures every chunk's channel health (not owned); none: not measured.
  HealthWatch* health = nullptr;
  // Turns each frame into the robot's base frame (not owned); none: the head's frame.
  HeadPoseSource* head_pose = nullptr;
  // Test hooks: extra time slept on every frame, to make the worker fall behind; extra
  // instructions executed on every frame, to prove the latency gate catches a slowdown.
  std::chrono::microseconds extra_delay_per_frame{0};
  std::uint64_t extra_work_per_frame = 0;
};

struct WorkerStats {
  std::atomic<std::uint64_t> frames{0};
  std::atomic<std::uint64_t> hops_dropped{0};
  std::atomic<std::uint64_t> max_backlog_frames{0};
  // Frames the signal gate kept from the method (core/signal_gate.hpp), and the last
  // dead microphone seen (-1: none).
  std::atomic<std::uint64_t> frames_quiet{0};
  std::atomic<std::uint64_t> frames_dead_channel{0};
  std::atomic<int> dead_channel{-1};
  // Processing time per frame, refreshed every frame, for status reports from other
  // threads (microseconds).
  std::atomic<std::uint32_t> latency_p50_us{0};
  std::atomic<std::uint32_t> latency_p99_us{0};
  std::atomic<std::uint32_t> latency_max_us{0};
};

class Worker {
 public:
  Worker(io::AudioRing& ring, FramePipeline& pipeline, FrameSink& sink,
         const WorkerOptions& options);

  // Runs until `stop`, or until `source_done` is set and the ring is drained.
  // `heartbeat` is called once per loop turn (the systemd watchdog).
  template <typename Heartbeat>
  void run(const std::atomic<bool>& stop, const std::atomic<bool>& source_done,
           Heartbeat&& heartbeat) {
    while (!stop.load()) {
      heartbeat();
      if (!step()) {
        if (source_done.load() && ring_.frames_available() == 0) break;
        wait_for_audio();
      }
    }
  }

  const WorkerStats& stats() const { return stats_; }
  // Per-frame processing times; read after run() returns (not thread-safe).
  const LatencyHistogram& latency() const { return latency_; }
  // Per frame, from its last sample's (wall-clock) time to the start of its processing:
  // the capture period and the ring. Only when stamps are wall-clock (live capture, real-
  // time replay); read after run() returns.
  const LatencyHistogram& waiting() const { return waiting_; }

 private:
  bool step();  // handles at most one chunk; false when none was waiting
  void skip_backlog();
  // Kept out of line: the latency gate (tests/latency) counts its instructions per frame.
  [[gnu::noinline]] void take(const io::ChunkStamp& stamp);
  void process_frame(const io::ChunkStamp& stamp);
  void burn(std::uint64_t iterations);
  // Nothing waiting: sleeps until the ring holds what completes the hop being built (the
  // source wakes it at its end, the daemon on a stop), at most kWaitTimeout so that the
  // heartbeat keeps beating.
  void wait_for_audio();
  static constexpr std::chrono::milliseconds kWaitTimeout{100};

  io::AudioRing& ring_;
  FramePipeline& pipeline_;
  FrameSink& sink_;
  WorkerOptions options_;
  std::size_t hop_frames_;
  std::size_t channels_;
  std::vector<float> chunk_;
  std::uint64_t skipped_frames_ = 0;
  FrameResult result_;
  WorkerStats stats_;
  LatencyHistogram latency_;
  LatencyHistogram waiting_;
};

}  // namespace earshot::daemon
