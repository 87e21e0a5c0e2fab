#pragma once
// The health of each microphone, measured on the input stream itself: a muted or dead
// channel, one stuck at a constant value (a DC-stuck converter), one that clips, and one
// that hears nothing the others hear (a broken capsule picking up only its own noise or
// hum), plus an input that is silent as a whole. Faults are for people to see (status
// topic, sd_notify, the log); the signal gate (signal_gate.hpp) is what keeps a frame
// from the method.
//
// The stream is measured in blocks (a quarter of a second by default). A fault begins
// once its condition has held for `onset_seconds` of blocks in a row and ends once it
// has been absent for `release_seconds`, so that a speech pause or one loud clap does
// not make faults flicker. While the whole input is silent, a channel cannot be judged
// against the others: its faults keep their state. No allocation after construction.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace earshot {

inline constexpr std::size_t kHealthMaxChannels = 64;
// Correlation is measured between every pair of channels up to this many; larger arrays
// get the other checks only (the pairs grow as the square of the channels).
inline constexpr std::size_t kHealthMaxCorrelatedChannels = 8;

struct ChannelHealthOptions {
  std::size_t channels = 4;
  int sample_rate_hz = 48000;
  double block_seconds = 0.25;
  // The largest delay between two microphones of the array, in samples (distance / c *
  // rate, rounded up): correlation is the best over lags up to this.
  std::size_t max_lag_frames = 16;
  // The input is silent when its level (RMS over every channel) is below this (the
  // gate's min_level_dbfs). kGateNeverDbfs or lower: never.
  double silent_level_dbfs = -85.0;
  // A channel whose level (its RMS about its mean) is this many dB below the loudest
  // channel's is dead, or stuck when its mean is at least `stuck_dc_dbfs` (the gate's
  // dead_channel_db). 0: never.
  double dead_channel_db = 40.0;
  double stuck_dc_dbfs = -60.0;
  // A channel clips when at least `clip_fraction` of its samples reach |x| >= clip_level
  // (full scale is 1). A 16-bit converter's extremes are -1 and 32767/32768.
  double clip_level = 0.99;
  double clip_fraction = 1e-3;
  // A channel is uncorrelated when its best normalized correlation with every other
  // channel is below `uncorrelated_below` while some pair of the others correlates
  // above `correlated_above` (so a silent room's independent self-noise is no fault).
  double uncorrelated_below = 0.3;
  double correlated_above = 0.6;
  double onset_seconds = 1.0;
  double release_seconds = 2.0;
};

// Bits of a channel's fault set.
enum ChannelFault : std::uint8_t {
  kChannelDead = 1,
  kChannelStuck = 2,
  kChannelClipping = 4,
  kChannelUncorrelated = 8,
};
inline constexpr std::uint8_t kChannelFaultBits[] = {kChannelDead, kChannelStuck, kChannelClipping,
                                                     kChannelUncorrelated};
const char* channel_fault_name(std::uint8_t fault);  // "dead", "stuck", "clipping", ...

// One channel over the last completed block.
struct ChannelMeasurement {
  float level_dbfs = 0;     // RMS about the mean (-inf: constant)
  float dc = 0;             // the mean
  float clip_fraction = 0;  // of the block's samples at or beyond clip_level
  float correlation = 0;    // best normalized correlation with another channel (-1: not measured)
};

class ChannelHealth {
 public:
  explicit ChannelHealth(const ChannelHealthOptions& options);

  // Takes interleaved frames whose first has stream index `first_frame`; a gap in the
  // stream restarts the block. True when at least one block was completed.
  bool observe(std::span<const float> interleaved, std::uint64_t first_frame);

  std::size_t channels() const { return options_.channels; }
  bool input_silent() const { return silent_.active; }
  std::uint8_t faults(std::size_t channel) const { return faults_[channel]; }
  bool any_fault() const;
  const ChannelMeasurement& measurement(std::size_t channel) const { return measured_[channel]; }
  float input_level_dbfs() const { return input_level_dbfs_; }  // over every channel
  float loudest_level_dbfs() const { return loudest_dbfs_; }    // the loudest channel's
  std::uint64_t blocks() const { return blocks_; }
  // The stream index just past the last completed block: the time of its verdicts.
  std::uint64_t block_end_frame() const { return block_end_frame_; }

 private:
  struct Hysteresis {  // one condition's debounced state
    bool active = false;
    std::uint32_t run = 0;  // blocks in a row against the current state
    bool update(bool condition, std::uint32_t onset, std::uint32_t release);
  };
  void finish_block();
  void measure_levels();
  void measure_correlations();
  std::uint8_t conditions(std::size_t channel, float loudest_dbfs) const;

  ChannelHealthOptions options_;
  std::size_t block_frames_;
  std::uint32_t onset_blocks_, release_blocks_;
  std::vector<float> block_;    // deinterleaved: channel c at [c * block_frames_, ...)
  std::vector<float> ab_, bb_;  // one pair's correlation sums, per lag
  std::size_t filled_ = 0;
  std::uint64_t next_frame_ = 0;
  bool started_ = false;
  std::uint64_t blocks_ = 0;
  std::uint64_t block_end_frame_ = 0;
  float input_level_dbfs_ = 0;
  float loudest_dbfs_ = 0;
  Hysteresis silent_;
  std::vector<ChannelMeasurement> measured_;
  std::vector<std::uint8_t> faults_;
  std::vector<Hysteresis> states_;  // channel c, fault bit b at [c * 4 + b]
  // The best correlation of channels i < j at [i * kHealthMaxCorrelatedChannels + j].
  std::array<float, kHealthMaxCorrelatedChannels * kHealthMaxCorrelatedChannels>
      pair_correlation_{};
};

// "ok", "input silent", or "channel 2 dead, channel 3 clipping" (channels 0-based, in
// the order of the array geometry).
std::string describe_health(bool input_silent, std::span<const std::uint8_t> channel_faults);

}  // namespace earshot
