#pragma once
// Channel health for earshotd: measured in the worker thread on every chunk of the
// stream (core/channel_health.hpp), reported by the supervising thread. The worker turns
// each change of a fault into an event on a lock-free ring, so a fault that begins and
// ends between two looks of the supervisor is still logged, and keeps the current state
// in atomics for the status reports. The worker never blocks or allocates here.

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "earshot/core/channel_health.hpp"
#include "earshot/io/spsc_ring.hpp"

namespace earshot::daemon {

struct HealthEvent {
  double stream_s = 0;        // seconds of audio from the stream's start, at the block's end
  double since_s = 0;         // ends: when the fault began
  std::int32_t channel = -1;  // -1: the input as a whole (silence)
  std::uint8_t fault = 0;     // a ChannelFault bit (0 for silence)
  bool begins = true;
  ChannelMeasurement measured;  // the channel's, over the deciding block
  float loudest_dbfs = 0;       // the loudest channel's level (silence: the input's level)
};

// "warning: channel 2 dead at 1.00 s of audio (level -inf dBFS, the loudest channel
// -31.2 dBFS)", "channel 2 no longer dead at 4.25 s of audio (after 3.25 s)".
std::string health_event_text(const HealthEvent& event);

class HealthWatch {
 public:
  explicit HealthWatch(const ChannelHealthOptions& options);

  // Worker thread: a chunk of the stream (interleaved), first frame at `first_frame`.
  void observe(std::span<const float> interleaved, std::uint64_t first_frame);

  // Supervisor: calls `log(event)` for each event since the last call, oldest first.
  template <typename Log>
  void drain(Log&& log) {
    HealthEvent event;
    while (events_.try_read(std::span(&event, 1))) log(event);
  }
  // Events the ring had no room for (a fault flickering faster than it is drained).
  std::uint64_t events_lost() const { return events_.dropped_writes(); }
  // "ok", "input silent", "channel 2 dead, channel 3 clipping": the state now.
  std::string describe() const;

 private:
  void push(const HealthEvent& event);

  ChannelHealth health_;
  int sample_rate_hz_;
  double silent_since_s_ = 0;
  std::array<std::array<double, 4>, kHealthMaxChannels> since_s_{};
  io::SpscRing<HealthEvent> events_;
  std::atomic<bool> shared_silent_{false};
  std::array<std::atomic<std::uint8_t>, kHealthMaxChannels> shared_faults_{};
};

}  // namespace earshot::daemon
