#pragma once
// A wake-up between two threads that never takes a lock: one thread bumps a counter
// (notify), the other sleeps in the kernel until the counter moves (a Linux futex).
// notify() costs one atomic add, plus one system call only when somebody sleeps, so a
// real-time producer can call it on every chunk. A waiter reads value() before it
// checks its condition and passes that value to wait(): a notify() in between makes
// wait() return at once, so no wake-up is lost. wait() may return early; callers
// re-check their condition.

#include <atomic>
#include <chrono>
#include <cstdint>

namespace earshot::io {

class WakeSignal {
 public:
  std::uint32_t value() const { return word_.load(std::memory_order_seq_cst); }
  void notify();
  // Sleeps while the counter still equals `seen`, at most `timeout`.
  void wait(std::uint32_t seen, std::chrono::nanoseconds timeout);

 private:
  std::atomic<std::uint32_t> word_{0};      // the futex word
  std::atomic<std::uint32_t> sleepers_{0};  // threads inside wait()
};

}  // namespace earshot::io
