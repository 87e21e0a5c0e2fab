#include "earshot/daemon/audio_input.hpp"

#include <cstdio>
#include <ctime>

#include "earshot/io/alsa_pcm.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/capture_loop.hpp"

namespace earshot::daemon {

namespace {

class LiveCapture final : public AudioInput {
 public:
  LiveCapture(const io::AlsaPcmOptions& options, std::size_t chunk_frames)
      : pcm_(options),
        settings_(pcm_.open()),
        loop_(pcm_, settings_, capture_options(chunk_frames)),
        offset_ns_(monotonic_to_wall_clock_ns()) {}

  void run(io::AudioRing& ring, const std::atomic<bool>& stop) override { loop_.run(ring, stop); }
  bool live() const override { return true; }
  std::string description() const override {
    return "ALSA '" + pcm_.name() + "' (" + io::to_string(settings_.format) + ", period " +
           std::to_string(settings_.period_frames) + ", buffer " +
           std::to_string(settings_.buffer_frames) + " frames)";
  }
  std::string state() const override { return io::to_string(loop_.state()); }
  std::uint64_t xruns() const override {
    return loop_.stats().xruns.load() + loop_.stats().suspends.load();
  }
  std::uint64_t lost_frames() const override { return loop_.stats().lost_frames.load(); }
  std::int64_t wall_clock_offset_ns() const override { return offset_ns_; }

 private:
  static io::CaptureOptions capture_options(std::size_t chunk_frames) {
    io::CaptureOptions options;
    options.chunk_frames = chunk_frames;
    options.on_event = [](const std::string& text) {
      std::fprintf(stderr, "earshotd: %s\n", text.c_str());
    };
    return options;
  }

  io::AlsaPcm pcm_;
  io::PcmSettings settings_;
  io::CaptureLoop loop_;
  std::int64_t offset_ns_;
};

class FileReplay final : public AudioInput {
 public:
  FileReplay(std::string path, io::AudioFileReader file, std::size_t chunk_frames,
             io::ReplayPace pace, std::uint64_t repeats)
      : path_(std::move(path)),
        source_(std::move(file), chunk_frames, pace, repeats),
        offset_ns_(pace == io::ReplayPace::realtime ? monotonic_to_wall_clock_ns() : 0) {}

  void run(io::AudioRing& ring, const std::atomic<bool>& stop) override { source_.run(ring, stop); }
  bool live() const override { return false; }
  std::string description() const override {
    return "replay of '" + path_ + "'" +
           (source_.repeats() > 1 ? " x" + std::to_string(source_.repeats()) : std::string());
  }
  std::string state() const override { return "running"; }
  std::int64_t wall_clock_offset_ns() const override { return offset_ns_; }

 private:
  std::string path_;
  io::ReplaySource source_;
  std::int64_t offset_ns_;
};

std::int64_t to_ns(const timespec& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

std::int64_t monotonic_to_wall_clock_ns() {
  timespec wall{}, mono{};
  clock_gettime(CLOCK_REALTIME, &wall);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return to_ns(wall) - to_ns(mono);
}

std::unique_ptr<AudioInput> open_capture(const DaemonConfig& config, unsigned channels,
                                         unsigned rate_hz) {
  io::AlsaPcmOptions options;
  options.device = config.device;
  options.channels = channels;
  options.rate_hz = rate_hz;
  options.period_frames = static_cast<std::size_t>(config.period_frames);
  options.buffer_periods = static_cast<unsigned>(config.buffer_periods);
  options.format = config.sample_format;
  return std::make_unique<LiveCapture>(options, static_cast<std::size_t>(config.period_frames));
}

std::unique_ptr<AudioInput> open_replay(const std::string& path, unsigned channels,
                                        unsigned rate_hz, std::size_t min_frames,
                                        std::size_t chunk_frames, io::ReplayPace pace,
                                        std::uint64_t repeats) {
  io::AudioRequirements required;
  required.sample_rate_hz = static_cast<int>(rate_hz);
  required.channels = static_cast<int>(channels);
  required.min_frames = min_frames;
  return std::make_unique<FileReplay>(path, io::AudioFileReader(path, required), chunk_frames, pace,
                                      repeats);
}

}  // namespace earshot::daemon
