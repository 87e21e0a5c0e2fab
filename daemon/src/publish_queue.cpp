#include "earshot/daemon/publish_queue.hpp"

#include <chrono>
#include <cstdio>
#include <exception>
#include <span>

namespace earshot::daemon {

PublishQueue::PublishQueue(std::size_t capacity, bool wait_when_full)
    : ring_(capacity), wait_when_full_(wait_when_full) {}

void PublishQueue::publish(const FrameResult& frame, double time_s) {
  const QueuedFrame item{frame, time_s,
                         std::chrono::steady_clock::now().time_since_epoch().count()};
  const std::span<const QueuedFrame> one(&item, 1);
  if (wait_when_full_) {
    // Sleeps until the publisher thread takes a frame (it notifies every take).
    while (ring_.write_available() == 0) {
      const std::uint32_t seen = taken_.value();
      if (ring_.write_available() != 0) break;
      taken_.wait(seen, std::chrono::milliseconds(100));
    }
  }
  (void)ring_.try_write(one);  // full: dropped and counted by the ring
  pushed_.fetch_add(1, std::memory_order_release);
  pushed_.notify_one();
}

void PublishQueue::wake() {
  pushed_.fetch_add(1, std::memory_order_release);
  pushed_.notify_one();
}

void PublishQueue::run(const std::vector<FrameSink*>& sinks, const std::atomic<bool>& stop) {
  QueuedFrame item;
  const std::span<QueuedFrame> one(&item, 1);
  bool reported = false;
  while (true) {
    const std::uint32_t seen = pushed_.load(std::memory_order_acquire);
    if (ring_.try_read(one)) {
      taken_.notify();
      for (FrameSink* sink : sinks) {
        try {
          sink->publish(item.frame, item.time_s);
        } catch (const std::exception& e) {
          sink_errors_.fetch_add(1);
          if (!reported)
            std::fprintf(stderr, "earshotd: warning: publishing failed: %s\n", e.what());
          reported = true;
        }
      }
      const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
      publishing_.record(static_cast<double>(now - item.queued_ns) * 1e-9);
      continue;
    }
    if (stop.load()) break;
    pushed_.wait(seen, std::memory_order_acquire);  // until the next push or wake
  }
}

}  // namespace earshot::daemon
