#pragma once
// The capture ring of docs/DESIGN.md: interleaved samples plus, per chunk written, its
// stream position and time. Two SPSC rings: samples first, then the chunk's stamp,
// so a stamp the consumer sees always has its samples in place. A chunk that does not
// fit is dropped whole and counted; the next stamp's first_frame shows the gap.
// Either side can sleep until the other has done enough (wait_for_frames, wait_for_space):
// the writer wakes the reader only once the frames it asked for are there, so a worker
// sleeps a whole hop, not a chunk, and neither side polls.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>

#include "earshot/io/spsc_ring.hpp"
#include "earshot/io/wake_signal.hpp"

namespace earshot::io {

struct ChunkStamp {
  std::uint64_t first_frame = 0;  // stream index of the chunk's first sample frame
  std::int64_t time_ns = 0;       // time of that frame (clock chosen by the source)
  std::uint32_t frames = 0;
};

class AudioRing {
 public:
  // capacity_frames: rounded up so that the samples fill a power of two; min_chunk_frames: the
  // smallest chunk a producer writes (bounds how many stamps can be waiting).
  AudioRing(std::size_t channels, std::size_t capacity_frames, std::size_t min_chunk_frames);

  std::size_t channels() const { return channels_; }
  std::size_t capacity_frames() const { return samples_.capacity() / channels_; }

  // Producer. `interleaved` holds whole frames. False (and counted) when it does not fit.
  [[nodiscard]] bool try_write(std::span<const float> interleaved, std::uint64_t first_frame,
                               std::int64_t time_ns);

  // Producer: frames that would fit now.
  std::size_t free_frames() const { return samples_.write_available() / channels_; }

  // Consumer: the next chunk's stamp and samples (out must hold stamp.frames * channels).
  [[nodiscard]] bool try_read(ChunkStamp& stamp, std::span<float> out);
  // Consumer: the next chunk's stamp without taking it.
  [[nodiscard]] bool peek(ChunkStamp& stamp);
  // Consumer: frames waiting.
  std::size_t frames_available() const { return samples_.read_available() / channels_; }

  // Consumer: sleeps until at least `frames` are waiting, wake() or `timeout` (at most a
  // day); true when they are waiting. Early futex returns (signals, stale wake-ups) sleep again.
  bool wait_for_frames(std::size_t frames, std::chrono::nanoseconds timeout);
  // Producer: sleeps until `frames` would fit, wake() or `timeout`; true when they fit.
  bool wait_for_space(std::size_t frames, std::chrono::nanoseconds timeout);
  // Ends both sides' waits now (the end of a replay, a stop request).
  void wake();

  std::uint64_t dropped_chunks() const { return samples_.dropped_writes(); }
  std::uint64_t dropped_frames() const { return samples_.dropped_items() / channels_; }

 private:
  std::size_t channels_;
  SpscRing<float> samples_;
  SpscRing<ChunkStamp> stamps_;
  // Sleeps on `signal` until holds() is true (true), `timeout` passes or wake() is
  // called (false), whatever early returns the futex makes.
  template <typename Condition>
  bool sleep_until(WakeSignal& signal, std::chrono::nanoseconds timeout, Condition&& holds);

  // Frames in capacity_frames() minus those waiting, from the two counters below.
  std::uint64_t free_of(std::uint64_t written, std::uint64_t read) const;

  // The wake-ups. Each side publishes its total of frames (written_, read_) and what it
  // waits for (frames_wanted_, space_wanted_) with sequentially consistent stores, and
  // reads the other's the same way, so no wake-up is lost (no fences: ThreadSanitizer
  // does not model them).
  WakeSignal data_;                              // frames written (the reader sleeps on it)
  WakeSignal space_;                             // frames read (the writer sleeps on it)
  std::atomic<std::uint64_t> written_{0};        // frames written so far (producer)
  std::atomic<std::uint64_t> read_{0};           // frames read so far (consumer)
  std::atomic<std::uint64_t> frames_wanted_{1};  // the reader wakes at this many frames
  std::atomic<std::uint64_t> space_wanted_{0};   // the writer, at this much room; 0: none
  std::atomic<std::uint32_t> wakes_{0};          // wake() calls: they end every wait
  bool have_peeked_ = false;
  ChunkStamp peeked_{};
};

}  // namespace earshot::io
