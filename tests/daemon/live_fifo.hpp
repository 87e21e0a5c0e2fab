#pragma once
// A live ALSA capture device for the daemon's tests: ALSA's file plugin reading a FIFO
// (pcm "earshot_live" in a .asoundrc the test's HOME points to), fed by the test at the
// pace of real audio, so earshotd captures as it would from a microphone.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace earshot::testing {

// Float samples in [-1, 1] as S16, what the FIFO carries.
std::vector<std::int16_t> to_s16(const std::vector<float>& samples);

class LiveFifo {
 public:
  explicit LiveFifo(const TempDir& dir);  // writes dir/.asoundrc and makes dir/live.raw
  ~LiveFifo();
  LiveFifo(const LiveFifo&) = delete;
  LiveFifo& operator=(const LiveFifo&) = delete;

  static constexpr const char* kDevice = "earshot_live";
  // Waits until the capture has opened the FIFO (up to 30 s); false if it never did.
  bool open_for_writing();
  // Writes interleaved S16 audio, `period` frames at a time, paced at 48 kHz; false when a
  // write failed.
  bool feed(const std::vector<std::int16_t>& raw, std::size_t channels, std::size_t period);
  void close();  // the end of the stream

 private:
  std::filesystem::path fifo_;
  int fd_ = -1;
};

}  // namespace earshot::testing
