#include "earshot/io/audio_ring.hpp"

#include <algorithm>
#include <bit>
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
  // Orders the index just published before the load of frames_wanted_; the reader's
  // fence in wait_for_frames() mirrors it, so one of the two sees the other.
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (frames_available() >= frames_wanted_.load(std::memory_order_relaxed)) data_.notify();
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
  const bool read = samples_.try_read(out.first(count));
  (void)read;
  have_peeked_ = false;
  std::atomic_thread_fence(std::memory_order_seq_cst);  // as in try_write()
  const std::size_t wanted = space_wanted_.load(std::memory_order_relaxed);
  if (wanted != 0 && free_frames() >= wanted) space_.notify();
  return true;
}

bool AudioRing::wait_for_frames(std::size_t frames, std::chrono::nanoseconds timeout) {
  frames_wanted_.store(frames == 0 ? 1 : frames, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_seq_cst);
  const std::uint32_t seen = data_.value();
  if (frames_available() >= frames) return true;
  data_.wait(seen, timeout);
  return frames_available() >= frames;
}

bool AudioRing::wait_for_space(std::size_t frames, std::chrono::nanoseconds timeout) {
  space_wanted_.store(frames == 0 ? 1 : frames, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_seq_cst);
  const std::uint32_t seen = space_.value();
  bool fits = free_frames() >= frames;
  if (!fits) {
    space_.wait(seen, timeout);
    fits = free_frames() >= frames;
  }
  space_wanted_.store(0, std::memory_order_relaxed);
  return fits;
}

void AudioRing::wake() {
  data_.notify();
  space_.notify();
}

}  // namespace earshot::io
