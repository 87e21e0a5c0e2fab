// SEVD-MUSIC and GEVD-MUSIC with one signal per frequency bin: the noise subspace is
// spanned by the M-1 eigenvectors of the smallest eigenvalues of R (SEVD), or of the
// generalized problem R e = lambda R_noise e (GEVD, which whitens a measured noise
// field). q = sum over noise vectors |e^H a|^2 / |a|^2 is small in a source's
// direction; per bin the pseudo-spectrum q_min / q has peak 1, and bins are averaged.

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>

#include "baseline_spectra.hpp"

namespace earshot::detail {

namespace {

class Music : public BaselineSpectrum {
 public:
  explicit Music(const DirectionGrid& grid)
      : noise_space_(grid.bin_count(),
                     Eigen::MatrixXcf(static_cast<Eigen::Index>(grid.channels()),
                                      static_cast<Eigen::Index>(grid.channels()) - 1)),
        projection_(static_cast<Eigen::Index>(grid.channels()) - 1),
        whitened_steering_(static_cast<Eigen::Index>(grid.channels())),
        q_(grid.direction_count() * grid.bin_count()) {}

  void compute(const std::vector<CovarianceMatrix>& covariance, const DirectionGrid& grid,
               std::span<float> per_direction) override {
    const auto m = static_cast<Eigen::Index>(grid.channels());
    for (std::size_t b = 0; b < covariance.size(); ++b) {
      noise_subspace(b, covariance[b], noise_space_[b]);
    }
    const std::size_t bins = grid.bin_count();
    std::fill(per_direction.begin(), per_direction.end(), 0.0f);
    for (std::size_t b = 0; b < bins; ++b) {
      float q_min = 1e30f;
      for (std::size_t d = 0; d < grid.direction_count(); ++d) {
        const Eigen::Map<const Eigen::VectorXcf> a(grid.steering(d, b), m);
        float q = 0.0f;
        if (const Eigen::MatrixXcf* w = whitening(b)) {
          // In the whitened space the steering vector is W a, with its own norm.
          whitened_steering_.noalias() = *w * a;
          projection_.noalias() = noise_space_[b].adjoint() * whitened_steering_;
          q = projection_.squaredNorm() / whitened_steering_.squaredNorm();
        } else {
          projection_.noalias() = noise_space_[b].adjoint() * a;
          q = projection_.squaredNorm() / static_cast<float>(m);
        }
        q_[d * bins + b] = q;
        q_min = std::min(q_min, q);
      }
      const float floor = std::max(q_min, 1e-12f);
      for (std::size_t d = 0; d < grid.direction_count(); ++d) {
        per_direction[d] += floor / std::max(q_[d * bins + b], floor);
      }
    }
    for (float& v : per_direction) v /= static_cast<float>(bins);
  }

 protected:
  // The M-1 orthonormal columns of the noise subspace for bin b into `out` (M x (M-1)),
  // in the space whitening(b) maps steering vectors into (the plain one if null).
  virtual void noise_subspace(std::size_t bin, const CovarianceMatrix& r,
                              Eigen::MatrixXcf& out) = 0;
  virtual const Eigen::MatrixXcf* whitening(std::size_t) const { return nullptr; }

 private:
  std::vector<Eigen::MatrixXcf> noise_space_;
  Eigen::VectorXcf projection_;
  Eigen::VectorXcf whitened_steering_;
  std::vector<float> q_;
};

class SevdMusic final : public Music {
 public:
  explicit SevdMusic(const DirectionGrid& grid)
      : Music(grid), solver_(static_cast<Eigen::Index>(grid.channels())) {}

 protected:
  void noise_subspace(std::size_t, const CovarianceMatrix& r, Eigen::MatrixXcf& out) override {
    solver_.compute(r);  // eigenvalues ascending
    out = solver_.eigenvectors().leftCols(r.cols() - 1);
  }

 private:
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcf> solver_;
};

// R e = lambda N e with N = L L^H is the ordinary problem of C = L^-1 R L^-H: in the
// space whitened by W = L^-1 the noise is white, a steering vector a becomes W a, and
// MUSIC runs there (normalizing by |W a|, not |a|, or the strongest noise direction
// would win). N is fixed, so W is computed once per bin.
class GevdMusic final : public Music {
 public:
  GevdMusic(const DirectionGrid& grid, const std::vector<CovarianceMatrix>& noise)
      : Music(grid),
        solver_(static_cast<Eigen::Index>(grid.channels())),
        whitened_(static_cast<Eigen::Index>(grid.channels()),
                  static_cast<Eigen::Index>(grid.channels())),
        half_(static_cast<Eigen::Index>(grid.channels()),
              static_cast<Eigen::Index>(grid.channels())) {
    const auto m = static_cast<Eigen::Index>(grid.channels());
    if (noise.size() != grid.bin_count()) {
      throw std::invalid_argument("gevd-music: noise covariance has " +
                                  std::to_string(noise.size()) + " bins, expected " +
                                  std::to_string(grid.bin_count()));
    }
    for (const CovarianceMatrix& n : noise) {
      if (n.rows() != m || n.cols() != m) {
        throw std::invalid_argument("gevd-music: noise covariance is not " + std::to_string(m) +
                                    " x " + std::to_string(m));
      }
      // Loading keeps N positive definite, as the Cholesky factor needs.
      CovarianceMatrix loaded = n;
      const float level = n.trace().real() / static_cast<float>(m);
      loaded.diagonal().array() += 1e-3f * level + 1e-20f;
      const Eigen::LLT<Eigen::MatrixXcf> cholesky(loaded);
      if (cholesky.info() != Eigen::Success) {
        throw std::invalid_argument("gevd-music: the noise covariance is not positive definite");
      }
      inverse_factor_.push_back(cholesky.matrixL().solve(Eigen::MatrixXcf::Identity(m, m)));
    }
  }

 protected:
  void noise_subspace(std::size_t bin, const CovarianceMatrix& r, Eigen::MatrixXcf& out) override {
    const Eigen::MatrixXcf& l_inv = inverse_factor_[bin];
    half_.noalias() = l_inv * r;
    whitened_.noalias() = half_ * l_inv.adjoint();
    solver_.compute(whitened_);  // eigenvalues ascending
    out = solver_.eigenvectors().leftCols(r.cols() - 1);
  }

  const Eigen::MatrixXcf* whitening(std::size_t bin) const override {
    return &inverse_factor_[bin];
  }

 private:
  std::vector<Eigen::MatrixXcf> inverse_factor_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcf> solver_;
  Eigen::MatrixXcf whitened_;
  Eigen::MatrixXcf half_;
};

}  // namespace

std::unique_ptr<BaselineSpectrum> make_sevd_music(const DirectionGrid& grid) {
  return std::make_unique<SevdMusic>(grid);
}

std::unique_ptr<BaselineSpectrum> make_gevd_music(const DirectionGrid& grid,
                                                  const std::vector<CovarianceMatrix>& noise) {
  return std::make_unique<GevdMusic>(grid, noise);
}

}  // namespace earshot::detail
