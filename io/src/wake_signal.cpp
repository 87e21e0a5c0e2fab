#include "earshot/io/wake_signal.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <ctime>

namespace earshot::io {

namespace {

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                  std::atomic<std::uint32_t>::is_always_lock_free,
              "the futex word must be a plain 32-bit integer");

long futex(std::atomic<std::uint32_t>& word, int op, std::uint32_t value, const timespec* timeout) {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), op | FUTEX_PRIVATE_FLAG, value,
                 timeout, nullptr, 0);
}

}  // namespace

void WakeSignal::notify() {
  // Sequentially consistent on both sides (here: word, then sleepers; in wait():
  // sleepers, then word): either the waiter sees the new word, or we see the waiter.
  word_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) != 0) futex(word_, FUTEX_WAKE, INT_MAX, nullptr);
}

void WakeSignal::wait(std::uint32_t seen, std::chrono::nanoseconds timeout) {
  if (timeout.count() <= 0) return;
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  const timespec relative{static_cast<time_t>(seconds.count()),
                          static_cast<long>((timeout - seconds).count())};
  sleepers_.fetch_add(1, std::memory_order_seq_cst);
  // FUTEX_WAIT itself re-checks the word against `seen` before sleeping (EAGAIN if it
  // moved); EINTR and ETIMEDOUT simply return: the caller re-checks.
  if (word_.load(std::memory_order_seq_cst) == seen) futex(word_, FUTEX_WAIT, seen, &relative);
  sleepers_.fetch_sub(1, std::memory_order_seq_cst);
}

}  // namespace earshot::io
