#include "earshot/core/feature_extractor.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace earshot {

namespace {

const FeatureConfig& validated(const FeatureConfig& config) {
  config.validate();
  if (config.max_delay >= 256) {
    throw std::invalid_argument("feature configuration: max_delay must be below 256");
  }
  return config;
}

// The cross-correlations cover delays of +-max_delay samples: a pair farther apart than
// that can put its peak outside, and the features would hold noise where the source is.
const ArrayGeometry& fitting_the_delay_window(const ArrayGeometry& array,
                                              const FeatureConfig& config) {
  for (const MicPair& pair : array.pairs()) {
    const double metres = array.distance(pair.i, pair.j);
    const double samples = metres / kSpeedOfSound * config.sample_rate_hz;
    if (samples > config.max_delay) {
      char text[256];
      std::snprintf(text, sizeof text,
                    "microphones %zu and %zu are %.3f m apart, a delay of up to %.1f samples at "
                    "%d Hz; the features cover +-%d samples (%.3f m at %.0f m/s)",
                    pair.i, pair.j, metres, samples, config.sample_rate_hz, config.max_delay,
                    config.max_delay * kSpeedOfSound / config.sample_rate_hz, kSpeedOfSound);
      throw std::invalid_argument("array '" + array.name() + "': " + text);
    }
  }
  return array;
}

}  // namespace

FeatureExtractor::FeatureExtractor(const ArrayGeometry& array, const FeatureConfig& config,
                                   FeatureKind kind, const FeatureKernels& kernels)
    : config_(validated(config)),
      kind_(kind),
      kernels_(&kernels),
      channels_(array.size()),
      pairs_(fitting_the_delay_window(array, config_).pairs()),
      stft_(config_.window, channels_),
      p_re_(config_.spectrum_bins()),
      p_im_(config_.spectrum_bins()) {
  if (kind_ == FeatureKind::gccfb) {
    mel_.emplace(config_);
    steering_.emplace(config_);
  } else {
    inverse_.emplace(config_.window);
  }
}

std::vector<std::size_t> FeatureExtractor::frame_shape() const {
  if (kind_ == FeatureKind::gcc_phat) return {pairs_.size(), config_.delay_count()};
  return {pairs_.size(), config_.mel_bands, config_.delay_count()};
}

std::size_t FeatureExtractor::output_size() const {
  // Not through frame_shape(): compute() checks this every frame and must not allocate.
  const std::size_t bands = kind_ == FeatureKind::gcc_phat ? 1 : config_.mel_bands;
  return pairs_.size() * bands * config_.delay_count();
}

void FeatureExtractor::compute(std::span<const float> interleaved_window, std::span<float> out) {
  if (out.size() != output_size()) {
    throw std::invalid_argument("FeatureExtractor: output has " + std::to_string(out.size()) +
                                " values, expected " + std::to_string(output_size()));
  }
  stft_.transform(interleaved_window);
  if (kind_ == FeatureKind::gcc_phat) {
    compute_gcc_phat(out);
  } else {
    compute_gccfb(out);
  }
}

void FeatureExtractor::compute_gcc_phat(std::span<float> out) {
  // gcc(tau) = (1/N) sum over the full spectrum of Re(conj(p(k)) e^{+2 pi i k tau / N}),
  // the authors' Re(ifft(conj(X_i) X_j / |.|)), from the non-negative bins.
  const std::size_t n = config_.window;
  const std::size_t bins = config_.spectrum_bins();
  const int max_delay = config_.max_delay;
  const float scale = 1.0f / static_cast<float>(n);
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    kernels_->phat_cross_spectrum(stft_.spectrum(pairs_[p].i), stft_.spectrum(pairs_[p].j), bins,
                                  p_re_.data(), p_im_.data());
    std::complex<float>* spectrum = inverse_->input();
    for (std::size_t k = 0; k < bins; ++k) spectrum[k] = {p_re_[k], -p_im_[k]};
    const float* lags = inverse_->execute();
    float* row = out.data() + p * config_.delay_count();
    for (int tau = -max_delay; tau <= max_delay; ++tau) {
      const std::size_t index =
          tau >= 0 ? static_cast<std::size_t>(tau) : n - static_cast<std::size_t>(-tau);
      row[tau + max_delay] = lags[index] * scale;
    }
  }
}

void FeatureExtractor::compute_gccfb(std::span<float> out) {
  const std::size_t bins = config_.gccfb_bins();
  const std::size_t per_pair = config_.mel_bands * config_.delay_count();
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    kernels_->phat_cross_spectrum(stft_.spectrum(pairs_[p].i), stft_.spectrum(pairs_[p].j), bins,
                                  p_re_.data(), p_im_.data());
    kernels_->gccfb_steered_sums(p_re_.data(), p_im_.data(), *mel_, *steering_,
                                 out.data() + p * per_pair);
  }
}

}  // namespace earshot
