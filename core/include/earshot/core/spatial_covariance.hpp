#pragma once
// Spatial covariance matrices of one frame for the classical baselines (the paper's
// section on baselines): the 8192-sample frame is cut into 7 blocks of 2048 samples
// with 50 % overlap, each windowed (periodic Hamming, as the features) and
// transformed; per frequency bin
// in 100-8000 Hz, R(f) = mean over blocks of x(f) x(f)^H.

#include <complex>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace earshot {

struct CovarianceConfig {
  int sample_rate_hz = 48000;
  std::size_t frame = 8192;
  std::size_t block = 2048;
  std::size_t block_hop = 1024;
  double min_hz = 100.0;
  double max_hz = 8000.0;

  std::size_t first_bin() const;  // first FFT bin at or above min_hz
  std::size_t last_bin() const;   // last FFT bin at or below max_hz
  std::size_t bin_count() const { return last_bin() - first_bin() + 1; }
  double bin_hz(std::size_t bin) const;
  void validate() const;  // throws std::invalid_argument naming the field
};

using CovarianceMatrix = Eigen::MatrixXcf;

class SpatialCovarianceEstimator {
 public:
  SpatialCovarianceEstimator(const CovarianceConfig& config, std::size_t channels);
  ~SpatialCovarianceEstimator();
  SpatialCovarianceEstimator(SpatialCovarianceEstimator&&) noexcept;
  SpatialCovarianceEstimator& operator=(SpatialCovarianceEstimator&&) noexcept;

  const CovarianceConfig& config() const;
  std::size_t channels() const;

  // `interleaved` holds one frame (config.frame * channels samples). Fills one matrix
  // per bin of [first_bin, last_bin]; no allocation after the first call.
  void estimate(std::span<const float> interleaved, std::vector<CovarianceMatrix>& out);

  // The average over every block of a whole recording (any number of samples >= one
  // block), e.g. a noise-only recording for GEVD-MUSIC. Throws if it is too short.
  void estimate_long_term(std::span<const float> interleaved, std::vector<CovarianceMatrix>& out);

 private:
  void accumulate_block(const float* interleaved_block, std::vector<CovarianceMatrix>& out);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace earshot
