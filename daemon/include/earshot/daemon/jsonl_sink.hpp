#pragma once
// Detections as JSON lines, one object per frame, flushed at once (for scripts):
//   {"frame_index": 12, "time": 1.100646, "sources": [{"azimuth_deg": 38.0, "likelihood": 0.93}]}
// Sources best first; an empty list for frames with no source.

#include <cstdio>

#include "earshot/daemon/worker.hpp"

namespace earshot::daemon {

class JsonlSink final : public FrameSink {
 public:
  explicit JsonlSink(std::FILE* out) : out_(out) {}
  void publish(const FrameResult& frame, double time_s) override;

 private:
  std::FILE* out_;
};

}  // namespace earshot::daemon
