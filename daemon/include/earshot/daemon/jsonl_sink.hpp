#pragma once
// Detections as JSON lines, one object per frame, flushed at once (for scripts):
//   {"frame_index": 12, "time": 1.100646, "sources": [{"azimuth_deg": 38.0, "likelihood": 0.93}]}
// Sources best first; an empty list for frames with no source.
//
// Every line's write is checked. After the first failure (a closed pipe, a full disk) the
// sink writes nothing more and says why through failure(): the daemon decides what that
// means (a replay stops, the live service goes on with DDS).

#include <atomic>
#include <cstdio>
#include <string>

#include "earshot/daemon/worker.hpp"

namespace earshot::daemon {

class JsonlSink final : public FrameSink {
 public:
  explicit JsonlSink(std::FILE* out) : out_(out) {}
  void publish(const FrameResult& frame, double time_s) override;

  bool failed() const { return failed_.load(std::memory_order_acquire); }
  // "Broken pipe", "No space left on device"; empty until failed().
  std::string failure() const { return failed() ? failure_ : std::string(); }
  std::uint64_t lines_written() const { return lines_.load(); }

 private:
  std::FILE* out_;
  std::string failure_;  // written once, before failed_ is set
  std::atomic<bool> failed_{false};
  std::atomic<std::uint64_t> lines_{0};
};

}  // namespace earshot::daemon
