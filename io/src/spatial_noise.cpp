#include "earshot/io/spatial_noise.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "earshot/core/signal_gate.hpp"
#include "earshot/io/audio_file.hpp"

namespace earshot::io {

namespace {

std::string format_dbfs(double level) {
  if (!std::isfinite(level)) return "-inf dBFS";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f dBFS", level);
  return text;
}

}  // namespace

std::vector<CovarianceMatrix> noise_covariance_of_recording(const std::filesystem::path& path,
                                                            const ArrayGeometry& array,
                                                            const CovarianceConfig& covariance) {
  AudioRequirements required;
  required.sample_rate_hz = covariance.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = covariance.block;
  const AudioClip noise = read_audio_file(path, required);
  // A silent or muted recording gives no noise model: its covariance is zero (regularized
  // to the identity), and GEVD-MUSIC would silently be SEVD-MUSIC. The signal gate's own
  // tests, over the whole recording, say so with the numbers.
  const GateResult gate = gate_frame(noise.interleaved, array.size(), SignalGateOptions{});
  if (gate.verdict == GateVerdict::quiet) {
    throw FileError(quoted(path) + ": a noise recording at " + format_dbfs(gate.level_dbfs) +
                    " (below " + format_dbfs(SignalGateOptions{}.min_level_dbfs) +
                    "): digital silence or a muted input, no noise model; record the "
                    "robot's own noise with its microphones live");
  }
  if (gate.verdict == GateVerdict::dead_channel) {
    throw FileError(quoted(path) + ": channel " + std::to_string(gate.channel) +
                    " of the noise recording is dead (" +
                    std::to_string(static_cast<int>(SignalGateOptions{}.dead_channel_db)) +
                    " dB or more below the loudest)");
  }
  SpatialCovarianceEstimator estimator(covariance, array.size());
  std::vector<CovarianceMatrix> result;
  estimator.estimate_long_term(noise.interleaved, result);
  return result;
}

}  // namespace earshot::io
