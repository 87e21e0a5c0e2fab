#include "earshot/core/signal_gate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace earshot {

const char* to_string(GateVerdict verdict) {
  switch (verdict) {
    case GateVerdict::open: return "open";
    case GateVerdict::quiet: return "quiet";
    case GateVerdict::dead_channel: return "dead channel";
  }
  return "?";
}

GateResult gate_frame(std::span<const float> interleaved, std::size_t channels,
                      const SignalGateOptions& options) {
  constexpr std::size_t kMaxChannels = 64;
  if (channels == 0 || channels > kMaxChannels || interleaved.size() % channels != 0 ||
      interleaved.empty()) {
    throw std::invalid_argument("signal gate: a frame of " + std::to_string(interleaved.size()) +
                                " samples is not whole samples of 1-64 channels");
  }
  std::array<double, kMaxChannels> energy{}, sum{};
  for (std::size_t k = 0; k < interleaved.size(); k += channels) {
    for (std::size_t c = 0; c < channels; ++c) {
      const double v = interleaved[k + c];
      energy[c] += v * v;
      sum[c] += v;
    }
  }
  // The level counts everything; the dead-channel test only what varies: a channel stuck
  // at a constant (a DC-stuck converter) carries no sound either.
  const double per_channel = static_cast<double>(interleaved.size() / channels);
  double total = 0, loudest = 0, quietest = std::numeric_limits<double>::infinity();
  GateResult result;
  for (std::size_t c = 0; c < channels; ++c) {
    total += energy[c];
    const double varying = std::max(0.0, energy[c] - sum[c] * sum[c] / per_channel);
    loudest = std::max(loudest, varying);
    if (varying < quietest) {
      quietest = varying;
      result.channel = c;
    }
  }
  const double samples = static_cast<double>(interleaved.size());
  result.level_dbfs =
      total > 0 ? 10.0 * std::log10(total / samples) : -std::numeric_limits<double>::infinity();
  if (options.min_level_dbfs > kGateNeverDbfs && result.level_dbfs < options.min_level_dbfs) {
    result.verdict = GateVerdict::quiet;
  } else if (options.dead_channel_db > 0 &&
             quietest * std::pow(10.0, options.dead_channel_db / 10.0) < loudest) {
    result.verdict = GateVerdict::dead_channel;
  }
  if (result.verdict != GateVerdict::dead_channel) result.channel = 0;
  return result;
}

}  // namespace earshot
