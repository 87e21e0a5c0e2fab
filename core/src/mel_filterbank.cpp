#include "earshot/core/mel_filterbank.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace earshot {

double hz_to_mel(double hz) { return 1125.0 * std::log1p(hz / 700.0); }
double mel_to_hz(double mel) { return 700.0 * std::expm1(mel / 1125.0); }

MelFilterbank::MelFilterbank(const FeatureConfig& config) : bin_count_(config.gccfb_bins()) {
  config.validate();
  const std::size_t n_bands = config.mel_bands;
  const double mel_lo = hz_to_mel(config.mel_min_hz);
  const double mel_hi = hz_to_mel(config.mel_max_hz);
  std::vector<double> edges_hz(n_bands + 2);
  for (std::size_t e = 0; e < edges_hz.size(); ++e) {
    const double t = static_cast<double>(e) / static_cast<double>(n_bands + 1);
    edges_hz[e] = mel_to_hz(mel_lo + t * (mel_hi - mel_lo));
  }
  const double hz_per_bin =
      static_cast<double>(config.sample_rate_hz) / static_cast<double>(config.window);

  bands_.reserve(n_bands);
  for (std::size_t b = 0; b < n_bands; ++b) {
    const double lo = edges_hz[b], mid = edges_hz[b + 1], hi = edges_hz[b + 2];
    MelBand band;
    band.weight_offset = weights_.size();
    double sum = 0.0;
    std::vector<double> row;
    for (std::size_t k = 0; k < bin_count_; ++k) {
      const double f = static_cast<double>(k) * hz_per_bin;
      const double rising = (f - lo) / (mid - lo);
      const double falling = (hi - f) / (hi - mid);
      const double w = std::max(0.0, std::min(rising, falling));
      if (w <= 0.0) continue;
      if (row.empty()) band.first_bin = k;
      // Bins under a triangle are consecutive; pad a (theoretical) gap with zeros.
      row.resize(k - band.first_bin, 0.0);
      row.push_back(w);
      sum += w;
    }
    if (row.empty()) {
      throw std::invalid_argument("mel band " + std::to_string(b) +
                                  " covers no FFT bin: too many bands for the window length");
    }
    band.bin_count = row.size();
    for (double w : row) {
      raw_weights_.push_back(w);
      weights_.push_back(static_cast<float>(w / sum));
    }
    bands_.push_back(band);
  }
}

namespace {

// Sparse band rows (offset, count) of `sparse` spread into a dense [band][bin] matrix.
template <typename T>
std::vector<T> densify(const std::vector<MelBand>& bands, std::size_t bin_count,
                       const std::vector<T>& sparse) {
  std::vector<T> dense_weights(bands.size() * bin_count, T{0});
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const MelBand& band = bands[b];
    std::copy_n(
        sparse.begin() + static_cast<std::ptrdiff_t>(band.weight_offset), band.bin_count,
        dense_weights.begin() + static_cast<std::ptrdiff_t>(b * bin_count + band.first_bin));
  }
  return dense_weights;
}

}  // namespace

std::vector<double> MelFilterbank::unnormalized_dense() const {
  return densify(bands_, bin_count_, raw_weights_);
}

std::vector<float> MelFilterbank::dense() const { return densify(bands_, bin_count_, weights_); }

}  // namespace earshot
