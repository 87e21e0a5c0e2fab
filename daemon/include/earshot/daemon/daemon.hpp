#pragma once
// earshotd's life in three steps. The constructor wires everything and opens what can
// fail (the method and its model, DDS, then the audio input, last, because a live device
// starts capturing once open); start() starts the capture, worker and publish threads
// and tells systemd it is ready; supervise() takes signals, follows the capture state and
// reports once a second until the worker ends; stop() drains, joins and writes the final
// reports, and returns the exit code.

#include <signal.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/frame_pipeline.hpp"
#include "earshot/daemon/audio_input.hpp"
#include "earshot/daemon/config.hpp"
#include "earshot/daemon/dds_sink.hpp"
#include "earshot/daemon/head_frame.hpp"
#include "earshot/daemon/jsonl_sink.hpp"
#include "earshot/daemon/publish_queue.hpp"
#include "earshot/daemon/stats.hpp"
#include "earshot/daemon/worker.hpp"
#include "earshot/io/audio_ring.hpp"
#include "earshot/io/dds_topics.hpp"
#include "earshot/io/replay_source.hpp"
#include "earshot/io/systemd_notify.hpp"

namespace earshot::daemon {

// How this run gets and gives its audio: from the command line, not the configuration.
struct RunOptions {
  std::string replay;  // an audio file to replay; empty: live capture
  io::ReplayPace pace = io::ReplayPace::realtime;
  std::uint64_t repeat = 1;          // replay: the file this many times, as one stream
  bool jsonl = true;                 // detections as JSON lines on stdout
  double wait_for_subscriber_s = 0;  // replay: wait this long for a DDS subscriber first
  int test_frame_delay_us = 0;       // test hooks (see WorkerOptions)
  std::uint64_t test_extra_work = 0;
};

// Blocks SIGTERM and SIGINT in the calling thread. main() calls it first of all, so that a
// signal during start-up waits for supervise(), which stops cleanly with the statistics.
void block_stop_signals();

class Daemon {
 public:
  Daemon(const DaemonConfig& config, const RunOptions& options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  void start();
  void supervise();  // returns when the worker has ended (end of replay, signal, failure)
  int stop();        // 0, or 1 when the worker, the input or the replay's output failed

  Stats stats() const;

 private:
  void run_worker();
  void wait_for_subscriber();
  void on_output_failure();
  void report_other_publishers();  // warns when another earshotd appears on our topic
  void report_health();            // logs each channel fault as it begins and ends
  void report_frame();             // logs each change between the base and head frames
  void publish_status(const std::string& state);
  void request_stop();
  void print_start_line() const;
  void print_final_report() const;
  void join_threads();

  DaemonConfig config_;
  RunOptions options_;
  std::string instance_;  // "earshotd@host:pid"
  std::string model_;     // what runs, for the status topic: "tsnn FILE (int8)"
  ArrayGeometry array_;
  FeatureConfig framing_;
  FramePipeline pipeline_;
  std::optional<io::DdsPublisher> dds_;
  JsonlSink jsonl_{stdout};
  std::optional<DdsSink> dds_sink_;
  std::optional<HeadFrame> head_frame_;  // output.frame = "base"
  std::string frame_logged_;             // report_frame()'s last
  std::vector<FrameSink*> sinks_;
  std::unique_ptr<AudioInput> input_;
  std::optional<io::AudioRing> ring_;
  std::optional<PublishQueue> queue_;
  std::optional<HealthWatch> health_;
  std::optional<Worker> worker_;
  io::SystemdNotifier notifier_;
  sigset_t signals_{};
  std::string state_ = "running";
  std::atomic<bool> source_stop_{false}, source_done_{false};
  std::atomic<bool> worker_stop_{false}, worker_done_{false}, worker_failed_{false};
  std::atomic<bool> publish_stop_{false};
  std::atomic<bool> input_failed_{false}, output_failed_{false};
  bool output_failure_seen_ = false;           // supervise()'s own
  std::vector<std::string> other_publishers_;  // as last reported
  std::thread publish_thread_, source_thread_, worker_thread_;
};

}  // namespace earshot::daemon
