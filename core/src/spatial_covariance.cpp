#include "earshot/core/spatial_covariance.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "earshot/core/stft.hpp"

namespace earshot {

std::size_t CovarianceConfig::first_bin() const {
  return static_cast<std::size_t>(std::ceil(min_hz * static_cast<double>(block) / sample_rate_hz));
}

std::size_t CovarianceConfig::last_bin() const {
  return static_cast<std::size_t>(std::floor(max_hz * static_cast<double>(block) / sample_rate_hz));
}

double CovarianceConfig::bin_hz(std::size_t bin) const {
  return static_cast<double>(bin) * sample_rate_hz / static_cast<double>(block);
}

void CovarianceConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("covariance configuration: " + what);
  };
  if (sample_rate_hz <= 0) fail("sample_rate_hz must be positive");
  if (block < 16 || block > frame) fail("block must be in [16, frame]");
  if (block_hop == 0 || block_hop > block) fail("block_hop must be in [1, block]");
  if (!(min_hz > 0.0) || !(max_hz > min_hz) || max_hz > sample_rate_hz / 2.0) {
    fail("need 0 < min_hz < max_hz <= Nyquist");
  }
  if (last_bin() < first_bin()) fail("the band holds no FFT bin");
}

struct SpatialCovarianceEstimator::Impl {
  CovarianceConfig config;
  std::size_t channels;
  Stft stft;  // periodic Hamming, as for the features
  Eigen::VectorXcf snapshot;
};

SpatialCovarianceEstimator::SpatialCovarianceEstimator(const CovarianceConfig& config,
                                                       std::size_t channels)
    : impl_(std::make_unique<Impl>(Impl{config, channels, Stft(config.block, channels), {}})) {
  config.validate();
  impl_->snapshot.resize(static_cast<Eigen::Index>(channels));
}

SpatialCovarianceEstimator::~SpatialCovarianceEstimator() = default;
SpatialCovarianceEstimator::SpatialCovarianceEstimator(SpatialCovarianceEstimator&&) noexcept =
    default;
SpatialCovarianceEstimator& SpatialCovarianceEstimator::operator=(
    SpatialCovarianceEstimator&&) noexcept = default;

const CovarianceConfig& SpatialCovarianceEstimator::config() const { return impl_->config; }
std::size_t SpatialCovarianceEstimator::channels() const { return impl_->channels; }

void SpatialCovarianceEstimator::accumulate_block(const float* interleaved_block,
                                                  std::vector<CovarianceMatrix>& out) {
  Impl& s = *impl_;
  s.stft.transform({interleaved_block, s.config.block * s.channels});
  const std::size_t first = s.config.first_bin();
  for (std::size_t b = 0; b < out.size(); ++b) {
    for (std::size_t c = 0; c < s.channels; ++c) {
      s.snapshot[static_cast<Eigen::Index>(c)] = s.stft.spectrum(c)[first + b];
    }
    out[b].noalias() += s.snapshot * s.snapshot.adjoint();
  }
}

void SpatialCovarianceEstimator::estimate(std::span<const float> interleaved,
                                          std::vector<CovarianceMatrix>& out) {
  const Impl& s = *impl_;
  if (interleaved.size() != s.config.frame * s.channels) {
    throw std::invalid_argument("SpatialCovarianceEstimator: got " +
                                std::to_string(interleaved.size()) + " samples, expected " +
                                std::to_string(s.config.frame * s.channels));
  }
  estimate_long_term(interleaved, out);
}

void SpatialCovarianceEstimator::estimate_long_term(std::span<const float> interleaved,
                                                    std::vector<CovarianceMatrix>& out) {
  const Impl& s = *impl_;
  const std::size_t samples = interleaved.size() / s.channels;
  if (samples < s.config.block) {
    throw std::invalid_argument("covariance: " + std::to_string(samples) +
                                " samples per channel, at least one block of " +
                                std::to_string(s.config.block) + " needed");
  }
  const auto m = static_cast<Eigen::Index>(s.channels);
  out.resize(s.config.bin_count());
  for (CovarianceMatrix& r : out) {
    if (r.rows() != m || r.cols() != m) r.resize(m, m);
    r.setZero();
  }
  std::size_t blocks = 0;
  for (std::size_t start = 0; start + s.config.block <= samples; start += s.config.block_hop) {
    accumulate_block(interleaved.data() + start * s.channels, out);
    ++blocks;
  }
  const float scale = 1.0f / static_cast<float>(blocks);
  for (CovarianceMatrix& r : out) r *= scale;
}

}  // namespace earshot
