#pragma once
// Feeds an audio file into the capture ring as the ALSA thread would, so everything
// downstream is identical to live capture. Paced in real time (chunk k is written at
// start + k * chunk / fs), or as fast as the consumer takes it (it then waits for room
// instead of dropping, so the output does not depend on timing). The file is read a
// chunk at a time: memory does not grow with its length. It may be played several times
// back to back as one unbroken stream (a soak test of hours from a short recording).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "earshot/io/audio_file.hpp"
#include "earshot/io/audio_ring.hpp"

namespace earshot::io {

enum class ReplayPace { realtime, fast };

class ReplaySource {
 public:
  ReplaySource(AudioFileReader file, std::size_t chunk_frames, ReplayPace pace,
               std::uint64_t repeats = 1);

  // Writes the whole file `repeats` times (or until `stop`), then returns; throws FileError when
  // the file turns out to be truncated or corrupt on the way (what came before is in the ring).
  // Stamps (ns) of a chunk's first sample: in real time, CLOCK_MONOTONIC as if captured live
  // (steady_clock is CLOCK_MONOTONIC on Linux); fast, its time from the start of the file.
  void run(AudioRing& ring, const std::atomic<bool>& stop);

  std::uint64_t chunks_written() const { return chunks_written_.load(); }
  std::uint64_t repeats() const { return repeats_; }

 private:
  AudioFileReader file_;
  std::size_t chunk_frames_;
  std::vector<float> chunk_;
  ReplayPace pace_;
  std::uint64_t repeats_;
  std::atomic<std::uint64_t> chunks_written_{0};
};

}  // namespace earshot::io
