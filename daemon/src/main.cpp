// earshotd: the earshot daemon. Captures audio from ALSA (or replays a file), runs the
// localization pipeline in a worker thread, and publishes detections on DDS (and as
// JSON lines on stdout) from a publish thread, with systemd notification. This file
// reads the command line and the configuration; daemon::Daemon does the rest.

#include <sys/prctl.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>

#include "earshot/daemon/config.hpp"
#include "earshot/daemon/daemon.hpp"
#include "earshot/io/cli_checks.hpp"
#include "earshot/io/standard_streams.hpp"
#include "earshot/version.hpp"

namespace {

using namespace earshot;

constexpr const char* kDefaultConfig = "/etc/earshot/earshotd.toml";

struct Arguments {
  std::optional<std::string> config;
  std::string replay;
  std::string pace = "realtime";
  std::string output = "jsonl";
  int test_frame_delay_us = 0;
  double wait_for_subscriber_s = 0;
  std::uint64_t repeat = 1;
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
  for (const std::string& warning : daemon::ignored_settings(config)) {
    std::fprintf(stderr, "earshotd: warning: %s\n", warning.c_str());
  }
  return config;
}

daemon::RunOptions run_options(const Arguments& args) {
  daemon::RunOptions options;
  options.replay = args.replay;
  options.pace = args.pace == "fast" ? io::ReplayPace::fast : io::ReplayPace::realtime;
  options.repeat = args.repeat;
  options.jsonl = args.output == "jsonl";
  options.wait_for_subscriber_s = args.wait_for_subscriber_s;
  options.test_frame_delay_us = args.test_frame_delay_us;
  options.test_extra_work = args.test_extra_work;
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  // First of all: before Cyclone DDS opens a socket that would take a closed stdout's
  // place, before a signal could find start-up unprepared, before a closed pipe could
  // kill the process (its writes fail with EPIPE instead, and are reported).
  const std::string closed = earshot::io::reopen_closed_standard_streams();
  if (!closed.empty()) {
    std::fprintf(stderr, "earshotd: warning: %s was closed at start; it now goes to /dev/null\n",
                 closed.c_str());
  }
  std::signal(SIGPIPE, SIG_IGN);
  daemon::block_stop_signals();
  // The process is "earshotd" to ps, pidof and systemd even when started through a
  // dynamic loader, as the self-contained bundle does (the kernel names it ld-linux).
  static_cast<void>(::prctl(PR_SET_NAME, "earshotd", 0, 0, 0));  // best effort: a name only
  CLI::App app{"earshotd: real-time speaker detection and localization daemon"};
  app.set_version_flag("--version", earshot::version_line("earshotd"));
  Arguments args;
  daemon::ConfigOverrides overrides;
  app.add_option("--config", args.config,
                 std::string("Configuration file (default ") + kDefaultConfig + " if present)");
  CLI::Option* replay =
      app.add_option("--replay", args.replay, "Replay an audio file instead of live capture");
  app.add_option("--repeat", args.repeat,
                 "Replay: play the file this many times back to back, as one unbroken stream "
                 "(a soak test of hours from a short recording)")
      ->check(earshot::io::kPositiveCount)
      ->needs(replay)
      ->capture_default_str();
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
      ->check(CLI::NonNegativeNumber & earshot::io::kFinite);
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
    daemon::Daemon earshotd(load_configuration(args, overrides), run_options(args));
    earshotd.start();
    earshotd.supervise();
    return earshotd.stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "earshotd: error: %s\n", e.what());
    return 1;
  }
}
