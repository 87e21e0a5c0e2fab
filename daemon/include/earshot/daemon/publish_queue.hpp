#pragma once
// Frames go from the worker to a publisher thread through a lock-free SPSC ring, so
// the worker never waits on a sink (DDS, a stdout pipe nobody reads, the journal).
// When the ring is full the frame is dropped and counted, unless the queue is told to
// wait (a fast replay, whose output must be complete and deterministic).

#include <atomic>
#include <cstdint>
#include <vector>

#include "earshot/core/latency_histogram.hpp"
#include "earshot/daemon/worker.hpp"
#include "earshot/io/spsc_ring.hpp"
#include "earshot/io/wake_signal.hpp"

namespace earshot::daemon {

struct QueuedFrame {
  FrameResult frame;
  double time_s = 0;
  std::int64_t queued_ns = 0;  // steady clock, when the worker queued it
};

class PublishQueue final : public FrameSink {
 public:
  PublishQueue(std::size_t capacity, bool wait_when_full);

  // Worker thread.
  void publish(const FrameResult& frame, double time_s) override;

  // The publish thread: hands every frame to every sink, until `stop` is set and the
  // queue is empty. A sink that throws is reported once and counted, not fatal.
  void run(const std::vector<FrameSink*>& sinks, const std::atomic<bool>& stop);
  // Wakes run() (after setting its stop flag).
  void wake();

  std::uint64_t dropped() const { return ring_.dropped_writes(); }
  // Per frame, from the worker queueing it to every sink having published it; read
  // after run() returns.
  const LatencyHistogram& publishing() const { return publishing_; }
  std::uint64_t sink_errors() const { return sink_errors_.load(); }

 private:
  io::SpscRing<QueuedFrame> ring_;
  bool wait_when_full_;
  std::atomic<std::uint32_t> pushed_{0};  // futex word: bumped on every push and wake
  io::WakeSignal taken_;                  // bumped on every frame taken (a full queue waits)
  std::atomic<std::uint64_t> sink_errors_{0};
  LatencyHistogram publishing_;  // publisher thread only
};

}  // namespace earshot::daemon
