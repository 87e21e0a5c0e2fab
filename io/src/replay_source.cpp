#include "earshot/io/replay_source.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

namespace earshot::io {

ReplaySource::ReplaySource(AudioFileReader file, std::size_t chunk_frames, ReplayPace pace,
                           std::uint64_t repeats)
    : file_(std::move(file)), chunk_frames_(chunk_frames), pace_(pace), repeats_(repeats) {
  if (chunk_frames_ == 0) throw std::invalid_argument("ReplaySource: chunk of 0 frames");
  if (repeats_ == 0) throw std::invalid_argument("ReplaySource: 0 repeats");
  chunk_.resize(chunk_frames_ * static_cast<std::size_t>(file_.channels()));
}

void ReplaySource::run(AudioRing& ring, const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto channels = static_cast<std::size_t>(file_.channels());
  const double fs = file_.sample_rate_hz();
  // Stream position of the current pass's first frame: the passes follow each other
  // without a gap, so downstream sees one recording `repeats` times as long. 64-bit:
  // on i386 a size_t would wrap after a day of audio.
  std::uint64_t pass_start = 0;
  for (std::uint64_t pass = 0; pass < repeats_ && !stop.load(); ++pass) {
    if (pass > 0) {
      file_.rewind();
      pass_start += file_.frames();
    }
    while (file_.position() < file_.frames() && !stop.load()) {
      const std::uint64_t first = pass_start + file_.position();
      const std::size_t frames = file_.read(chunk_);
      const std::span<const float> chunk(chunk_.data(), frames * channels);
      const auto stream_ns = static_cast<std::int64_t>(static_cast<double>(first) / fs * 1e9);
      if (pace_ == ReplayPace::realtime) {
        // Stamped like live capture: the monotonic time the chunk's first frame "arrived".
        const std::int64_t stamp_ns =
            std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count() +
            stream_ns;
        // A chunk can be written once its last sample would have been captured.
        std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                                  static_cast<double>(first + frames) / fs * 1e9)));
        (void)ring.try_write(chunk, first, stamp_ns);  // a full ring drops, like capture
      } else {
        // Sleeps until the worker has made room (bounded, so a stop is seen).
        while (!ring.wait_for_space(frames, std::chrono::milliseconds(100)) && !stop.load()) {
        }
        if (stop.load()) break;
        (void)ring.try_write(chunk, first, stream_ns);  // room was checked: cannot fail
      }
      chunks_written_.fetch_add(1);
    }
  }
}

}  // namespace earshot::io
