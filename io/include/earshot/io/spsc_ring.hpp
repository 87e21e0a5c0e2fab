#pragma once
// A single-producer single-consumer lock-free ring for the capture path: the ALSA
// thread writes, the worker reads. Capacity is a power of two and fixed at
// construction; indices run free (fill = write - read) so no slot is wasted. Each side
// owns its index on its own cache line and keeps a cached copy of the other's, so the
// shared line is touched only when the cache says "full" or "empty". A write that does
// not fit is dropped whole and counted: the producer never blocks and never
// overwrites unread data.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <type_traits>

namespace earshot::io {

// Our own constant: std::hardware_destructive_interference_size warns on g++ 12.
inline constexpr std::size_t kCacheLine = 64;

template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "ring elements are copied as bytes");
  static_assert(std::atomic<std::size_t>::is_always_lock_free, "needs lock-free indices");

 public:
  explicit SpscRing(std::size_t capacity)
      : capacity_(capacity), mask_(capacity - 1), slots_(std::make_unique<T[]>(capacity)) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) {
      throw std::invalid_argument("SpscRing: capacity must be a power of two >= 2");
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const { return capacity_; }

  // Producer: appends all of `items`, or nothing when they do not fit (counted).
  [[nodiscard]] bool try_write(std::span<const T> items) {
    const std::size_t write = producer_.index.load(std::memory_order_relaxed);
    if (capacity_ - (write - producer_.cached_other) < items.size()) {
      producer_.cached_other = consumer_.index.load(std::memory_order_acquire);
      if (capacity_ - (write - producer_.cached_other) < items.size()) {
        dropped_writes_.fetch_add(1, std::memory_order_relaxed);
        dropped_items_.fetch_add(items.size(), std::memory_order_relaxed);
        return false;
      }
    }
    copy_in(write, items);
    producer_.index.store(write + items.size(), std::memory_order_release);
    return true;
  }

  // Consumer: fills all of `out`, or reads nothing when fewer items are waiting.
  [[nodiscard]] bool try_read(std::span<T> out) {
    const std::size_t read = consumer_.index.load(std::memory_order_relaxed);
    if (consumer_.cached_other - read < out.size()) {
      consumer_.cached_other = producer_.index.load(std::memory_order_acquire);
      if (consumer_.cached_other - read < out.size()) return false;
    }
    copy_out(read, out);
    consumer_.index.store(read + out.size(), std::memory_order_release);
    return true;
  }

  // Consumer: drops up to n waiting items unread (skipping to the newest); returns how many.
  std::size_t discard(std::size_t n) {
    const std::size_t read = consumer_.index.load(std::memory_order_relaxed);
    consumer_.cached_other = producer_.index.load(std::memory_order_acquire);
    const std::size_t skipped = std::min(n, consumer_.cached_other - read);
    consumer_.index.store(read + skipped, std::memory_order_release);
    return skipped;
  }

  // Consumer: items waiting now (a lower bound while the producer runs).
  std::size_t read_available() const {
    return producer_.index.load(std::memory_order_acquire) -
           consumer_.index.load(std::memory_order_relaxed);
  }

  // Producer: free slots now (a lower bound while the consumer runs).
  std::size_t write_available() const {
    return capacity_ - (producer_.index.load(std::memory_order_relaxed) -
                        consumer_.index.load(std::memory_order_acquire));
  }

  std::uint64_t dropped_writes() const { return dropped_writes_.load(std::memory_order_relaxed); }
  std::uint64_t dropped_items() const { return dropped_items_.load(std::memory_order_relaxed); }

 private:
  // Two segments at most: up to the end of the buffer, then from its start.
  void copy_in(std::size_t index, std::span<const T> items) {
    const std::size_t start = index & mask_;
    const std::size_t first = std::min(items.size(), capacity_ - start);
    std::copy_n(items.data(), first, slots_.get() + start);
    std::copy_n(items.data() + first, items.size() - first, slots_.get());
  }
  void copy_out(std::size_t index, std::span<T> out) const {
    const std::size_t start = index & mask_;
    const std::size_t first = std::min(out.size(), capacity_ - start);
    std::copy_n(slots_.get() + start, first, out.data());
    std::copy_n(slots_.get(), out.size() - first, out.data() + first);
  }

  struct alignas(kCacheLine) Side {
    std::atomic<std::size_t> index{0};  // this side's own, free-running
    std::size_t cached_other = 0;       // last seen value of the other side's index
  };

  const std::size_t capacity_;
  const std::size_t mask_;
  std::unique_ptr<T[]> slots_;
  Side producer_;
  Side consumer_;
  alignas(kCacheLine) std::atomic<std::uint64_t> dropped_writes_{0};
  std::atomic<std::uint64_t> dropped_items_{0};
};

}  // namespace earshot::io
