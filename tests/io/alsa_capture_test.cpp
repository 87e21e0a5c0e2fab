// Capture through a real ALSA PCM, with no sound card: a test-only configuration
// (HOME/.asoundrc in a temporary folder, read by alsa.conf's hooks) defines capture
// devices made of the `file` plugin reading a raw file (`infile`) over a `null` slave.
// They return the file bit-exact but unpaced (and repeat stale data at its end), so
// tests count frames; a FIFO fed on a timed schedule gives real-time pacing.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <thread>
#include <vector>

#include "earshot/io/alsa_pcm.hpp"
#include "earshot/io/audio_ring.hpp"
#include "earshot/io/capture_loop.hpp"
#include "support/test_support.hpp"

namespace earshot::io {
namespace {

constexpr unsigned kChannels = 4;
constexpr std::size_t kPeriod = 1024;

// One folder per test process, made HOME before ALSA first reads its configuration
// (it caches it for the process).
const std::filesystem::path& alsa_home() {
  static const std::filesystem::path home = [] {
    const auto dir =
        std::filesystem::temp_directory_path() / ("earshot-alsa-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::string config;
    for (const char* name : {"s16", "s32", "fifo"}) {
      config += std::string("pcm.earshot_") + name + " {\n  type file\n  slave.pcm \"null\"\n" +
                "  file \"/dev/null\"\n  infile \"" +
                (dir / (std::string(name) + ".raw")).string() + "\"\n  format \"raw\"\n}\n";
    }
    testing::write_text(dir / ".asoundrc", config);
    setenv("HOME", dir.c_str(), 1);
    std::atexit([] { std::filesystem::remove_all(alsa_home()); });
    return dir;
  }();
  return home;
}

template <typename T>
void write_raw(const std::filesystem::path& path, const std::vector<T>& samples) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(samples.data()),
            static_cast<std::streamsize>(samples.size() * sizeof(T)));
  ASSERT_TRUE(out.good()) << path;
}

AlsaPcmOptions options_for(const std::string& device, std::optional<SampleFormat> format) {
  AlsaPcmOptions options;
  options.device = device;
  options.channels = kChannels;
  options.period_frames = kPeriod;
  options.format = format;
  return options;
}

struct Captured {
  std::vector<ChunkStamp> stamps;
  std::vector<float> samples;
  std::chrono::steady_clock::time_point finished;  // when the last frame had been read
};

// Captures until `frames` frames were read, then returns the first `frames` from the ring.
// `unblock` makes a read blocked in the device return (a FIFO's writer closes it).
Captured capture(
    AlsaPcm& pcm, const PcmSettings& settings, std::size_t frames,
    const std::function<void()>& unblock = [] {}) {
  CaptureOptions options;
  options.chunk_frames = kPeriod;
  CaptureLoop loop(pcm, settings, options);
  AudioRing ring(kChannels, 2 * frames, kPeriod);
  std::atomic<bool> stop{false};
  std::thread thread([&] { loop.run(ring, stop); });
  while (loop.stats().frames.load() < frames)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  Captured out;
  out.finished = std::chrono::steady_clock::now();
  stop.store(true);
  unblock();
  thread.join();
  ChunkStamp stamp;
  std::vector<float> chunk(kPeriod * kChannels);
  while (out.samples.size() < frames * kChannels && ring.try_read(stamp, chunk)) {
    out.stamps.push_back(stamp);
    out.samples.insert(out.samples.end(), chunk.begin(), chunk.begin() + stamp.frames * kChannels);
  }
  EXPECT_EQ(loop.stats().xruns.load(), 0u);
  return out;
}

void expect_consecutive(const std::vector<ChunkStamp>& stamps) {
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    ASSERT_EQ(stamps[k].first_frame, k * kPeriod) << "chunk " << k;
    ASSERT_EQ(stamps[k].frames, kPeriod);
  }
}

TEST(AlsaCapture, S16FileThroughTheFilePluginArrivesBitExact) {
  const std::size_t frames = 100 * kPeriod;
  std::vector<std::int16_t> raw(frames * kChannels);
  auto rng = testing::seeded_rng(16);
  std::uniform_int_distribution<int> value(-32768, 32767);
  for (auto& s : raw) s = static_cast<std::int16_t>(value(rng));
  write_raw(alsa_home() / "s16.raw", raw);

  AlsaPcm pcm(options_for("earshot_s16", std::nullopt));
  const PcmSettings settings = pcm.open();
  EXPECT_EQ(settings.format, SampleFormat::s16_le);  // preferred when offered
  EXPECT_EQ(settings.channels, kChannels);
  EXPECT_EQ(settings.rate_hz, 48000u);
  const Captured captured = capture(pcm, settings, frames);
  ASSERT_EQ(captured.samples.size(), raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    ASSERT_EQ(captured.samples[k], static_cast<float>(raw[k]) / 32768.0f) << "sample " << k;
  }
  expect_consecutive(captured.stamps);
}

