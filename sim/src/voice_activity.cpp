#include "earshot/sim/voice_activity.hpp"

#include <algorithm>
#include <cmath>

#include "earshot/core/framing.hpp"

namespace earshot::sim {

std::vector<Interval> voice_activity(std::span<const float> signal, double fs,
                                     const VadOptions& options) {
  const auto frame = std::max<std::size_t>(1, static_cast<std::size_t>(options.frame_s * fs));
  const std::size_t frames = signal.size() / frame;
  std::vector<double> energy(frames, 0.0);
  double loudest = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t t = 0; t < frame; ++t) {
      const double v = signal[f * frame + t];
      energy[f] += v * v;
    }
    loudest = std::max(loudest, energy[f]);
  }
  std::vector<Interval> out;
  if (loudest <= 0) return out;
  const double threshold = loudest * std::pow(10.0, options.threshold_db / 10.0);
  const auto hangover = static_cast<std::size_t>(options.hangover_s / options.frame_s);
  for (std::size_t f = 0; f < frames; ++f) {
    if (energy[f] < threshold) continue;
    const std::size_t start = f * frame, end = (f + 1) * frame;
    if (!out.empty() && start <= out.back().end + hangover * frame) {
      out.back().end = end;  // bridge a short gap
    } else {
      out.push_back({start, end});
    }
  }
  const auto min_samples = static_cast<std::size_t>(options.min_duration_s * fs);
  std::erase_if(out, [&](const Interval& i) { return i.end - i.start < min_samples; });
  return out;
}

std::vector<FrameTruthRow> frame_truth(const std::vector<SourceActivity>& sources,
                                       std::size_t clip_samples, const FeatureConfig& framing) {
  std::vector<FrameTruthRow> rows;
  const std::size_t frames = frame_count(clip_samples, framing);
  for (std::size_t k = 0; k < frames; ++k) {
    const std::size_t begin = frame_start(k, framing), end = begin + framing.window;
    FrameTruthRow row{k, {}, {}};
    for (const SourceActivity& s : sources) {
      std::size_t covered = 0;
      for (const Interval& i : s.active) {
        const std::size_t a = std::max(begin, i.start), b = std::min(end, i.end);
        if (b > a) covered += b - a;
      }
      if (2 * covered >= framing.window) {
        const std::vector<double>& moving = s.azimuth_per_frame_deg;
        row.azimuths_deg.push_back(moving.empty() ? s.azimuth_deg
                                                  : moving[std::min(k, moving.size() - 1)]);
        row.speaker_ids.push_back(s.id);
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace earshot::sim
