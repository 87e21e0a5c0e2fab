// MVDR-SNR: for each direction, the power a distortionless MVDR beam passes,
// P = 1 / (a^H R^-1 a) with |a_m| = 1, against the mean microphone power tr(R)/M. Its
// ratio P / (tr(R)/M) is SNR / (1 + SNR) for SNR = P / (tr(R)/M - P): in [0, 1].

#include <Eigen/Dense>
#include <algorithm>

#include "baseline_spectra.hpp"

namespace earshot::detail {

namespace {

class MvdrSnr final : public BaselineSpectrum {
 public:
  explicit MvdrSnr(const DirectionGrid& grid)
      : inverse_(grid.bin_count()),
        power_(grid.bin_count()),
        lu_(static_cast<Eigen::Index>(grid.channels())),
        beam_(static_cast<Eigen::Index>(grid.channels())),
        loaded_(static_cast<Eigen::Index>(grid.channels()),
                static_cast<Eigen::Index>(grid.channels())) {}

  void compute(const std::vector<CovarianceMatrix>& covariance, const DirectionGrid& grid,
               std::span<float> per_direction) override {
    const auto m = static_cast<Eigen::Index>(grid.channels());
    for (std::size_t b = 0; b < covariance.size(); ++b) {
      const float trace = covariance[b].trace().real();
      power_[b] = trace / static_cast<float>(m);
      // Diagonal loading keeps the inverse finite for rank-deficient (e.g. silent) bins.
      loaded_ = covariance[b];
      loaded_.diagonal().array() += 1e-3f * power_[b] + 1e-20f;
      lu_.compute(loaded_);
      inverse_[b].resize(m, m);  // a no-op after the first frame
      inverse_[b] = lu_.inverse();
    }
    const float scale = 1.0f / static_cast<float>(grid.bin_count());
    for (std::size_t d = 0; d < grid.direction_count(); ++d) {
      float sum = 0.0f;
      for (std::size_t b = 0; b < grid.bin_count(); ++b) {
        if (!(power_[b] > 0.0f)) continue;
        const Eigen::Map<const Eigen::VectorXcf> a(grid.steering(d, b), m);
        beam_.noalias() = inverse_[b] * a;
        const float quadratic = a.dot(beam_).real();  // a^H R^-1 a
        if (quadratic > 0.0f) sum += std::min(1.0f, 1.0f / (quadratic * power_[b]));
      }
      per_direction[d] = sum * scale;
    }
  }

 private:
  std::vector<Eigen::MatrixXcf> inverse_;
  std::vector<float> power_;
  Eigen::PartialPivLU<Eigen::MatrixXcf> lu_;
  Eigen::VectorXcf beam_;
  Eigen::MatrixXcf loaded_;
};

}  // namespace

std::unique_ptr<BaselineSpectrum> make_mvdr_snr(const DirectionGrid& grid) {
  return std::make_unique<MvdrSnr>(grid);
}

}  // namespace earshot::detail
