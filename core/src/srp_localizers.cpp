// SRP-PHAT and SRP-NONLIN: steered response power over microphone pairs, from the
// PHAT-normalized cross spectra of the covariance matrices.

#include <algorithm>
#include <cmath>
#include <complex>

#include "baseline_spectra.hpp"

namespace earshot::detail {

namespace {

// For each bin and pair, phat(b, p) = R_ij(b) / |R_ij(b)| (0 where R_ij = 0); the
// steered correlation of a direction is Re(phat * conj(a_i conj(a_j))).
class PairSpectrum : public BaselineSpectrum {
 public:
  PairSpectrum(const ArrayGeometry& array, const DirectionGrid& grid)
      : pairs_(array.pairs()), phat_(grid.bin_count() * pairs_.size()) {}

 protected:
  void normalize(const std::vector<CovarianceMatrix>& covariance) {
    for (std::size_t b = 0; b < covariance.size(); ++b) {
      for (std::size_t p = 0; p < pairs_.size(); ++p) {
        const std::complex<float> r = covariance[b](static_cast<Eigen::Index>(pairs_[p].i),
                                                    static_cast<Eigen::Index>(pairs_[p].j));
        const float magnitude = std::abs(r);
        phat_[b * pairs_.size() + p] = magnitude > 0.0f ? r / magnitude : 0.0f;
      }
    }
  }

  // per_direction[d] = mean over bins and pairs of score(cosine, pair).
  template <typename Score>
  void mean_over_bins_and_pairs(const std::vector<CovarianceMatrix>& covariance,
                                const DirectionGrid& grid, std::span<float> per_direction,
                                Score&& score) {
    normalize(covariance);
    const float scale = 1.0f / static_cast<float>(grid.bin_count() * pairs_.size());
    for (std::size_t d = 0; d < grid.direction_count(); ++d) {
      float sum = 0.0f;
      for (std::size_t b = 0; b < grid.bin_count(); ++b) {
        for (std::size_t p = 0; p < pairs_.size(); ++p)
          sum += score(steered_cosine(grid, d, b, p), p);
      }
      per_direction[d] = sum * scale;
    }
  }

  float steered_cosine(const DirectionGrid& grid, std::size_t direction, std::size_t b,
                       std::size_t p) const {
    const std::complex<float>* a = grid.steering(direction, b);
    // For a source in this direction R_ij ~ a_i conj(a_j): the cosine of the difference.
    const std::complex<float> model = a[pairs_[p].i] * std::conj(a[pairs_[p].j]);
    const std::complex<float> r = phat_[b * pairs_.size() + p];
    return r.real() * model.real() + r.imag() * model.imag();
  }

  std::vector<MicPair> pairs_;
  std::vector<std::complex<float>> phat_;
};

class SrpPhat final : public PairSpectrum {
 public:
  using PairSpectrum::PairSpectrum;

  void compute(const std::vector<CovarianceMatrix>& covariance, const DirectionGrid& grid,
               std::span<float> per_direction) override {
    // The mean cosine in [-1, 1], mapped to [0, 1] like the other scores.
    mean_over_bins_and_pairs(covariance, grid, per_direction,
                             [](float cosine, std::size_t) { return 0.5f * (1.0f + cosine); });
  }
};

class SrpNonlin final : public PairSpectrum {
 public:
  SrpNonlin(const ArrayGeometry& array, const DirectionGrid& grid, double fs, double c)
      : PairSpectrum(array, grid) {
    for (const MicPair& pair : pairs_) {
      const Vec3 d = array.microphone(pair.i).position - array.microphone(pair.j).position;
      alpha_.push_back(static_cast<float>(10.0 * c / (std::sqrt(dot(d, d)) * fs)));
    }
  }

  void compute(const std::vector<CovarianceMatrix>& covariance, const DirectionGrid& grid,
               std::span<float> per_direction) override {
    mean_over_bins_and_pairs(covariance, grid, per_direction, [this](float cosine, std::size_t p) {
      // |phat - model|^2 = 2 - 2 cos: a sharp peak where the phases agree.
      const float gap = std::max(0.0f, 2.0f - 2.0f * cosine);
      return 1.0f - std::tanh(alpha_[p] * std::sqrt(gap));
    });
  }

 private:
  std::vector<float> alpha_;
};

}  // namespace

std::unique_ptr<BaselineSpectrum> make_srp_phat(const ArrayGeometry& array,
                                                const DirectionGrid& grid) {
  return std::make_unique<SrpPhat>(array, grid);
}

std::unique_ptr<BaselineSpectrum> make_srp_nonlin(const ArrayGeometry& array,
                                                  const DirectionGrid& grid, double sample_rate_hz,
                                                  double speed_of_sound) {
  return std::make_unique<SrpNonlin>(array, grid, sample_rate_hz, speed_of_sound);
}

}  // namespace earshot::detail
