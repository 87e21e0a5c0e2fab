#include "earshot/io/replay_source.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

namespace earshot::io {

ReplaySource::ReplaySource(AudioFileReader file, std::size_t chunk_frames, ReplayPace pace)
    : file_(std::move(file)), chunk_frames_(chunk_frames), pace_(pace) {
  if (chunk_frames_ == 0) throw std::invalid_argument("ReplaySource: chunk of 0 frames");
  chunk_.resize(chunk_frames_ * static_cast<std::size_t>(file_.channels()));
}

void ReplaySource::run(AudioRing& ring, const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto channels = static_cast<std::size_t>(file_.channels());
  const double fs = file_.sample_rate_hz();
  while (file_.position() < file_.frames() && !stop.load()) {
    const std::size_t first = file_.position();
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

}  // namespace earshot::io
