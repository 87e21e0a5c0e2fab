#pragma once
// Internal: the per-direction spectrum of each baseline, given the frame's covariances.

#include <memory>
#include <span>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/direction_grid.hpp"
#include "earshot/core/spatial_covariance.hpp"

namespace earshot::detail {

class BaselineSpectrum {
 public:
  virtual ~BaselineSpectrum() = default;
  // per_direction has grid.direction_count() values, each in [0, 1].
  virtual void compute(const std::vector<CovarianceMatrix>& covariance, const DirectionGrid& grid,
                       std::span<float> per_direction) = 0;
};

std::unique_ptr<BaselineSpectrum> make_srp_phat(const ArrayGeometry& array,
                                                const DirectionGrid& grid);
// alpha_ij = 10 c / (d_ij fs), as in Blandin et al.'s GCC-NONLIN.
std::unique_ptr<BaselineSpectrum> make_srp_nonlin(const ArrayGeometry& array,
                                                  const DirectionGrid& grid, double sample_rate_hz,
                                                  double speed_of_sound);
std::unique_ptr<BaselineSpectrum> make_mvdr_snr(const DirectionGrid& grid);
std::unique_ptr<BaselineSpectrum> make_sevd_music(const DirectionGrid& grid);
std::unique_ptr<BaselineSpectrum> make_gevd_music(const DirectionGrid& grid,
                                                  const std::vector<CovarianceMatrix>& noise);

}  // namespace earshot::detail
