#include "earshot/daemon/health_watch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace earshot::daemon {

namespace {

constexpr std::size_t kEventCapacity = 256;  // a power of two, as the ring needs

std::string measured_text(const HealthEvent& e) {
  char text[160];
  const ChannelMeasurement& m = e.measured;
  switch (e.fault) {
    case kChannelStuck:
      std::snprintf(text, sizeof text, "stuck at %+.3f, level %.1f dBFS", m.dc, m.level_dbfs);
      break;
    case kChannelClipping:
      std::snprintf(text, sizeof text, "%.2f %% of its samples at full scale",
                    m.clip_fraction * 100.0);
      break;
    case kChannelUncorrelated:
      std::snprintf(text, sizeof text,
                    "its best correlation with another channel %.2f, level %.1f dBFS",
                    m.correlation, m.level_dbfs);
      break;
    default:  // dead
      std::snprintf(text, sizeof text, "level %.1f dBFS, the loudest channel %.1f dBFS",
                    m.level_dbfs, e.loudest_dbfs);
  }
  return text;
}

}  // namespace

std::string health_event_text(const HealthEvent& e) {
  const std::string channel = "channel " + std::to_string(e.channel);
  const char* fault = channel_fault_name(e.fault);
  char text[320];
  if (e.begins) {
    const std::string what = e.channel < 0 ? "input silent" : channel + " " + fault;
    char level[48];
    std::snprintf(level, sizeof level, "level %.1f dBFS", e.loudest_dbfs);
    const std::string measured = e.channel < 0 ? level : measured_text(e);
    std::snprintf(text, sizeof text, "warning: %s at %.2f s of audio (%s)", what.c_str(),
                  e.stream_s, measured.c_str());
  } else {
    const std::string what =
        e.channel < 0 ? "input no longer silent" : channel + " no longer " + fault;
    std::snprintf(text, sizeof text, "%s at %.2f s of audio (after %.2f s)", what.c_str(),
                  e.stream_s, e.stream_s - e.since_s);
  }
  return text;
}

HealthWatch::HealthWatch(const ChannelHealthOptions& options)
    : health_(options), sample_rate_hz_(options.sample_rate_hz), events_(kEventCapacity) {}

void HealthWatch::push(const HealthEvent& event) {
  (void)events_.try_write(std::span(&event, 1));  // a full ring counts the loss
}

void HealthWatch::observe(std::span<const float> interleaved, std::uint64_t first_frame) {
  if (!health_.observe(interleaved, first_frame)) return;
  // A chunk (at most 4096 frames) completes at most one block (0.25 s): its verdicts are
  // at that block's end.
  const double now_s = static_cast<double>(health_.block_end_frame()) / sample_rate_hz_;
  // The shared atomics hold the state last reported; only this thread writes them.
  if (const bool silent = health_.input_silent(); silent != shared_silent_.load()) {
    HealthEvent e;
    e.stream_s = now_s;
    e.since_s = silent_since_s_;
    e.begins = silent;
    e.loudest_dbfs = health_.input_level_dbfs();
    push(e);
    silent_since_s_ = now_s;
    shared_silent_.store(silent);
  }
  for (std::size_t c = 0; c < health_.channels(); ++c) {
    const std::uint8_t now = health_.faults(c);
    const std::uint8_t before = shared_faults_[c].load();
    if (now == before) continue;
    for (std::size_t b = 0; b < std::size(kChannelFaultBits); ++b) {
      const std::uint8_t bit = kChannelFaultBits[b];
      if ((now & bit) == (before & bit)) continue;
      HealthEvent e;
      e.stream_s = now_s;
      e.since_s = since_s_[c][b];
      e.channel = static_cast<std::int32_t>(c);
      e.fault = bit;
      e.begins = (now & bit) != 0;
      e.measured = health_.measurement(c);
      e.loudest_dbfs = health_.loudest_level_dbfs();
      push(e);
      since_s_[c][b] = now_s;
    }
    shared_faults_[c].store(now);
  }
}

std::string HealthWatch::describe() const {
  std::array<std::uint8_t, kHealthMaxChannels> faults{};
  for (std::size_t c = 0; c < health_.channels(); ++c) faults[c] = shared_faults_[c].load();
  return describe_health(shared_silent_.load(), std::span(faults.data(), health_.channels()));
}

}  // namespace earshot::daemon
