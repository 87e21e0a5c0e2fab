// The capture loop driven by a device that injects what ALSA's test plugins cannot:
// overruns, suspends and a device that disappears and comes back. The device stamps
// exactly, and every sample encodes the device position of its frame, so the test
// checks that the stream index the loop gives each chunk is that position: lost
// samples are skipped, never renumbered.

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <deque>
#include <thread>
#include <vector>

#include "earshot/io/audio_ring.hpp"
#include "earshot/io/capture_loop.hpp"

namespace earshot::io {
namespace {

constexpr unsigned kRate = 48000;
constexpr unsigned kChannels = 4;
constexpr std::size_t kChunk = 256;
constexpr std::int64_t kStart = 7'000'000'000;  // device clock at position 0

// Sample value of channel c at device position p (S16, distinct within 8192 frames).
std::int16_t sample_at(std::uint64_t p, unsigned c) {
  return static_cast<std::int16_t>(static_cast<int>((p * kChannels + c) % 32768) - 16384);
}

// One scripted read outcome: a negative errno, or 0 for a normal read. `skip` frames of
// device time pass before the outcome (what an overrun or an outage loses).
struct Fault {
  int error = 0;
  std::uint64_t skip = 0;
};

class ScriptedPcm final : public PcmDevice {
 public:
  std::deque<Fault> script;                     // consumed one per read; empty: normal reads
  int failing_opens = 0;                        // after a loss, open() fails this many times
  std::uint64_t frames_per_failed_open = 4800;  // device time passing per failed open
  std::atomic<int> opens{0};                    // read by the test while the loop runs
  int recovers = 0;
  bool recover_fails = false;
  std::atomic<std::uint64_t> reads{0};

  PcmSettings open() override {
    ++opens;
    if (failing_opens > 0) {
      --failing_opens;
      position_ += frames_per_failed_open;
      throw DeviceError("ALSA capture device 'scripted': cannot open it (No such device)");
    }
    open_ = true;
    return settings();
  }
  static PcmSettings settings() {
    PcmSettings s;
    s.rate_hz = kRate;
    s.channels = kChannels;
    s.period_frames = kChunk;
    s.format = SampleFormat::s16_le;
    return s;
  }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  long read(void* buffer, std::size_t frames) override {
    reads.fetch_add(1);
    if (!script.empty()) {
      const Fault fault = script.front();
      script.pop_front();
      position_ += fault.skip;
      if (fault.error != 0) return fault.error;
    }
    std::vector<std::int16_t> samples(frames * kChannels);
    for (std::size_t f = 0; f < frames; ++f) {
      for (unsigned c = 0; c < kChannels; ++c)
        samples[f * kChannels + c] = sample_at(position_ + f, c);
    }
    std::memcpy(buffer, samples.data(), samples.size() * sizeof(std::int16_t));
    position_ += frames;
    return static_cast<long>(frames);
  }
  int recover(int) override {
    ++recovers;
    return recover_fails ? -ENODEV : 0;
  }
  bool timestamp(std::int64_t& time_ns, std::size_t& avail) override {
    // Exact: "now" is when the frame at position_ arrives, with nothing waiting.
    time_ns = kStart + static_cast<std::int64_t>(static_cast<double>(position_) * 1e9 / kRate);
    avail = 0;
    return true;
  }
  std::string name() const override { return "scripted"; }

