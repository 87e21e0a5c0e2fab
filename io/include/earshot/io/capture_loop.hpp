#pragma once
// The capture thread's loop: reads fixed-size chunks from a capture device, converts
// them to float, stamps each with the (fitted) monotonic time of its first frame and
// writes it to the ring, which never blocks (a full ring drops and counts). Overruns
// and suspends are recovered and counted; the samples they lost are estimated from
// the timestamps and skipped in the stream index, so the worker sees the gap. A device
// that disappears is closed and re-opened with exponential back-off.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "earshot/core/stream_clock.hpp"
#include "earshot/io/audio_ring.hpp"
#include "earshot/io/pcm_device.hpp"

namespace earshot::io {

enum class CaptureState : int { running, recovering, device_lost, stopped };
const char* to_string(CaptureState state);

struct CaptureOptions {
  std::size_t chunk_frames = 1024;  // frames per read, and per ring chunk
  std::chrono::milliseconds retry_first{100};
  std::chrono::milliseconds retry_max{5000};
  // Rare events (device lost, back, re-open failing), for the log. Called from the
  // capture thread.
  std::function<void(const std::string&)> on_event;
};

struct CaptureStats {
  std::atomic<std::uint64_t> chunks{0};
  std::atomic<std::uint64_t> frames{0};       // frames read from the device
  std::atomic<std::uint64_t> xruns{0};        // overruns (-EPIPE)
  std::atomic<std::uint64_t> suspends{0};     // -ESTRPIPE
  std::atomic<std::uint64_t> lost_frames{0};  // estimated frames lost to xruns and outages
  std::atomic<std::uint64_t> device_losses{0};
  std::atomic<std::uint64_t> reopen_failures{0};
  std::atomic<int> state{static_cast<int>(CaptureState::running)};
};

class CaptureLoop {
 public:
  // `device` is open already (with `settings`), so start-up can refuse a missing one.
  CaptureLoop(PcmDevice& device, const PcmSettings& settings, CaptureOptions options);

  // Until `stop`. A read blocked in the device is not interrupted by `stop`: the
  // caller also interrupts the device (AlsaPcm::abort) or lets the next period end it.
  void run(AudioRing& ring, const std::atomic<bool>& stop);

  const CaptureStats& stats() const { return stats_; }
  CaptureState state() const { return static_cast<CaptureState>(stats_.state.load()); }

 private:
  void handle_error(int error);
  void lose_device(int error);
  bool reopen(const std::atomic<bool>& stop);
  void take_chunk(AudioRing& ring, std::size_t frames);
  void adopt(const PcmSettings& settings);
  void event(const std::string& text) const;
  void set_state(CaptureState state) { stats_.state.store(static_cast<int>(state)); }

  PcmDevice& device_;
  PcmSettings settings_;
  CaptureOptions options_;
  std::vector<unsigned char> raw_;
  std::vector<float> samples_;
  StreamClock clock_;
  std::uint64_t next_frame_ = 0;
  bool discontinuity_ = false;
  std::chrono::milliseconds retry_delay_;
  CaptureStats stats_;
};

}  // namespace earshot::io
