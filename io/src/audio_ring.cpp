#include "earshot/io/audio_ring.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <stdexcept>
#include <string>

namespace earshot::io {

namespace {

std::size_t stamp_capacity(std::size_t capacity_frames, std::size_t min_chunk_frames) {
  // At most capacity/min_chunk stamps can wait; twice that leaves room for a short
  // last chunk, so a stamp write never fails once its samples fitted.
  return std::bit_ceil(2 * (capacity_frames / min_chunk_frames) + 2);
}

}  // namespace

AudioRing::AudioRing(std::size_t channels, std::size_t capacity_frames,
                     std::size_t min_chunk_frames)
    : channels_(channels),
      // Chunks are whole frames, so any channel count works with a power-of-two sample
      // capacity: a frame may straddle the wrap, the ring copies in two segments.
      samples_(std::bit_ceil(std::max<std::size_t>(channels, 1) * capacity_frames)),
      stamps_(stamp_capacity(capacity_frames, min_chunk_frames == 0 ? 1 : min_chunk_frames)) {
  if (channels == 0) throw std::invalid_argument("AudioRing: no channel");
}

bool AudioRing::try_write(std::span<const float> interleaved, std::uint64_t first_frame,
                          std::int64_t time_ns) {
  if (interleaved.size() % channels_ != 0) {
    throw std::invalid_argument("AudioRing: a chunk must hold whole frames");
  }
  if (!samples_.try_write(interleaved)) return false;
  const ChunkStamp stamp{first_frame, time_ns,
                         static_cast<std::uint32_t>(interleaved.size() / channels_)};
  // Cannot fail: see stamp_capacity().
  const bool stamped = stamps_.try_write(std::span<const ChunkStamp>(&stamp, 1));
  (void)stamped;
  // Sequentially consistent, as the reader's store of frames_wanted_ and load of written_
  // in wait_for_frames(): either it sees these frames, or we see what it asks for.
  const std::uint64_t written = written_.load(std::memory_order_relaxed) + stamp.frames;
  written_.store(written, std::memory_order_seq_cst);
  const std::uint64_t waiting = written - read_.load(std::memory_order_seq_cst);
  if (waiting >= frames_wanted_.load(std::memory_order_seq_cst)) data_.notify();
  return true;
}

bool AudioRing::peek(ChunkStamp& stamp) {
  if (!have_peeked_) {
    if (!stamps_.try_read(std::span<ChunkStamp>(&peeked_, 1))) return false;
    have_peeked_ = true;
  }
  stamp = peeked_;
  return true;
}

bool AudioRing::try_read(ChunkStamp& stamp, std::span<float> out) {
  if (!peek(stamp)) return false;
  const std::size_t count = static_cast<std::size_t>(stamp.frames) * channels_;
  if (out.size() < count) {
    throw std::invalid_argument("AudioRing: the read buffer holds fewer samples than the chunk");
  }
  // The samples were published before the stamp: this read cannot fail.
  const bool taken = samples_.try_read(out.first(count));
  (void)taken;
  have_peeked_ = false;
  const std::uint64_t read = read_.load(std::memory_order_relaxed) + stamp.frames;
  read_.store(read, std::memory_order_seq_cst);  // as written_ in try_write()
  const std::uint64_t wanted = space_wanted_.load(std::memory_order_seq_cst);
  if (wanted != 0 && free_of(written_.load(std::memory_order_seq_cst), read) >= wanted) {
    space_.notify();
  }
  return true;
}

template <typename Condition>
bool AudioRing::sleep_until(WakeSignal& signal, std::chrono::nanoseconds timeout,
                            Condition&& holds) {
  // One futex wait is not enough: it also returns for a notify() meant for an earlier,
  // smaller request, or for a signal. So re-check and sleep again until the condition
  // holds, the deadline passes, or wake() was called since we started.
  const std::uint32_t wakes = wakes_.load(std::memory_order_seq_cst);
  // A day bounds the deadline so that a huge timeout cannot overflow the clock.
  const auto deadline = std::chrono::steady_clock::now() +
                        std::min<std::chrono::nanoseconds>(timeout, std::chrono::hours(24));
  for (;;) {
    const std::uint32_t seen = signal.value();  // before the check: no wake-up is lost
    if (holds()) return true;
    if (wakes_.load(std::memory_order_seq_cst) != wakes) return false;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    signal.wait(seen, left);
  }
}

bool AudioRing::wait_for_frames(std::size_t frames, std::chrono::nanoseconds timeout) {
  frames_wanted_.store(std::max<std::size_t>(frames, 1), std::memory_order_seq_cst);
  return sleep_until(data_, timeout, [&] {
    return written_.load(std::memory_order_seq_cst) - read_.load(std::memory_order_relaxed) >=
           frames;
  });
}

bool AudioRing::wait_for_space(std::size_t frames, std::chrono::nanoseconds timeout) {
  space_wanted_.store(std::max<std::size_t>(frames, 1), std::memory_order_seq_cst);
  const bool fits = sleep_until(space_, timeout, [&] {
    return free_of(written_.load(std::memory_order_relaxed),
                   read_.load(std::memory_order_seq_cst)) >= frames;
  });
  space_wanted_.store(0, std::memory_order_relaxed);
  return fits;
}

std::uint64_t AudioRing::free_of(std::uint64_t written, std::uint64_t read) const {
  const std::uint64_t capacity = capacity_frames();
  return capacity - std::min<std::uint64_t>(capacity, written - read);
}

void AudioRing::wake() {
  wakes_.fetch_add(1, std::memory_order_seq_cst);  // before the notify: the sleeper sees it
  data_.notify();
  space_.notify();
}

}  // namespace earshot::io
