// earshotd: the earshot daemon. Captures audio from ALSA (or replays a file), runs the
// localization pipeline in a worker thread, and publishes detections on DDS (and as
// JSON lines on stdout) from a publisher thread, with systemd notification.

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "earshot/core/frame_pipeline.hpp"
#include "earshot/daemon/audio_input.hpp"
#include "earshot/daemon/config.hpp"
#include "earshot/daemon/dds_sink.hpp"
#include "earshot/daemon/jsonl_publisher.hpp"
#include "earshot/daemon/publish_queue.hpp"
#include "earshot/daemon/worker.hpp"
#include "earshot/io/audio_ring.hpp"
#include "earshot/io/dds_topics.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/io/realtime.hpp"
#include "earshot/io/replay_source.hpp"
#include "earshot/io/localization_methods.hpp"
#include "earshot/io/model_file.hpp"
#include "earshot/io/systemd_notify.hpp"
#include "earshot/version.hpp"

namespace {

using namespace earshot;
using Clock = std::chrono::steady_clock;

constexpr const char* kDefaultConfig = "/etc/earshot/earshotd.toml";

struct Arguments {
  std::optional<std::string> config;
  std::string replay;
  std::string pace = "realtime";
  std::string output = "jsonl";
  int test_frame_delay_us = 0;
  double wait_for_subscriber_s = 0;
  std::uint64_t test_extra_work = 0;
};

daemon::DaemonConfig load_configuration(const Arguments& args,
                                        const daemon::ConfigOverrides& overrides) {
  daemon::DaemonConfig config;
  if (args.config) {
    if (!std::filesystem::exists(*args.config)) {
      throw daemon::ConfigError("'" + *args.config + "': no such configuration file");
    }
    daemon::load_config_file(*args.config, config);
  } else if (std::filesystem::exists(kDefaultConfig)) {
    daemon::load_config_file(kDefaultConfig, config);
  }  // else: built-in defaults
  overrides.apply(config);
  daemon::validate(config);
  // A network without a model file uses the shipped one; naming it here puts the file
  // actually loaded into the start-up line and the status topic.
  if (io::is_network_method(config.method) && config.model.empty()) {
    config.model = io::shipped_model_path(io::network_of_method(config.method)).string();
  }
  return config;
}

std::string status_line(const daemon::WorkerStats& stats, const io::AudioRing& ring,
                        const daemon::AudioInput& input) {
  char text[320];
  std::snprintf(text, sizeof text,
                "frames %llu, hops dropped %llu, chunks dropped %llu, xruns %llu, lost frames "
                "%llu, capture %s, latency p50 %.2f ms p99 %.2f ms",
                static_cast<unsigned long long>(stats.frames.load()),
                static_cast<unsigned long long>(stats.hops_dropped.load()),
                static_cast<unsigned long long>(ring.dropped_chunks()),
                static_cast<unsigned long long>(input.xruns()),
                static_cast<unsigned long long>(input.lost_frames()), input.state().c_str(),
                stats.latency_p50_us.load() / 1e3, stats.latency_p99_us.load() / 1e3);
  return text;
}

FramePipeline make_pipeline(const daemon::DaemonConfig& config, const ArrayGeometry& array,
                            const FeatureConfig& framing) {
  DecodeOptions decode;
  decode.threshold = static_cast<float>(config.threshold);
  io::MethodOptions method;
  method.model = config.model;
  method.noise = config.noise;
  method.network.precision = precision_from_string(config.precision);
  method.network.isa = isa_of_setting(config.isa);
  return FramePipeline(io::make_localizer(config.method, array, method),
                       array.size(), framing, decode);
}

io::DdsSettings dds_settings(const daemon::DaemonConfig& config) {
  io::DdsSettings settings;
  settings.domain_id = config.domain_id;
  settings.topic_prefix = config.topic_prefix;
  settings.frame_id = config.frame_id;
  settings.depth = config.qos_depth;
  settings.likelihood = config.likelihood;
  return settings;
}

double wall_clock_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

io::DdsStatus status_message(const daemon::DaemonConfig& config,
                             const daemon::WorkerStats& stats, const daemon::AudioInput& input,
                             const std::string& state) {
  io::DdsStatus status;
  status.header = io::header_at(wall_clock_now_s(), config.frame_id);
  status.state = state;
  status.frames_processed = stats.frames.load();
  status.hops_dropped = stats.hops_dropped.load();
  status.xruns = input.xruns();
  status.latency_p50_ms = static_cast<float>(stats.latency_p50_us.load()) / 1e3f;
  status.latency_p99_ms = static_cast<float>(stats.latency_p99_us.load()) / 1e3f;
  status.model = config.model.empty() ? config.method : config.method + " " + config.model;
  if (io::is_network_method(config.method)) status.model += " (" + config.precision + ")";
  return status;
}

void warn_unless_ok(const io::RealtimeResult& result) {
  if (!result.ok) std::fprintf(stderr, "earshotd: warning: %s\n", result.warning.c_str());
}

int run(const Arguments& args, const daemon::DaemonConfig& config) {
  const ArrayGeometry array = io::resolve_array(config.array);
  const FeatureConfig framing;
  FramePipeline pipeline = make_pipeline(config, array, framing);
  const auto channels = static_cast<unsigned>(array.size());
  const auto rate = static_cast<unsigned>(framing.sample_rate_hz);
  const auto period = static_cast<std::size_t>(config.period_frames);
  const io::ReplayPace pace = args.pace == "fast" ? io::ReplayPace::fast : io::ReplayPace::realtime;
  // Publishing: the worker queues frames; a publisher thread hands them to the sinks.
  std::optional<io::DdsPublisher> dds;
  if (config.dds) dds.emplace(dds_settings(config));
  daemon::JsonlPublisher jsonl(stdout);
  std::optional<daemon::DdsSink> dds_sink;
  std::vector<daemon::Publisher*> sinks;
  if (args.output == "jsonl") sinks.push_back(&jsonl);
  if (dds) sinks.push_back(&dds_sink.emplace(*dds));
  if (dds && !args.replay.empty() && args.wait_for_subscriber_s > 0 &&
      !io::dds::wait_for_readers(dds->detections_writer(), 1,
                                 static_cast<dds_duration_t>(args.wait_for_subscriber_s * 1e9))) {
    std::fprintf(stderr, "earshotd: warning: no subscriber on %s after %.1f s; starting anyway\n",
                 io::dds_topic_name(config.topic_prefix, "detections").c_str(),
                 args.wait_for_subscriber_s);
  }
  // Opened last: a live device starts capturing as soon as it is open, and everything
  // before this point (DDS discovery included) would otherwise eat its buffer.
  const std::unique_ptr<daemon::AudioInput> input =
      args.replay.empty()
          ? daemon::open_capture(config, channels, rate)
          : daemon::open_replay(args.replay, channels, rate, framing.window, period, pace);
  io::AudioRing ring(array.size(), static_cast<std::size_t>(config.ring_hops) * framing.hop,
                     period);
  // A fast replay waits for the sinks instead of dropping: its output stays complete.
  daemon::PublishQueue queue(64, !input->live() && pace == io::ReplayPace::fast);

  daemon::WorkerOptions worker_options;
  // Fast replay must not skip: its output is then the same on every run.
  worker_options.skip_to_newest = input->live() || pace == io::ReplayPace::realtime;
  worker_options.sample_rate_hz = framing.sample_rate_hz;
  worker_options.max_chunk_frames = period;
  worker_options.wall_clock_offset_ns = input->wall_clock_offset_ns();
  worker_options.extra_delay_per_frame = std::chrono::microseconds(args.test_frame_delay_us);
  worker_options.extra_work_per_frame = args.test_extra_work;
  daemon::Worker worker(ring, pipeline, queue, worker_options);

  // Real-time scheduling is for live capture only: a replay is a tool and must not
  // compete with a live instance. Memory is locked once everything is allocated.
  const bool realtime = input->live();
  if (realtime && config.lock_memory) warn_unless_ok(io::lock_memory());

  // Signals are taken synchronously by this thread only: block them before any other
  // thread exists, so every thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const io::SystemdNotifier notifier;
  std::atomic<bool> source_stop{false}, source_done{false}, worker_stop{false}, worker_done{false};
  std::atomic<bool> worker_failed{false}, publish_stop{false};
  std::thread publish_thread([&] {
    warn_unless_ok(io::configure_this_thread("earshot-publish", 0, -1));
    queue.run(sinks, publish_stop);
  });
  std::thread source_thread([&] {
    warn_unless_ok(io::configure_this_thread("earshot-capture",
                                             realtime ? config.capture_priority : 0,
                                             realtime ? config.capture_cpu : -1));
    input->run(ring, source_stop);
    source_done.store(true);
  });
  std::thread worker_thread([&] {
    warn_unless_ok(io::configure_this_thread("earshot-worker",
                                             realtime ? config.worker_priority : 0,
                                             realtime ? config.worker_cpu : -1));
    auto last_ping = Clock::now();
    const auto interval = notifier.watchdog_interval();
    try {
      worker.run(worker_stop, source_done, [&] {
        // The watchdog is fed from the worker's own loop: a stalled worker stops it.
        if (interval && Clock::now() - last_ping >= *interval) {
          notifier.watchdog();
          last_ping = Clock::now();
        }
      });
    } catch (const std::exception& e) {
      std::fprintf(stderr, "earshotd: error: worker failed: %s\n", e.what());
      worker_failed.store(true);
      source_stop.store(true);
    }
    worker_done.store(true);
  });

  std::string status_state = "running";
  auto publish_status = [&](const std::string& state) {
    status_state = state;
    if (dds) dds->publish(status_message(config, worker.stats(), *input, state));
  };
  notifier.ready();  // the device (or file) is open, the method loaded, DDS up
  publish_status("running");
  const std::string precision =
      io::is_network_method(config.method) ? " (" + config.precision + ")" : "";
  const Isa kernels = isa_of_setting(config.isa);
  std::fprintf(stderr, "earshotd %s: %s%s%s%s on %s, array '%s'%s, kernels %s\n", kVersion,
               config.method.c_str(), config.model.empty() ? "" : " ", config.model.c_str(),
               precision.c_str(), input->description().c_str(), array.name().c_str(),
               input->live() ? "" : (args.pace == "fast" ? ", fast" : ", real time"),
               to_string(kernels));
  auto last_status = Clock::now();
  std::optional<Clock::time_point> stop_requested;
  const timespec poll{0, 100'000'000};
  while (!worker_done.load()) {
    if (sigtimedwait(&signals, nullptr, &poll) > 0 && !source_stop.load()) {
      notifier.stopping();
      notifier.status("stopping: draining the ring");
      publish_status("stopping");
      source_stop.store(true);  // the worker drains what is queued, then ends
    }
    if (!source_stop.load() && input->state() != status_state) publish_status(input->state());
    if (source_stop.load() && !stop_requested) stop_requested = Clock::now();
    // A device stuck in a read cannot see the stop request: after 2 s, stop the worker
    // without it (and leave the capture thread behind, below).
    if (stop_requested && !source_done.load() && !worker_stop.load() &&
        Clock::now() - *stop_requested > std::chrono::seconds(2)) {
      std::fprintf(stderr, "earshotd: warning: the capture device did not return within 2 s\n");
      worker_stop.store(true);
    }
    if (Clock::now() - last_status >= std::chrono::seconds(1)) {
      notifier.status(status_line(worker.stats(), ring, *input));
      publish_status(status_state);
      last_status = Clock::now();
    }
  }
  worker_thread.join();
  publish_stop.store(true);
  queue.wake();
  publish_thread.join();  // every queued frame is out
  notifier.status(status_line(worker.stats(), ring, *input));
  if (dds) {
    publish_status("stopped");
    // Give matched readers the last samples before the participant goes away.
    dds_wait_for_acks(dds->detections_writer(), DDS_MSECS(500));
    dds_wait_for_acks(dds->status_writer(), DDS_MSECS(500));
  }

  const LatencyHistogram& latency = worker.latency();
  std::fprintf(stderr,
               "earshotd: %llu frames, %llu hops dropped, %llu chunks dropped, %llu xruns, %llu "
               "frames lost, %llu frames not published; max backlog %llu frames; processing "
               "per frame p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
               static_cast<unsigned long long>(worker.stats().frames.load()),
               static_cast<unsigned long long>(worker.stats().hops_dropped.load()),
               static_cast<unsigned long long>(ring.dropped_chunks()),
               static_cast<unsigned long long>(input->xruns()),
               static_cast<unsigned long long>(input->lost_frames()),
               static_cast<unsigned long long>(queue.dropped()),
               static_cast<unsigned long long>(worker.stats().max_backlog_frames.load()),
               latency.percentile_seconds(0.5) * 1e3, latency.percentile_seconds(0.99) * 1e3,
               latency.max_seconds() * 1e3);
  // The stages of a frame's latency before it leaves the process.
  const LatencyHistogram& waiting = worker.waiting();
  const LatencyHistogram& publishing = queue.publishing();
  std::fprintf(stderr,
               "earshotd: stages per frame: waiting (capture and ring) p50 %.2f ms, p99 %.2f ms; "
               "publishing (queue, DDS, stdout) p50 %.2f ms, p99 %.2f ms\n",
               waiting.percentile_seconds(0.5) * 1e3, waiting.percentile_seconds(0.99) * 1e3,
               publishing.percentile_seconds(0.5) * 1e3, publishing.percentile_seconds(0.99) * 1e3);
  if (!source_done.load()) {
    // The capture thread is blocked inside the device and owns objects on this stack:
    // end the process here rather than destroy them under it.
    std::fflush(stdout);
    std::_Exit(1);
  }
  source_thread.join();
  return worker_failed.load() ? 1 : 0;  // a failure exits non-zero: systemd restarts us
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"earshotd: real-time speaker detection and localization daemon"};
  app.set_version_flag("--version", std::string("earshotd ") + earshot::kVersion);
  Arguments args;
  daemon::ConfigOverrides overrides;
  app.add_option("--config", args.config,
                 std::string("Configuration file (default ") + kDefaultConfig + " if present)");
  app.add_option("--replay", args.replay, "Replay an audio file instead of live capture");
  app.add_option("--pace", args.pace, "Replay pacing")
      ->check(CLI::IsMember({"realtime", "fast"}))
      ->capture_default_str();
  app.add_option("--output", args.output,
                 "Detections on stdout as JSON lines, or not (DDS: see output.dds)")
      ->check(CLI::IsMember({"jsonl", "none"}))
      ->capture_default_str();
  app.add_option("--wait-for-subscriber", args.wait_for_subscriber_s,
                 "Replay: first wait up to this many seconds for a DDS subscriber, so it "
                 "receives every frame")
      ->check(CLI::NonNegativeNumber);
  // Test hook: extra processing time per frame, to exercise the fixed-latency path.
  app.add_option("--test-frame-delay-us", args.test_frame_delay_us)->group("");
  // Test hook: extra instructions per frame, to prove the latency gate can fail.
  app.add_option("--test-extra-work", args.test_extra_work)->group("");
  overrides.add_to(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run(args, load_configuration(args, overrides));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "earshotd: error: %s\n", e.what());
    return 1;
  }
}
