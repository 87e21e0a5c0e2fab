// The futex wake-ups of the rings: a sleeping reader wakes when what it asked for is
// there (not before, not never), a writer waiting for room wakes when the reader frees
// it, wake() ends both waits, and a wait with nothing coming times out. The two-thread
// tests sleep only through these waits, so a lost wake-up shows as a timeout.

#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>
#include <vector>

#include "earshot/io/audio_ring.hpp"
#include "earshot/io/wake_signal.hpp"

namespace earshot::io {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(WakeSignal, AMovedCounterEndsTheWaitAndAStillOneTimesOut) {
  WakeSignal signal;
  const std::uint32_t seen = signal.value();
  signal.notify();
  const auto start = Clock::now();
  signal.wait(seen, 5s);  // the counter moved before the wait: returns at once
  EXPECT_LT(Clock::now() - start, 1s);
  const auto before = Clock::now();
  signal.wait(signal.value(), 50ms);  // nothing comes: the timeout
  EXPECT_GE(Clock::now() - before, 45ms);
}

TEST(WakeSignal, ASleeperIsWokenByAnotherThread) {
  WakeSignal signal;
  std::atomic<bool> woken{false};
  const std::uint32_t seen = signal.value();
  std::thread sleeper([&] {
    signal.wait(seen, 30s);
    woken.store(true);
  });
  std::this_thread::sleep_for(20ms);
  signal.notify();
  sleeper.join();  // a lost wake-up would hold this for 30 s
  EXPECT_TRUE(woken.load());
}

TEST(AudioRing, AReaderSleepsUntilTheFramesItAskedForAreThere) {
  AudioRing ring(2, 4096, 256);
  const std::vector<float> chunk(256 * 2, 1.0f);
  std::atomic<bool> ready{false};
  std::thread reader([&] { ready.store(ring.wait_for_frames(1024, 30s)); });
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(ring.try_write(chunk, 256 * k, 0));
  std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(ready.load()) << "768 of the 1024 frames asked for must not wake the reader";
  ASSERT_TRUE(ring.try_write(chunk, 768, 0));
  reader.join();
  EXPECT_TRUE(ready.load());
}

void ignore_signal(int) {}

TEST(AudioRing, AWaitInterruptedBeforeItsFramesAreThereSleepsAgain) {
  // A signal makes the futex return early (EINTR), as a notify() meant for an earlier,
  // smaller request does; neither may end the wait before the frames are there.
  struct sigaction action {};
  action.sa_handler = ignore_signal;  // no SA_RESTART: the futex returns EINTR
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGUSR1, &action, &previous), 0);
  AudioRing ring(1, 4096, 256);
  std::atomic<bool> returned{false}, ready{false};
  std::thread reader([&] {
    ready.store(ring.wait_for_frames(512, 30s));
    returned.store(true);
  });
  const std::vector<float> chunk(256, 1.0f);
  ASSERT_TRUE(ring.try_write(chunk, 0, 0));
  for (int k = 0; k < 5; ++k) {
    std::this_thread::sleep_for(20ms);
    pthread_kill(reader.native_handle(), SIGUSR1);
  }
  std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(returned.load()) << "the wait ended with 256 of the 512 frames asked for";
  ASSERT_TRUE(ring.try_write(chunk, 256, 0));
  reader.join();
  EXPECT_TRUE(ready.load());
  sigaction(SIGUSR1, &previous, nullptr);
}

TEST(AudioRing, WaitsTimeOutAndWakeEndsThem) {
  AudioRing ring(1, 1024, 256);
  const auto start = Clock::now();
  EXPECT_FALSE(ring.wait_for_frames(1, 50ms));
  EXPECT_GE(Clock::now() - start, 45ms);
  std::thread reader([&] { EXPECT_FALSE(ring.wait_for_frames(1, 30s)); });
  std::this_thread::sleep_for(20ms);
  const auto woken = Clock::now();
  ring.wake();
  reader.join();
  EXPECT_LT(Clock::now() - woken, 10s);
  // A full ring: the writer waits for room, the reader's take wakes it.
  const std::vector<float> chunk(256, 0.0f);
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(ring.try_write(chunk, 256 * k, 0));
  EXPECT_FALSE(ring.wait_for_space(256, 20ms));
  std::thread writer([&] { EXPECT_TRUE(ring.wait_for_space(256, 30s)); });
  std::this_thread::sleep_for(20ms);
  ChunkStamp stamp;
  std::vector<float> out(256);
  ASSERT_TRUE(ring.try_read(stamp, out));
  writer.join();
}

TEST(AudioRing, TwoThreadsThatOnlySleepOnTheRingPassEveryFrameInOrder) {
  // The writer waits for room, the reader for a whole "hop" of 1000 frames: neither polls.
  constexpr std::size_t kChunk = 100, kChunks = 20000, kHop = 1000;
  AudioRing ring(1, 2048, kChunk);
  std::thread writer([&] {
    std::vector<float> chunk(kChunk);
    for (std::size_t c = 0; c < kChunks; ++c) {
      for (std::size_t n = 0; n < kChunk; ++n)
        chunk[n] = static_cast<float>((c * kChunk + n) % 65536);
      while (!ring.wait_for_space(kChunk, 30s)) {
      }
      ASSERT_TRUE(ring.try_write(chunk, c * kChunk, 0));
    }
  });
  std::vector<float> out(kChunk);
  std::size_t next = 0;
  const auto deadline = Clock::now() + 60s;
  while (next < kChunks * kChunk && Clock::now() < deadline) {
    const std::size_t missing = std::min(kHop, kChunks * kChunk - next);
    if (ring.frames_available() < missing) (void)ring.wait_for_frames(missing, 30s);
    ChunkStamp stamp;
    while (ring.try_read(stamp, out)) {
      ASSERT_EQ(stamp.first_frame, next);
      for (std::size_t n = 0; n < stamp.frames; ++n) {
        ASSERT_EQ(out[n], static_cast<float>((next + n) % 65536));
      }
      next += stamp.frames;
    }
  }
  writer.join();
  EXPECT_EQ(next, kChunks * kChunk);
  EXPECT_EQ(ring.dropped_chunks(), 0u);
}

}  // namespace
}  // namespace earshot::io
