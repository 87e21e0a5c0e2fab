// The queue between the worker and the publisher thread: order kept, a full queue drops
// and counts (or waits, for a fast replay), and a failing sink is counted, not fatal.

#include "earshot/daemon/publish_queue.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

namespace earshot::daemon {
namespace {

class Recorder final : public FrameSink {
 public:
  void publish(const FrameResult& frame, double time_s) override {
    indices.push_back(frame.frame_index);
    times.push_back(time_s);
  }
  std::vector<std::uint64_t> indices;
  std::vector<double> times;
};

class Failing final : public FrameSink {
 public:
  void publish(const FrameResult&, double) override { throw std::runtime_error("sink down"); }
};

FrameResult frame(std::uint64_t index) {
  FrameResult f;
  f.frame_index = index;
  return f;
}

TEST(PublishQueue, EveryFrameReachesEverySinkInOrder) {
  PublishQueue queue(8, true);
  Recorder a, b;
  std::atomic<bool> stop{false};
  std::thread publisher([&] { queue.run({&a, &b}, stop); });
  for (std::uint64_t k = 0; k < 1000; ++k) queue.publish(frame(k), 0.5 * static_cast<double>(k));
  stop.store(true);
  queue.wake();
  publisher.join();
  ASSERT_EQ(a.indices.size(), 1000u);
  EXPECT_EQ(a.indices, b.indices);
  for (std::size_t k = 0; k < 1000; ++k) {
    EXPECT_EQ(a.indices[k], k);
    EXPECT_EQ(a.times[k], 0.5 * static_cast<double>(k));
  }
  EXPECT_EQ(queue.dropped(), 0u);
}

TEST(PublishQueue, AFullQueueDropsAndCountsWithoutWaiting) {
  PublishQueue queue(4, false);  // nobody reads yet
  for (std::uint64_t k = 0; k < 10; ++k) queue.publish(frame(k), 0);
  EXPECT_EQ(queue.dropped(), 6u);
  Recorder sink;
  std::atomic<bool> stop{true};  // drain what is there, then end
  queue.run({&sink}, stop);
  EXPECT_EQ(sink.indices, (std::vector<std::uint64_t>{0, 1, 2, 3}));
}

TEST(PublishQueue, AFailingSinkIsCountedAndTheOthersStillPublish) {
  PublishQueue queue(8, false);
  Failing bad;
  Recorder good;
  for (std::uint64_t k = 0; k < 3; ++k) queue.publish(frame(k), 0);
  std::atomic<bool> stop{true};
  queue.run({&bad, &good}, stop);
  EXPECT_EQ(queue.sink_errors(), 3u);
  EXPECT_EQ(good.indices.size(), 3u);
}

}  // namespace
}  // namespace earshot::daemon
