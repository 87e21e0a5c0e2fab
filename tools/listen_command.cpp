#include "listen_command.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "earshot/io/cli_checks.hpp"
#include "earshot/io/dds_topics.hpp"
#include "earshot/io/standard_streams.hpp"

namespace earshot::tools {

namespace {

struct ListenOptions {
  int domain_id = -1;
  std::string prefix = "earshot";
  bool json = false;
  bool bearing = false;
  bool status = false;
  std::uint64_t count = 0;  // stop after this many frames (0: never)
  double timeout_s = 0;     // stop after this long without a frame (0: never)
};

std::atomic<bool> interrupted{false};
extern "C" void on_signal(int) { interrupted.store(true); }

double wall_clock_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double degrees(float radians) { return static_cast<double>(radians) * 180.0 / std::numbers::pi; }

std::string format_seconds(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", seconds);
  return text;
}

std::string clock_text(const io::DdsHeader& header) {
  const std::time_t seconds = header.sec;
  std::tm local{};
  localtime_r(&seconds, &local);
  char text[32];
  std::snprintf(text, sizeof text, "%02d:%02d:%02d.%03u", local.tm_hour, local.tm_min, local.tm_sec,
                header.nanosec / 1'000'000u);
  return text;
}

// A strip of azimuths as seen from behind the robot: +180 at the left end, 0 (ahead,
// '^') in the middle, -180 at the right end, so the robot's left (positive azimuth) is
// on the left. '*' marks the best source, 'o' the others.
std::string bearing_strip(const io::DdsDetections& frame) {
  constexpr int kWidth = 73;  // 5 degrees per character
  std::string strip(kWidth, '.');
  strip[0] = strip[kWidth - 1] = '|';
  strip[kWidth / 2] = '^';  // straight ahead
  for (std::size_t k = frame.sources.size(); k-- > 0;) {
    const double az = degrees(frame.sources[k].azimuth);
    const int column = static_cast<int>(std::lround((180.0 - az) / 360.0 * (kWidth - 1)));
    strip[static_cast<std::size_t>(std::clamp(column, 0, kWidth - 1))] = k == 0 ? '*' : 'o';
  }
  return strip;
}

// Text as a JSON string's contents: a publisher's name comes from the network.
std::string json_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

void print_detections(const io::DdsDetections& frame, const ListenOptions& options,
                      bool several_publishers) {
  const double latency_ms = (wall_clock_now_s() - frame.header.seconds()) * 1e3;
  if (options.json) {
    // Full float precision (%.9g) and the stamp as sent, so scripts lose nothing.
    std::printf(
        "{\"frame_index\": %llu, \"time\": %.6f, \"stamp\": {\"sec\": %d, \"nanosec\": %u}, "
        "\"frame_id\": \"%s\", \"publisher\": \"%s\", \"latency_ms\": %.3f, \"sources\": [",
        static_cast<unsigned long long>(frame.frame_index), frame.header.seconds(),
        frame.header.sec, frame.header.nanosec, json_escaped(frame.header.frame_id).c_str(),
        json_escaped(frame.publisher).c_str(), latency_ms);
    for (std::size_t k = 0; k < frame.sources.size(); ++k) {
      const io::DdsSource& s = frame.sources[k];
      std::printf(
          "%s{\"azimuth\": %.9g, \"azimuth_deg\": %.1f, \"elevation\": %.9g, "
          "\"likelihood\": %.9g, \"track_id\": %u, \"state\": \"%s\", "
          "\"azimuth_velocity\": %.9g}",
          k ? ", " : "", static_cast<double>(s.azimuth), degrees(s.azimuth),
          static_cast<double>(s.elevation), static_cast<double>(s.likelihood), s.track_id,
          json_escaped(s.state).c_str(), static_cast<double>(s.azimuth_velocity));
    }
    std::printf("]}\n");
  } else {
    std::printf("frame %6llu  %s", static_cast<unsigned long long>(frame.frame_index),
                clock_text(frame.header).c_str());
    if (options.bearing) std::printf("  %s", bearing_strip(frame).c_str());
    if (frame.sources.empty()) std::printf("  -");
    for (const io::DdsSource& s : frame.sources) {
      // "#3 +40.2° 0.91" for a track ("(coasting)" in a pause), "+40.2° 0.91" for a raw peak.
      if (s.track_id != 0) std::printf("  #%u", s.track_id);
      std::printf("  %+6.1f° %.2f", degrees(s.azimuth), static_cast<double>(s.likelihood));
      if (s.state == "coasting") std::printf(" (coasting)");
    }
    if (several_publishers) std::printf("  [%s]", frame.publisher.c_str());
    std::printf("\n");
  }
  io::check_standard_output();  // a listener whose output is gone stops, with the reason
}

void print_status(const io::DdsStatus& s, const ListenOptions& options) {
  if (options.json) {
    std::printf(
        "{\"status\": {\"time\": %.6f, \"state\": \"%s\", \"frames_processed\": %llu, "
        "\"hops_dropped\": %llu, \"xruns\": %llu, \"latency_p50_ms\": %.3f, "
        "\"latency_p99_ms\": %.3f, \"model\": \"%s\", \"instance\": \"%s\", \"health\": "
        "\"%s\"}}\n",
        s.header.seconds(), s.state.c_str(), static_cast<unsigned long long>(s.frames_processed),
        static_cast<unsigned long long>(s.hops_dropped), static_cast<unsigned long long>(s.xruns),
        static_cast<double>(s.latency_p50_ms), static_cast<double>(s.latency_p99_ms),
        json_escaped(s.model).c_str(), json_escaped(s.instance).c_str(),
        json_escaped(s.health).c_str());
  } else {
    std::printf(
        "status %s: %llu frames, %llu hops dropped, %llu xruns, p50 %.2f ms, p99 %.2f ms, "
        "health %s (%s)\n",
        s.state.c_str(), static_cast<unsigned long long>(s.frames_processed),
        static_cast<unsigned long long>(s.hops_dropped), static_cast<unsigned long long>(s.xruns),
        static_cast<double>(s.latency_p50_ms), static_cast<double>(s.latency_p99_ms),
        s.health.c_str(), s.model.c_str());
  }
  io::check_standard_output();  // a listener whose output is gone stops, with the reason
}

void run_listen(const ListenOptions& options) {
  io::DdsSettings settings;
  settings.domain_id = options.domain_id;
  settings.topic_prefix = options.prefix;
  io::DdsSubscriber subscriber(settings);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!options.json) {
    std::fprintf(stderr, "earshot listen: %s%s (Ctrl-C to stop)\n",
                 io::dds_topic_name(options.prefix, "detections").c_str(),
                 options.status ? " and status" : "");
  }
  std::uint64_t frames = 0;
  std::vector<std::string> publishers;  // of the detections, in order of appearance
  auto last_frame = std::chrono::steady_clock::now();
  while (!interrupted.load()) {
    subscriber.wait(DDS_MSECS(100));
    for (const io::DdsStatus& s : subscriber.take_status()) {
      if (options.status) print_status(s, options);
    }
    for (const io::DdsDetections& frame : subscriber.take_detections()) {
      if (std::find(publishers.begin(), publishers.end(), frame.publisher) == publishers.end()) {
        publishers.push_back(frame.publisher);
        if (publishers.size() > 1) {
          // Two daemons on one topic: their frames interleave; say so, and whose each is.
          std::fprintf(stderr,
                       "earshot listen: warning: detections from %zu publishers on %s, now "
                       "also %s; each line names its publisher\n",
                       publishers.size(), io::dds_topic_name(options.prefix, "detections").c_str(),
                       frame.publisher.c_str());
        }
      }
      print_detections(frame, options, publishers.size() > 1);
      last_frame = std::chrono::steady_clock::now();
      if (options.count > 0 && ++frames >= options.count) return;
    }
    (void)subscriber.take_likelihood();
    if (options.timeout_s > 0 && std::chrono::steady_clock::now() - last_frame >
                                     std::chrono::duration<double>(options.timeout_s)) {
      // A listener that asked for frames and got none (or fewer than --count) failed: a
      // script waiting on it must not read the silence as success.
      const std::string topic = io::dds_topic_name(options.prefix, "detections");
      if (frames == 0) {
        throw std::runtime_error("no frame on " + topic + " within " +
                                 format_seconds(options.timeout_s) +
                                 " (is earshotd running, "
                                 "on this DDS domain and prefix?)");
      }
      if (options.count > 0) {
        throw std::runtime_error(std::to_string(frames) + " of the " +
                                 std::to_string(options.count) + " frames asked for on " + topic +
                                 ", then none for " + format_seconds(options.timeout_s));
      }
      return;
    }
  }
}

}  // namespace

