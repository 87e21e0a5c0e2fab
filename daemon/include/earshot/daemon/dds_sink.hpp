#pragma once
// The worker's frames as DDS detections (and likelihood maps): a FrameSink over
// io::DdsPublisher, run on the publisher thread.

#include "earshot/daemon/worker.hpp"
#include "earshot/io/dds_topics.hpp"

namespace earshot::daemon {

class DdsSink final : public FrameSink {
 public:
  explicit DdsSink(io::DdsPublisher& dds) : dds_(dds) {}
  void publish(const FrameResult& frame, double time_s) override { dds_.publish(frame, time_s); }

 private:
  io::DdsPublisher& dds_;
};

}  // namespace earshot::daemon
