#include "earshot/io/capture_loop.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <thread>

namespace earshot::io {

namespace {

std::int64_t monotonic_now_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

std::string error_text(int error) { return std::strerror(error < 0 ? -error : error); }

}  // namespace

const char* to_string(CaptureState state) {
  switch (state) {
    case CaptureState::running: return "running";
    case CaptureState::recovering: return "recovering";
    case CaptureState::device_lost: return "device lost";
    case CaptureState::stopped: return "stopped";
  }
  return "?";
}

CaptureLoop::CaptureLoop(PcmDevice& device, const PcmSettings& settings, CaptureOptions options)
    : device_(device),
      options_(std::move(options)),
      clock_(settings.rate_hz),
      retry_delay_(options_.retry_first) {
  if (options_.chunk_frames == 0) throw std::invalid_argument("CaptureLoop: chunk of 0 frames");
  adopt(settings);
}

void CaptureLoop::adopt(const PcmSettings& settings) {
  settings_ = settings;
  raw_.resize(options_.chunk_frames * settings.channels * bytes_per_sample(settings.format));
  samples_.resize(options_.chunk_frames * settings.channels);
}

void CaptureLoop::event(const std::string& text) const {
  if (options_.on_event) options_.on_event(text);
}

void CaptureLoop::run(AudioRing& ring, const std::atomic<bool>& stop) {
  if (ring.channels() != settings_.channels) {
    throw std::invalid_argument("CaptureLoop: the ring's channel count differs from the device's");
  }
  while (!stop.load()) {
    if (!device_.is_open() && !reopen(stop)) continue;
    const long frames = device_.read(raw_.data(), options_.chunk_frames);
    if (stop.load()) break;
    if (frames < 0) {
      handle_error(static_cast<int>(frames));
    } else if (frames > 0) {
      take_chunk(ring, static_cast<std::size_t>(frames));
    }
  }
  set_state(CaptureState::stopped);
}

void CaptureLoop::handle_error(int error) {
  if (error == -EINTR || error == -EAGAIN) return;
  if (error == -EPIPE || error == -ESTRPIPE) {
    (error == -EPIPE ? stats_.xruns : stats_.suspends).fetch_add(1);
    discontinuity_ = true;  // samples were lost: the next chunk starts a new stretch
    set_state(CaptureState::recovering);
    if (const int err = device_.recover(error); err < 0) lose_device(err);
    return;
  }
  lose_device(error);  // -ENODEV, -EBADFD, -EIO, ...: close and re-open
}

void CaptureLoop::lose_device(int error) {
  stats_.device_losses.fetch_add(1);
  set_state(CaptureState::device_lost);
  discontinuity_ = true;
  device_.close();
  event("capture device '" + device_.name() + "' lost (" + error_text(error) + "); re-opening it");
  retry_delay_ = options_.retry_first;
}

bool CaptureLoop::reopen(const std::atomic<bool>& stop) {
  try {
    const PcmSettings settings = device_.open();
    if (settings.channels != settings_.channels) {
      device_.close();
      throw DeviceError("capture device '" + device_.name() + "' came back with " +
                        std::to_string(settings.channels) + " channels instead of " +
                        std::to_string(settings_.channels));
    }
    adopt(settings);
    set_state(CaptureState::running);
    event("capture device '" + device_.name() + "' is back (" + to_string(settings.format) + ")");
    retry_delay_ = options_.retry_first;
    return true;
  } catch (const DeviceError& e) {
    if (stats_.reopen_failures.fetch_add(1) == 0 || retry_delay_ >= options_.retry_max) {
      event(std::string(e.what()) + "; retrying in " + std::to_string(retry_delay_.count()) +
            " ms");
    }
    // Sleep in short slices so a stop request is honoured promptly.
    const auto until = std::chrono::steady_clock::now() + retry_delay_;
    while (!stop.load() && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(
          std::min<std::chrono::milliseconds>(retry_delay_, std::chrono::milliseconds(10)));
    }
    retry_delay_ = std::min(retry_delay_ * 2, options_.retry_max);
    return false;
  }
}

void CaptureLoop::take_chunk(AudioRing& ring, std::size_t frames) {
  // When was the chunk's first frame captured? The device stamps the moment `avail`
  // frames were waiting after our read; the chunk ends `avail` frames before that.
  std::int64_t stamp_ns = 0;
  std::size_t avail = 0;
  if (!device_.timestamp(stamp_ns, avail)) {
    stamp_ns = monotonic_now_ns();
    avail = 0;
  }
  const double ns_per_frame = 1e9 / settings_.rate_hz;
  const std::int64_t first_ns =
      stamp_ns - static_cast<std::int64_t>(static_cast<double>(avail + frames) * ns_per_frame);

  if (discontinuity_) {
    // Samples were lost: skip them in the stream index (at least one, so the worker
    // restarts its window), estimated from where the old time line says we should be.
    std::uint64_t lost = 1;
    if (clock_.observations() > 0) {
      const double gap = static_cast<double>(first_ns - clock_.time_of(next_frame_)) / ns_per_frame;
      if (gap > 1) lost = static_cast<std::uint64_t>(std::llround(gap));
    }
    stats_.lost_frames.fetch_add(lost);
    next_frame_ += lost;
    clock_.reset();
    discontinuity_ = false;
    set_state(CaptureState::running);
  }
  const std::int64_t time_ns = clock_.observe(next_frame_, first_ns);

  const std::size_t count = frames * settings_.channels;
  // Full scale is 1.0, as for audio files (memcpy: the device wrote bytes).
  if (settings_.format == SampleFormat::s16_le) {
    for (std::size_t k = 0; k < count; ++k) {
      std::int16_t value;
      std::memcpy(&value, raw_.data() + 2 * k, sizeof value);
      samples_[k] = static_cast<float>(value) * 0x1p-15f;
    }
  } else {
    for (std::size_t k = 0; k < count; ++k) {
      std::int32_t value;
      std::memcpy(&value, raw_.data() + 4 * k, sizeof value);
      samples_[k] = static_cast<float>(value) * 0x1p-31f;
    }
  }
  (void)ring.try_write(std::span<const float>(samples_.data(), count), next_frame_, time_ns);
  next_frame_ += frames;
  stats_.frames.fetch_add(frames);
  stats_.chunks.fetch_add(1);
}

}  // namespace earshot::io