void add_listen_command(CLI::App& app) {
  auto options = std::make_shared<ListenOptions>();
  CLI::App* cmd = app.add_subcommand(
      "listen", "Print earshotd's detections from DDS as they arrive (a compact line per frame)");
  cmd->add_option("--domain", options->domain_id, "DDS domain (-1: Cyclone's default)")
      ->check(CLI::Range(-1, 230))
      ->capture_default_str();
  cmd->add_option("--prefix", options->prefix, "Topic prefix: rt/<prefix>/detections")
      ->check(
          [](const std::string& prefix) {
            return io::is_valid_topic_prefix(prefix) ? std::string()
                                                     : "'" + prefix + "' " + io::kTopicPrefixRule;
          },
          "PREFIX")
      ->capture_default_str();
  cmd->add_flag("--json", options->json,
                "One JSON object per frame (azimuths in radians and degrees, latency_ms)");
  cmd->add_flag("--bearing", options->bearing,
                "Draw the azimuths on a strip, +180 degrees (left) to -180 (right), '^' ahead");
  cmd->add_flag("--status", options->status, "Also print the daemon's status messages");
  cmd->add_option("--count", options->count, "Exit after this many frames")->check(io::kCount);
  cmd->add_option(
         "--timeout", options->timeout_s,
         "Exit after this many seconds without a frame: with an error when none arrived, or "
         "fewer than --count")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([options] { run_listen(*options); });
}

}  // namespace earshot::tools