 private:
  bool open_ = true;
  std::uint64_t position_ = 0;
};

struct Captured {
  std::vector<ChunkStamp> stamps;
  std::vector<float> samples;
};

// Runs the loop until the device has served `reads` reads, then drains the ring.
Captured capture(ScriptedPcm& device, std::uint64_t reads, CaptureLoop& loop) {
  AudioRing ring(kChannels, 1 << 16, kChunk);
  std::atomic<bool> stop{false};
  std::thread thread([&] { loop.run(ring, stop); });
  while (device.reads.load() < reads) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  stop.store(true);
  thread.join();
  Captured out;
  ChunkStamp stamp;
  std::vector<float> chunk(kChunk * kChannels);
  while (ring.try_read(stamp, chunk)) {
    out.stamps.push_back(stamp);
    out.samples.insert(out.samples.end(), chunk.begin(), chunk.begin() + stamp.frames * kChannels);
  }
  return out;
}

CaptureOptions fast_retries() {
  CaptureOptions options;
  options.chunk_frames = kChunk;
  options.retry_first = std::chrono::milliseconds(1);
  options.retry_max = std::chrono::milliseconds(4);
  return options;
}

// Every chunk's samples are those of the device positions its stamp names, and its
// time is the device's time of its first frame.
void expect_chunks_at_their_device_positions(const Captured& captured) {
  std::size_t offset = 0;
  for (const ChunkStamp& stamp : captured.stamps) {
    for (std::size_t f = 0; f < stamp.frames; ++f) {
      for (unsigned c = 0; c < kChannels; ++c) {
        ASSERT_EQ(captured.samples[offset + f * kChannels + c],
                  static_cast<float>(sample_at(stamp.first_frame + f, c)) / 32768.0f)
            << "chunk at " << stamp.first_frame << ", frame " << f << ", channel " << c;
      }
    }
    const double expected_ns =
        static_cast<double>(kStart) + static_cast<double>(stamp.first_frame) * 1e9 / kRate;
    EXPECT_NEAR(static_cast<double>(stamp.time_ns), expected_ns, 1e3) << stamp.first_frame;
    offset += stamp.frames * kChannels;
  }
}

TEST(CaptureLoop, ContiguousChunksWithoutFaults) {
  ScriptedPcm device;
  CaptureLoop loop(device, ScriptedPcm::settings(), fast_retries());
  const Captured captured = capture(device, 50, loop);
  ASSERT_GE(captured.stamps.size(), 49u);
  for (std::size_t k = 0; k < captured.stamps.size(); ++k) {
    EXPECT_EQ(captured.stamps[k].first_frame, k * kChunk);
  }
  expect_chunks_at_their_device_positions(captured);
  EXPECT_EQ(loop.stats().xruns.load(), 0u);
  EXPECT_EQ(loop.stats().lost_frames.load(), 0u);
  EXPECT_EQ(loop.state(), CaptureState::stopped);
}

TEST(CaptureLoop, AnOverrunIsRecoveredCountedAndItsLostFramesSkipped) {
  ScriptedPcm device;
  for (int k = 0; k < 10; ++k) device.script.push_back({});
  device.script.push_back({-EPIPE, 3000});  // 3000 frames overwritten in the device
  CaptureLoop loop(device, ScriptedPcm::settings(), fast_retries());
  const Captured captured = capture(device, 40, loop);
  EXPECT_EQ(loop.stats().xruns.load(), 1u);
  EXPECT_EQ(device.recovers, 1);
  EXPECT_EQ(loop.stats().lost_frames.load(), 3000u);
  ASSERT_GT(captured.stamps.size(), 11u);
  EXPECT_EQ(captured.stamps[9].first_frame, 9 * kChunk);
  EXPECT_EQ(captured.stamps[10].first_frame, 10 * kChunk + 3000);  // the gap the worker sees
  EXPECT_EQ(captured.stamps[11].first_frame, 11 * kChunk + 3000);
  expect_chunks_at_their_device_positions(captured);
}

TEST(CaptureLoop, ASuspendIsRecoveredAndCountedApartFromOverruns) {
  ScriptedPcm device;
  device.script = {{}, {}, {-ESTRPIPE, 48000}, {}, {-EPIPE, 100}};
  CaptureLoop loop(device, ScriptedPcm::settings(), fast_retries());
  const Captured captured = capture(device, 20, loop);
  EXPECT_EQ(loop.stats().suspends.load(), 1u);
  EXPECT_EQ(loop.stats().xruns.load(), 1u);
  EXPECT_EQ(loop.stats().lost_frames.load(), 48100u);
  expect_chunks_at_their_device_positions(captured);
}

TEST(CaptureLoop, ADeviceThatDisappearsIsReopenedWithBackOff) {
  ScriptedPcm device;
  device.script = {{}, {}, {}, {-ENODEV, 0}};
  device.failing_opens = 3;  // 3 x 4800 frames of outage
  std::vector<std::string> events;
  CaptureOptions options = fast_retries();
  options.on_event = [&](const std::string& text) { events.push_back(text); };
  CaptureLoop loop(device, ScriptedPcm::settings(), options);
  const Captured captured = capture(device, 30, loop);
  EXPECT_EQ(loop.stats().device_losses.load(), 1u);
  EXPECT_EQ(loop.stats().reopen_failures.load(), 3u);
  EXPECT_EQ(device.opens, 4);
  EXPECT_EQ(loop.stats().lost_frames.load(), 3u * 4800u);
  ASSERT_GT(captured.stamps.size(), 4u);
  EXPECT_EQ(captured.stamps[3].first_frame, 3 * kChunk + 3 * 4800);
  expect_chunks_at_their_device_positions(captured);
  ASSERT_GE(events.size(), 3u);
  EXPECT_NE(events.front().find("'scripted' lost"), std::string::npos) << events.front();
  EXPECT_NE(events.back().find("'scripted' is back"), std::string::npos) << events.back();
}

TEST(CaptureLoop, AFailedRecoveryIsTreatedAsALostDevice) {
  ScriptedPcm device;
  device.recover_fails = true;
  device.script = {{}, {-EPIPE, 500}};
  CaptureLoop loop(device, ScriptedPcm::settings(), fast_retries());
  const Captured captured = capture(device, 10, loop);
  EXPECT_EQ(loop.stats().xruns.load(), 1u);
  EXPECT_EQ(loop.stats().device_losses.load(), 1u);
  EXPECT_EQ(device.opens, 1);  // re-opened once (the first open was before the loop)
  EXPECT_EQ(loop.stats().lost_frames.load(), 500u);
  expect_chunks_at_their_device_positions(captured);
}

TEST(CaptureLoop, AStopRequestEndsTheBackOffPromptly) {
  ScriptedPcm device;
  device.script = {{-ENODEV, 0}};
  device.failing_opens = 1'000'000;
  CaptureOptions options = fast_retries();
  options.retry_first = options.retry_max = std::chrono::milliseconds(60'000);
  CaptureLoop loop(device, ScriptedPcm::settings(), options);
  AudioRing ring(kChannels, 1 << 14, kChunk);
  std::atomic<bool> stop{false};
  std::thread thread([&] { loop.run(ring, stop); });
  while (loop.state() != CaptureState::device_lost || device.opens < 1) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  stop.store(true);
  thread.join();  // would take a minute if the back-off ignored stop
  EXPECT_EQ(loop.state(), CaptureState::stopped);
}

TEST(CaptureLoop, AFullRingDropsAndCountsWithoutBlockingTheDevice) {
  ScriptedPcm device;
  CaptureLoop loop(device, ScriptedPcm::settings(), fast_retries());
  AudioRing ring(kChannels, 4 * kChunk, kChunk);  // room for 4 chunks; nobody reads
  std::atomic<bool> stop{false};
  std::thread thread([&] { loop.run(ring, stop); });
  while (device.reads.load() < 20) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  stop.store(true);
  thread.join();
  EXPECT_GE(ring.dropped_chunks(), 15u);
  EXPECT_EQ(ring.frames_available(), 4 * kChunk);
  EXPECT_GE(loop.stats().chunks.load(), 19u);
}

}  // namespace
}  // namespace earshot::io
