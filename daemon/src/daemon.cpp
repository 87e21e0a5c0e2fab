#include "earshot/daemon/daemon.hpp"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <utility>

#include "earshot/io/geometry_file.hpp"
#include "earshot/io/localization_methods.hpp"
#include "earshot/io/realtime.hpp"
#include "earshot/version.hpp"

namespace earshot::daemon {

namespace {

using Clock = std::chrono::steady_clock;

FramePipeline make_pipeline(const DaemonConfig& config, const ArrayGeometry& array,
                            const FeatureConfig& framing) {
  io::MethodOptions method;
  method.model = config.model;
  method.noise = config.noise;
  method.network.precision = config.precision;
  method.network.isa = config.kernels();
  SignalGateOptions gate;
  gate.min_level_dbfs = config.min_level_dbfs;
  gate.dead_channel_db = config.dead_channel_db;
  std::optional<TrackerOptions> tracking;
  if (config.tracking) tracking = config.tracker_options();
  std::unique_ptr<Localizer> localizer = io::make_localizer(config.method, array, method);
  DecodeOptions decode;
  decode.threshold = config.threshold
                         ? static_cast<float>(*config.threshold)
                         : localizer->detection_threshold().value_or(kDefaultDetectionThreshold);
  const std::size_t average_frames = config.average_frames
                                         ? static_cast<std::size_t>(*config.average_frames)
                                         : localizer->average_frames().value_or(1);
  return FramePipeline(std::move(localizer), array.size(), framing, decode, gate, tracking,
                       average_frames);
}

// "earshotd@<host>:<pid>": who publishes, in the writers' user data and the status topic.
std::string instance_name() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown-host");
  return std::string("earshotd@") + host + ":" + std::to_string(getpid());
}

// The channel-health checks judge by the signal gate's limits, over lags up to the
// array's widest spacing.
ChannelHealthOptions health_options(const DaemonConfig& config, const ArrayGeometry& array,
                                    int sample_rate_hz) {
  ChannelHealthOptions health;
  health.channels = array.size();
  health.sample_rate_hz = sample_rate_hz;
  health.max_lag_frames =
      static_cast<std::size_t>(std::ceil(array.widest_spacing() / kSpeedOfSound * sample_rate_hz)) +
      1;
  health.silent_level_dbfs = config.min_level_dbfs;
  health.dead_channel_db = config.dead_channel_db;
  health.clip_fraction = config.health_clip_fraction;
  health.onset_seconds = config.health_onset_s;
  health.release_seconds = config.health_release_s;
  return health;
}

io::DdsSettings dds_settings(const DaemonConfig& config, const std::string& instance) {
  io::DdsSettings settings;
  settings.instance = instance;
  settings.domain_id = config.domain_id;
  settings.topic_prefix = config.topic_prefix;
  settings.frame_id = config.frame_id;
  settings.base_frame_id = config.base_frame_id;
  settings.depth = config.qos_depth;
  settings.likelihood = config.likelihood;
  return settings;
}

// A network without a model file runs the shipped one: naming it puts the file actually
// loaded into the start-up line and the status topic.
DaemonConfig with_model_resolved(DaemonConfig config) {
  config.model = io::model_file_of(config.method, config.model);
  return config;
}

double wall_clock_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void warn_unless_ok(const io::RealtimeResult& result) {
  if (!result.ok) std::fprintf(stderr, "earshotd: warning: %s\n", result.warning.c_str());
}

sigset_t stop_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  return signals;
}

// A stop signal that arrived while start-up was busy (blocked, so still pending).
bool stop_signal_pending() {
  sigset_t pending;
  sigpending(&pending);
  return sigismember(&pending, SIGTERM) == 1 || sigismember(&pending, SIGINT) == 1;
}

}  // namespace

void block_stop_signals() {
  const sigset_t signals = stop_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
}

void Daemon::wait_for_subscriber() {
  // In slices, so that a stop signal ends the wait at once (supervise() then stops).
  const auto deadline =
      Clock::now() + std::chrono::duration<double>(options_.wait_for_subscriber_s);
  while (!stop_signal_pending()) {
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0) {
      std::fprintf(stderr, "earshotd: warning: no subscriber on %s after %.1f s; starting anyway\n",
                   io::dds_topic_name(config_.topic_prefix, "detections").c_str(),
                   options_.wait_for_subscriber_s);
      return;
    }
    if (dds_->wait_for_subscriber(std::min(left, 0.1))) return;
  }
}

