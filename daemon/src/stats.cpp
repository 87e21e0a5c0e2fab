#include "earshot/daemon/stats.hpp"

#include <cstdio>
#include <string>

namespace earshot::daemon {

namespace {

unsigned long long ull(std::uint64_t v) { return static_cast<unsigned long long>(v); }

// "" without gated frames, else ", 3 frames quiet, 12 with a dead microphone (2)".
std::string gated_text(const Stats& s) {
  if (s.frames_quiet == 0 && s.frames_dead_channel == 0) return "";
  char text[160];
  if (s.frames_dead_channel == 0) {
    std::snprintf(text, sizeof text, ", %llu frames quiet", ull(s.frames_quiet));
  } else {
    std::snprintf(text, sizeof text, ", %llu frames quiet, %llu with a dead microphone (%d)",
                  ull(s.frames_quiet), ull(s.frames_dead_channel), s.dead_channel);
  }
  return text;
}

}  // namespace

std::string status_line(const Stats& s) {
  char text[320];
  std::snprintf(text, sizeof text,
                "frames %llu, hops dropped %llu, chunks dropped %llu, xruns %llu, lost frames "
                "%llu, capture %s, latency p50 %.2f ms p99 %.2f ms",
                ull(s.frames), ull(s.hops_dropped), ull(s.chunks_dropped), ull(s.xruns),
                ull(s.lost_frames), s.capture_state.c_str(), s.latency_p50_ms, s.latency_p99_ms);
  return text + gated_text(s) + ", health " + s.health;
}

std::string summary_line(const Stats& s) {
  char text[400];
  std::snprintf(text, sizeof text,
                "%llu frames, %llu hops dropped, %llu chunks dropped, %llu xruns, %llu frames "
                "lost, %llu frames not published; max backlog %llu frames; processing per frame "
                "p50 %.2f ms, p99 %.2f ms, max %.2f ms",
                ull(s.frames), ull(s.hops_dropped), ull(s.chunks_dropped), ull(s.xruns),
                ull(s.lost_frames), ull(s.frames_not_published), ull(s.max_backlog_frames),
                s.latency_p50_ms, s.latency_p99_ms, s.latency_max_ms);
  std::string health = s.health == "ok" ? "" : "; health at the end: " + s.health;
  if (s.health_events_lost > 0) {
    health += "; " + std::to_string(s.health_events_lost) + " health changes not logged";
  }
  return text + gated_text(s) + health;
}

io::DdsStatus status_message(const Stats& stats, const std::string& state, const std::string& model,
                             const std::string& frame_id, double time_s) {
  io::DdsStatus status;
  status.header = io::header_at(time_s, frame_id);
  status.state = state;
  status.frames_processed = stats.frames;
  status.hops_dropped = stats.hops_dropped;
  status.xruns = stats.xruns;
  status.latency_p50_ms = static_cast<float>(stats.latency_p50_ms);
  status.latency_p99_ms = static_cast<float>(stats.latency_p99_ms);
  status.model = model;
  status.health = stats.health;
  return status;
}

}  // namespace earshot::daemon