TEST(AlsaCapture, S32FileArrivesExactToTheFloatMantissa) {
  // 24 significant bits (as a 24-bit converter in a 32-bit container) convert exactly.
  const std::size_t frames = 40 * kPeriod;
  std::vector<std::int32_t> raw(frames * kChannels);
  auto rng = testing::seeded_rng(32);
  std::uniform_int_distribution<std::int32_t> value(-(1 << 23), (1 << 23) - 1);
  for (auto& s : raw) s = value(rng) * 256;
  write_raw(alsa_home() / "s32.raw", raw);

  AlsaPcm pcm(options_for("earshot_s32", SampleFormat::s32_le));
  const PcmSettings settings = pcm.open();
  EXPECT_EQ(settings.format, SampleFormat::s32_le);
  const Captured captured = capture(pcm, settings, frames);
  ASSERT_EQ(captured.samples.size(), raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    ASSERT_EQ(static_cast<double>(captured.samples[k]), static_cast<double>(raw[k]) / 2147483648.0)
        << "sample " << k;
  }
  expect_consecutive(captured.stamps);
}

TEST(AlsaCapture, AFifoFedInRealTimePacesTheCapture) {
  const std::filesystem::path fifo = alsa_home() / "fifo.raw";
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::size_t chunks = 24;  // 0.51 s
  std::vector<std::int16_t> raw(chunks * kPeriod * kChannels);
  auto rng = testing::seeded_rng(5);
  std::uniform_int_distribution<int> value(-32768, 32767);
  for (auto& s : raw) s = static_cast<std::int16_t>(value(rng));

  // The feeder writes one period per period of time, one period ahead: the plugin's
  // read of a FIFO returns what is there, so a reader must never find half a period.
  // Opening the FIFO blocks until ALSA opens it for reading (and ALSA's open blocks
  // until a writer exists).
  std::atomic<bool> done{false};
  std::atomic<std::int64_t> feeding_started_ns{0};
  std::thread feeder([&] {
    const int out = ::open(fifo.c_str(), O_WRONLY);
    if (out < 0) return;
    const auto start = std::chrono::steady_clock::now();
    feeding_started_ns.store(start.time_since_epoch().count());
    const std::size_t bytes = kPeriod * kChannels * sizeof(std::int16_t);
    for (std::size_t k = 0; k < chunks && !done.load(); ++k) {
      if (k >= 2) {
        // 64-bit arithmetic: on i386 size_t would overflow within a second.
        std::this_thread::sleep_until(start +
                                      std::chrono::microseconds(static_cast<std::int64_t>(k - 1) *
                                                                kPeriod * 1'000'000 / 48000));
      }
      const auto* data = reinterpret_cast<const char*>(raw.data() + k * kPeriod * kChannels);
      for (std::size_t written = 0; written < bytes;) {
        const ssize_t n = ::write(out, data + written, bytes - written);
        if (n <= 0) break;
        written += static_cast<std::size_t>(n);
      }
    }
    // Keep the FIFO open (a closed writer reads as end of file) until the test is done.
    while (!done.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ::close(out);
  });

  AlsaPcm pcm(options_for("earshot_fifo", SampleFormat::s16_le));
  const PcmSettings settings = pcm.open();
  const Captured captured = capture(pcm, settings, chunks * kPeriod, [&] { done.store(true); });
  feeder.join();

  ASSERT_EQ(captured.samples.size(), raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    ASSERT_EQ(captured.samples[k], static_cast<float>(raw[k]) / 32768.0f) << "sample " << k;
  }
  expect_consecutive(captured.stamps);
  // Paced by the feeder: the last chunk is written 22 periods after feeding started, so
  // it cannot have been read sooner; unpaced, the file plugin delivers this much in a
  // few milliseconds.
  const std::chrono::steady_clock::time_point fed_from{
      std::chrono::steady_clock::duration(feeding_started_ns.load())};
  EXPECT_GE(std::chrono::duration<double>(captured.finished - fed_from).count(),
            0.999 * 22 * kPeriod / 48000.0);
  for (std::size_t k = 1; k < captured.stamps.size(); ++k) {
    EXPECT_GT(captured.stamps[k].time_ns, captured.stamps[k - 1].time_ns) << "chunk " << k;
  }
}

TEST(AlsaCapture, AMissingDeviceIsRefusedByName) {
  (void)alsa_home();
  AlsaPcm pcm(options_for("earshot_no_such_device", std::nullopt));
  try {
    pcm.open();
    FAIL() << "opened a device that does not exist";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("'earshot_no_such_device'"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(pcm.is_open());
}

}  // namespace
}  // namespace earshot::io