Daemon::Daemon(const DaemonConfig& config, const RunOptions& options)
    : config_(with_model_resolved(config)),
      options_(options),
      instance_(instance_name()),
      array_(io::resolve_array(config_.array)),
      pipeline_(make_pipeline(config_, array_, framing_)) {
  model_ = config_.model.empty() ? config_.method : config_.method + " " + config_.model;
  if (io::is_network_method(config_.method)) {
    model_ += std::string(" (") + to_string(config_.precision) + ")";
  }
  // Publishing: the worker queues frames; the publish thread hands them to the sinks.
  if (config_.dds) dds_.emplace(dds_settings(config_, instance_));
  if (options_.jsonl) sinks_.push_back(&jsonl_);
  if (dds_) sinks_.push_back(&dds_sink_.emplace(*dds_));
  if (config_.frame == "base") {  // validate() made sure DDS is on
    head_frame_.emplace(
        dds_->participant(),
        io::JointStateSettings{config_.joints_topic, config_.joints_yaw, config_.joints_pitch},
        config_.joints_max_age_s);
  }
  const bool replay = !options_.replay.empty();
  if (dds_ && replay && options_.wait_for_subscriber_s > 0) wait_for_subscriber();
  const auto channels = static_cast<unsigned>(array_.size());
  const auto rate = static_cast<unsigned>(framing_.sample_rate_hz);
  const auto period = static_cast<std::size_t>(config_.period_frames);
  // Opened last: a live device starts capturing as soon as it is open, and everything
  // before this point (DDS discovery included) would otherwise eat its buffer.
  input_ = replay ? open_replay(options_.replay, channels, rate, framing_.window, period,
                                options_.pace, options_.repeat)
                  : open_capture(config_, channels, rate);
  ring_.emplace(array_.size(), static_cast<std::size_t>(config_.ring_hops) * framing_.hop, period);
  // A fast replay waits instead of dropping, and never skips: its output is then complete
  // and the same on every run.
  const bool fast = !input_->live() && options_.pace == io::ReplayPace::fast;
  queue_.emplace(64, fast);
  WorkerOptions worker;
  worker.skip_to_newest = !fast;
  worker.sample_rate_hz = framing_.sample_rate_hz;
  worker.max_chunk_frames = period;
  worker.wall_clock_offset_ns = input_->wall_clock_offset_ns();
  worker.extra_delay_per_frame = std::chrono::microseconds(options_.test_frame_delay_us);
  worker.extra_work_per_frame = options_.test_extra_work;
  worker.head_pose = head_frame_ ? &*head_frame_ : nullptr;
  worker.health = &health_.emplace(health_options(config_, array_, framing_.sample_rate_hz));
  worker_.emplace(*ring_, pipeline_, *queue_, worker);
  // What start-up needed only (the model file read whole, its parsed tensors) goes back to
  // the system: the resident memory is then what the pipeline uses.
  malloc_trim(0);
}

Daemon::~Daemon() {
  // Only after a failure between start() and stop(): end the threads before the objects
  // they use go away.
  if (worker_thread_.joinable() || publish_thread_.joinable() || source_thread_.joinable()) {
    request_stop();
    worker_stop_.store(true);
    ring_->wake();
    join_threads();
  }
}

void Daemon::start() {
  // Real-time scheduling is for live capture only: a replay is a tool and must not
  // compete with a live instance. Memory is locked once everything is allocated.
  const bool realtime = input_->live();
  if (realtime && config_.lock_memory) warn_unless_ok(io::lock_memory());
  // Signals are taken synchronously by supervise() only: blocked before any other thread
  // exists, so every thread inherits the mask; one that came during start-up is pending.
  signals_ = stop_signals();
  block_stop_signals();  // main() did already, before start-up: this is for other callers

  publish_thread_ = std::thread([this] {
    warn_unless_ok(io::configure_this_thread("earshot-publish", 0, -1));
    queue_->run(sinks_, publish_stop_);
  });
  source_thread_ = std::thread([this, realtime] {
    warn_unless_ok(io::configure_this_thread("earshot-capture",
                                             realtime ? config_.capture_priority : 0,
                                             realtime ? config_.capture_cpu : -1));
    try {
      input_->run(*ring_, source_stop_);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "earshotd: error: input failed: %s\n", e.what());
      input_failed_.store(true);
    }
    source_done_.store(true);
    ring_->wake();  // the worker drains what is left and ends
  });
  worker_thread_ = std::thread([this, realtime] {
    warn_unless_ok(io::configure_this_thread("earshot-worker",
                                             realtime ? config_.worker_priority : 0,
                                             realtime ? config_.worker_cpu : -1));
    run_worker();
  });
  notifier_.ready();  // the device (or file) is open, the method loaded, DDS up
  publish_status("running");
  print_start_line();
}

