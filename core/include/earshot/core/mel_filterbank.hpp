#pragma once
// Triangular mel filters over FFT bins, each normalized to sum 1 (docs/DESIGN.md), stored
// sparsely: a filter only touches the bins under its triangle.

#include <cstddef>
#include <vector>

#include "earshot/core/feature_config.hpp"

namespace earshot {

double hz_to_mel(double hz);  // 1125 ln(1 + f/700)
double mel_to_hz(double mel);

struct MelBand {
  std::size_t first_bin = 0;      // first bin with a non-zero weight
  std::size_t bin_count = 0;      // consecutive bins from first_bin
  std::size_t weight_offset = 0;  // index of first_bin's weight in MelFilterbank::weights()
};

class MelFilterbank {
 public:
  // Filters over bins [0, config.gccfb_bins()), centres equally spaced in mel between
  // mel_min_hz and mel_max_hz (band b rises from edge b to b+1 and falls to b+2).
  explicit MelFilterbank(const FeatureConfig& config);

  std::size_t band_count() const { return bands_.size(); }
  std::size_t bin_count() const { return bin_count_; }
  const std::vector<MelBand>& bands() const { return bands_; }
  const std::vector<float>& weights() const { return weights_; }

  // Triangle weights before normalization, dense [band][bin]: what the authors'
  // reference `mel_fbank_weights.npy` holds.
  std::vector<double> unnormalized_dense() const;
  // Normalized weights, dense [band][bin].
  std::vector<float> dense() const;

 private:
  std::size_t bin_count_ = 0;
  std::vector<MelBand> bands_;
  std::vector<float> weights_;
  std::vector<double> raw_weights_;
};

}  // namespace earshot
