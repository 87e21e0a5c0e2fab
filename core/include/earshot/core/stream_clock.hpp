#pragma once
// Capture timestamps jitter by a scheduling quantum, but the sample clock is steady:
// fitting time = a + b * frame_index over the recent periods removes the jitter and
// follows the slow drift between the sound card's clock and the system's. Any
// discontinuity (xrun, device re-opened) breaks the line: reset() and start again.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace earshot {

class StreamClock {
 public:
  // window: how many (index, time) observations the fit uses; max_drift: how far the
  // fitted rate may stray from the nominal one (relative), so a burst of bad stamps
  // (or a device without meaningful timestamps) cannot bend the line.
  explicit StreamClock(double nominal_rate_hz, std::size_t window = 256, double max_drift = 1e-3);

  // Adds the observation that frame `index` was captured at `time_ns`, and returns
  // the fitted time of that frame.
  std::int64_t observe(std::uint64_t index, std::int64_t time_ns);

  // Fitted time of a frame (from the last fit; the nominal rate before any).
  std::int64_t time_of(std::uint64_t index) const;

  void reset();
  std::size_t observations() const { return count_; }
  // Fitted nanoseconds per frame.
  double ns_per_frame() const { return slope_; }

 private:
  void fit();

  double nominal_ns_per_frame_;
  double max_drift_;
  std::vector<std::uint64_t> indices_;  // ring of the last `window` observations
  std::vector<std::int64_t> times_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  // The fitted line, relative to an origin observation (keeps the doubles small).
  std::uint64_t origin_index_ = 0;
  std::int64_t origin_time_ = 0;
  double offset_ = 0;  // fitted time at origin_index_, relative to origin_time_
  double slope_;
};

}  // namespace earshot
