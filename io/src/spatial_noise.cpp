#include "earshot/io/spatial_noise.hpp"

#include "earshot/io/audio_file.hpp"

namespace earshot::io {

std::vector<CovarianceMatrix> noise_covariance_of_recording(const std::filesystem::path& path,
                                                            const ArrayGeometry& array,
                                                            const CovarianceConfig& covariance) {
  AudioRequirements required;
  required.sample_rate_hz = covariance.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = covariance.block;
  const AudioClip noise = read_audio_file(path, required);
  SpatialCovarianceEstimator estimator(covariance, array.size());
  std::vector<CovarianceMatrix> result;
  estimator.estimate_long_term(noise.interleaved, result);
  return result;
}

}  // namespace earshot::io
