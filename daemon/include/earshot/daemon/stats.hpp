#pragma once
// One snapshot of earshotd's counters, taken in one place (Daemon::stats()) and used by
// every report: the STATUS= line for systemd, the status topic and the exit summary.

#include <cstdint>
#include <string>

#include "earshot/io/dds_topics.hpp"

namespace earshot::daemon {

struct Stats {
  std::uint64_t frames = 0;
  std::uint64_t hops_dropped = 0;
  std::uint64_t chunks_dropped = 0;        // the capture ring was full
  std::uint64_t xruns = 0;                 // overruns and suspends of the device
  std::uint64_t lost_frames = 0;           // audio the device lost (estimated from its clock)
  std::uint64_t frames_not_published = 0;  // the publish queue was full
  std::uint64_t max_backlog_frames = 0;
  std::uint64_t frames_quiet = 0;         // the signal gate: too quiet to localize
  std::uint64_t frames_dead_channel = 0;  // the signal gate: a microphone dead
  int dead_channel = -1;                  // the last dead microphone (-1: none)
  double latency_p50_ms = 0;              // processing time per frame
  double latency_p99_ms = 0;
  double latency_max_ms = 0;
  std::string capture_state;  // "running", "recovering", "device lost"
  // The channels' health now (HealthWatch::describe): "ok", "channel 2 dead", ...
  std::string health = "ok";
  std::uint64_t health_events_lost = 0;  // fault changes the log had no room for
};

// "frames 12, hops dropped 0, ..., latency p50 0.49 ms p99 0.72 ms": systemd's STATUS=.
std::string status_line(const Stats& stats);
// "12 frames, 0 hops dropped, ..., processing per frame p50 0.49 ms, ...": the exit line.
std::string summary_line(const Stats& stats);
// The status topic's message; `state` is the daemon's (running, stopping, stopped, or
// the capture's own), `model` what runs ("tsnn /usr/share/... (int8)").
io::DdsStatus status_message(const Stats& stats, const std::string& state, const std::string& model,
                             const std::string& frame_id, double time_s);

}  // namespace earshot::daemon
