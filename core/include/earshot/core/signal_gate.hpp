#pragma once
// The gate in front of every localization method. A frame too quiet to hold a talker
// (digital silence, a muted input), or one whose microphones disagree in level by more
// than any sound reaching a head-sized array can make them (a dead or unplugged
// microphone), is not localized: it gives no detection, instead of the phantom speakers
// that networks and baselines alike make of such input. No allocation.

#include <cstddef>
#include <cstdint>
#include <span>

namespace earshot {

inline constexpr double kGateNeverDbfs = -200.0;

struct SignalGateOptions {
  // The frame's level, 20 log10 of its RMS over all channels and samples (full scale
  // is 1, so a full-scale sine is -3 dBFS), below which nobody is detected. -85 dBFS is
  // about two steps of a 16-bit converter; the simulator's quietest speech clips
  // (peaks at -50 dBFS) stay some 20 dB above it. kGateNeverDbfs or lower: never, not
  // even on digital silence.
  double min_level_dbfs = -85.0;
  // A channel whose RMS about its mean is this many dB below the loudest channel's is a
  // dead microphone (muted, unplugged, or stuck at a constant): nobody is detected. Microphones a
  // few centimetres apart differ by a few dB at most (directivity, distance). 0: never.
  double dead_channel_db = 40.0;
};

enum class GateVerdict : std::uint8_t { open, quiet, dead_channel };
const char* to_string(GateVerdict verdict);  // "open", "quiet", "dead channel"

struct GateResult {
  GateVerdict verdict = GateVerdict::open;
  double level_dbfs = 0;    // the frame's level (-inf for digital silence)
  std::size_t channel = 0;  // dead_channel: the quietest channel
};

// The verdict on one frame (interleaved, `channels` per sample).
GateResult gate_frame(std::span<const float> interleaved, std::size_t channels,
                      const SignalGateOptions& options);

}  // namespace earshot
