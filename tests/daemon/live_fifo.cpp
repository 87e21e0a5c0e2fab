#include "daemon/live_fifo.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace earshot::testing {

std::vector<std::int16_t> to_s16(const std::vector<float>& samples) {
  std::vector<std::int16_t> raw(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    raw[k] = static_cast<std::int16_t>(std::lround(std::clamp(samples[k], -1.0f, 1.0f) * 32767.0f));
  }
  return raw;
}

LiveFifo::LiveFifo(const TempDir& dir) : fifo_(dir / "live.raw") {
  if (::mkfifo(fifo_.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + fifo_.string());
  write_text(dir / ".asoundrc", std::string("pcm.") + kDevice +
                                    " {\n  type file\n  slave.pcm \"null\"\n"
                                    "  file \"/dev/null\"\n  infile \"" +
                                    fifo_.string() + "\"\n  format \"raw\"\n}\n");
}

LiveFifo::~LiveFifo() { close(); }

bool LiveFifo::open_for_writing() {
  // ENXIO until the reader (earshotd's capture) has opened it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (fd_ < 0 && std::chrono::steady_clock::now() < deadline) {
    fd_ = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd_ < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (fd_ >= 0) ::fcntl(fd_, F_SETFL, 0);  // blocking writes from here
  return fd_ >= 0;
}

bool LiveFifo::feed(const std::vector<std::int16_t>& raw, std::size_t channels,
                    std::size_t period) {
  const std::size_t chunks = raw.size() / (period * channels);
  const std::size_t bytes = period * channels * sizeof(std::int16_t);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < chunks; ++k) {
    if (k >= 2) {
      // 64-bit arithmetic: on i386 size_t would overflow within a second.
      std::this_thread::sleep_until(
          start +
          std::chrono::microseconds(static_cast<std::int64_t>(k - 1) * period * 1'000'000 / 48000));
    }
    const auto* data = reinterpret_cast<const char*>(raw.data() + k * period * channels);
    if (::write(fd_, data, bytes) != static_cast<ssize_t>(bytes)) return false;
  }
  return true;
}

void LiveFifo::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace earshot::testing
