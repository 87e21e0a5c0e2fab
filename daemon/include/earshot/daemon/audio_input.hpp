#pragma once
// Where earshotd's audio comes from: live ALSA capture, or an audio file replayed into
// the same ring. The daemon's source thread runs one of these; the worker cannot tell
// them apart.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "earshot/daemon/config.hpp"
#include "earshot/io/audio_ring.hpp"
#include "earshot/io/replay_source.hpp"

namespace earshot::daemon {

class AudioInput {
 public:
  virtual ~AudioInput() = default;
  // Fills the ring until `stop` (or, for a replay, the end of the file). Throws when the
  // input fails for good (a replayed file found corrupt).
  virtual void run(io::AudioRing& ring, const std::atomic<bool>& stop) = 0;
  virtual bool live() const = 0;
  // For the start-up line: the device and its negotiated format, or the file.
  virtual std::string description() const = 0;
  // For STATUS= and the status topic: "running", "recovering", "device lost".
  virtual std::string state() const = 0;
  virtual std::uint64_t xruns() const { return 0; }
  virtual std::uint64_t lost_frames() const { return 0; }
  // Added to the ring's time stamps to give wall-clock (CLOCK_REALTIME) time; 0 for a
  // fast replay, whose stamps are the file's own time.
  virtual std::int64_t wall_clock_offset_ns() const = 0;
};

// Opens the configured ALSA device now (throws io::DeviceError naming it), so that a
// missing device stops start-up before anything else runs.
std::unique_ptr<AudioInput> open_capture(const DaemonConfig& config, unsigned channels,
                                         unsigned rate_hz);

// Opens the file and checks its header now (throws io::FileError naming it); it is read
// a chunk at a time while it plays, and run() throws io::FileError if it turns out corrupt.
std::unique_ptr<AudioInput> open_replay(const std::string& path, unsigned channels,
                                        unsigned rate_hz, std::size_t min_frames,
                                        std::size_t chunk_frames, io::ReplayPace pace,
                                        std::uint64_t repeats = 1);

// CLOCK_REALTIME minus CLOCK_MONOTONIC, now.
std::int64_t monotonic_to_wall_clock_ns();

}  // namespace earshot::daemon