void Daemon::run_worker() {
  auto last_ping = Clock::now();
  const auto interval = notifier_.watchdog_interval();
  try {
    worker_->run(worker_stop_, source_done_, [&] {
      // The watchdog is fed from the worker's own loop: a stalled worker stops it.
      if (interval && Clock::now() - last_ping >= *interval) {
        notifier_.watchdog();
        last_ping = Clock::now();
      }
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "earshotd: error: worker failed: %s\n", e.what());
    worker_failed_.store(true);
    request_stop();
  }
  worker_done_.store(true);
}

void Daemon::request_stop() {
  source_stop_.store(true);
  ring_->wake();  // a fast replay waiting for room sees the stop at once
}

void Daemon::supervise() {
  auto last_status = Clock::now();
  std::optional<Clock::time_point> stop_requested;
  const timespec poll{0, 100'000'000};
  while (!worker_done_.load()) {
    if (sigtimedwait(&signals_, nullptr, &poll) > 0 && !source_stop_.load()) {
      notifier_.stopping();
      notifier_.status("stopping: draining the ring");
      publish_status("stopping");
      request_stop();  // the worker drains what is queued, then ends
    }
    if (jsonl_.failed() && !output_failure_seen_) on_output_failure();
    report_health();
    report_frame();
    if (!source_stop_.load() && input_->state() != state_) publish_status(input_->state());
    if (source_stop_.load() && !stop_requested) stop_requested = Clock::now();
    // A device stuck in a read cannot see the stop request: after 2 s, stop the worker
    // without it (stop() then leaves the capture thread behind).
    if (stop_requested && !source_done_.load() && !worker_stop_.load() &&
        Clock::now() - *stop_requested > std::chrono::seconds(2)) {
      std::fprintf(stderr, "earshotd: warning: the capture device did not return within 2 s\n");
      worker_stop_.store(true);
      ring_->wake();
    }
    if (Clock::now() - last_status >= std::chrono::seconds(1)) {
      notifier_.status(status_line(stats()));
      publish_status(state_);
      if (dds_) report_other_publishers();
      last_status = Clock::now();
    }
  }
}

void Daemon::report_other_publishers() {
  const std::vector<std::string> now = dds_->other_publishers();
  const std::string topic = io::dds_topic_name(config_.topic_prefix, "detections");
  for (const std::string& other : now) {
    if (std::find(other_publishers_.begin(), other_publishers_.end(), other) ==
        other_publishers_.end()) {
      std::fprintf(stderr,
                   "earshotd: warning: another publisher on %s: %s; its frames and ours are "
                   "mixed for every subscriber (give each its own output.topic_prefix or "
                   "output.domain_id)\n",
                   topic.c_str(), other.c_str());
    }
  }
  for (const std::string& before : other_publishers_) {
    if (std::find(now.begin(), now.end(), before) == now.end()) {
      std::fprintf(stderr, "earshotd: the other publisher on %s has gone: %s\n", topic.c_str(),
                   before.c_str());
    }
  }
  other_publishers_ = now;
}

void Daemon::report_frame() {
  if (!head_frame_ || !head_frame_->seen_a_frame()) return;
  const std::string now = head_frame_->describe();
  const bool base = now == "base";
  // Each change of frame once (not each change of the reason's numbers).
  if (!frame_logged_.empty() && (frame_logged_ == "base") == base) return;
  if (base) {
    std::fprintf(stderr, "earshotd: azimuths in the base frame '%s' (joint states on /%s)\n",
                 config_.base_frame_id.c_str(), config_.joints_topic.c_str());
  } else {
    std::fprintf(stderr, "earshotd: warning: azimuths in the head frame '%s': %s\n",
                 config_.frame_id.c_str(), now.substr(std::string("head: ").size()).c_str());
  }
  frame_logged_ = now;
}

void Daemon::report_health() {
  health_->drain([](const HealthEvent& event) {
    std::fprintf(stderr, "earshotd: %s\n", health_event_text(event).c_str());
  });
}

void Daemon::on_output_failure() {
  output_failure_seen_ = true;
  const std::string what = "standard output: " + jsonl_.failure() + " after " +
                           std::to_string(jsonl_.lines_written()) + " JSON lines";
  // A replay is run for its output; the service is run for DDS, which goes on.
  if (input_->live() && dds_) {
    std::fprintf(stderr, "earshotd: warning: %s; no more JSON lines, DDS publishing goes on\n",
                 what.c_str());
    return;
  }
  std::fprintf(stderr, "earshotd: error: %s; stopping\n", what.c_str());
  output_failed_.store(true);
  notifier_.stopping();
  publish_status("stopping");
  request_stop();
}

int Daemon::stop() {
  worker_thread_.join();
  publish_stop_.store(true);
  queue_->wake();
  publish_thread_.join();  // every queued frame is out
  // The last lines may have failed after supervise() saw the worker end: still reported.
  if (jsonl_.failed() && !output_failure_seen_) on_output_failure();
  report_health();  // what the last blocks decided
  report_frame();
  notifier_.status(status_line(stats()));
  if (dds_) {
    publish_status("stopped");
    dds_->flush(0.5);  // matched readers get the last samples before the participant goes
  }
  print_final_report();
  if (!source_done_.load()) {
    // The capture thread is blocked inside the device and uses this object: end the
    // process here rather than destroy it under that thread.
    std::fflush(stdout);
    std::_Exit(1);
  }
  source_thread_.join();
  // A failure exits non-zero: systemd restarts us, a script sees it.
  return worker_failed_.load() || input_failed_.load() || output_failed_.load() ? 1 : 0;
}

void Daemon::join_threads() {
  if (worker_thread_.joinable()) worker_thread_.join();
  publish_stop_.store(true);
  queue_->wake();
  if (publish_thread_.joinable()) publish_thread_.join();
  if (source_thread_.joinable()) {
    if (!source_done_.load()) std::_Exit(1);  // stuck in the device: see stop()
    source_thread_.join();
  }
}

Stats Daemon::stats() const {
  const WorkerStats& worker = worker_->stats();
  Stats s;
  s.frames = worker.frames.load();
  s.hops_dropped = worker.hops_dropped.load();
  s.chunks_dropped = ring_->dropped_chunks();
  s.xruns = input_->xruns();
  s.lost_frames = input_->lost_frames();
  s.frames_not_published = queue_->dropped();
  s.max_backlog_frames = worker.max_backlog_frames.load();
  s.frames_quiet = worker.frames_quiet.load();
  s.frames_dead_channel = worker.frames_dead_channel.load();
  s.dead_channel = worker.dead_channel.load();
  s.latency_p50_ms = worker.latency_p50_us.load() / 1e3;
  s.latency_p99_ms = worker.latency_p99_us.load() / 1e3;
  s.latency_max_ms = worker.latency_max_us.load() / 1e3;
  s.capture_state = input_->state();
  s.health = health_->describe();
  s.health_events_lost = health_->events_lost();
  return s;
}

void Daemon::publish_status(const std::string& state) {
  state_ = state;
  if (dds_) {
    io::DdsStatus status =
        status_message(stats(), state, model_, config_.frame_id, wall_clock_now_s());
    status.instance = instance_;
    status.frame = head_frame_ ? head_frame_->describe() : "head";
    dds_->publish(status);
  }
}

void Daemon::print_start_line() const {
  // A baseline uses no model: one named in the configuration was warned about as ignored.
  const bool network = io::is_network_method(config_.method);
  const std::string model = network && !config_.model.empty() ? " " + config_.model : "";
  const std::string precision =
      network ? std::string(" (") + to_string(config_.precision) + ")" : "";
  const char* pace = input_->live()                          ? ""
                     : options_.pace == io::ReplayPace::fast ? ", fast"
                                                             : ", real time";
  const std::string dds = dds_ ? ", DDS as " + instance_ : "";
  const char* whose = config_.threshold                             ? ""
                      : pipeline_.localizer().detection_threshold() ? " (the model's)"
                                                                    : " (the default)";
  // The frames averaged, when more than one: the model's, or the configuration's.
  std::string averaged;
  if (pipeline_.average_frames() > 1) {
    averaged = ", maps averaged over " + std::to_string(pipeline_.average_frames()) + " frames" +
               (config_.average_frames ? "" : " (the model's)");
  }
  std::fprintf(
      stderr, "earshotd %s: %s%s%s on %s, array '%s'%s, kernels %s, threshold %.3g%s%s%s\n",
      kVersion, config_.method.c_str(), model.c_str(), precision.c_str(),
      input_->description().c_str(), array_.name().c_str(), pace, to_string(config_.kernels()),
      static_cast<double>(pipeline_.decode_options().threshold), whose, averaged.c_str(),
      dds.c_str());
}

void Daemon::print_final_report() const {
  std::fprintf(stderr, "earshotd: %s\n", summary_line(stats()).c_str());
  // The stages of a frame's latency before it leaves the process.
  const LatencyHistogram& waiting = worker_->waiting();
  const LatencyHistogram& publishing = queue_->publishing();
  std::fprintf(stderr,
               "earshotd: stages per frame: waiting (capture and ring) p50 %.2f ms, p99 %.2f ms; "
               "publishing (queue, DDS, stdout) p50 %.2f ms, p99 %.2f ms\n",
               waiting.percentile_seconds(0.5) * 1e3, waiting.percentile_seconds(0.99) * 1e3,
               publishing.percentile_seconds(0.5) * 1e3, publishing.percentile_seconds(0.99) * 1e3);
  if (head_frame_) {
    std::fprintf(stderr, "earshotd: frames in the base frame %llu, in the head frame %llu; %s\n",
                 static_cast<unsigned long long>(head_frame_->frames_in_base()),
                 static_cast<unsigned long long>(head_frame_->frames_in_head()),
                 head_frame_->counts_text().c_str());
  }
}

}  // namespace earshot::daemon
