#pragma once
// The search grid of the classical baselines: every azimuth degree at a few
// elevations, with the far-field steering vector of each direction at each
// covariance frequency bin. A 360-bin azimuth score keeps the best elevation.

#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/spatial_covariance.hpp"

namespace earshot {

class DirectionGrid {
 public:
  // a_m(f) = exp(-2 pi i f t_m), t_m = -(p_m - centroid) . u / c: the phase of the
  // sound at microphone m relative to the array centre.
  DirectionGrid(const ArrayGeometry& array, const CovarianceConfig& covariance,
                std::vector<double> elevations_deg, double speed_of_sound = 343.0,
                std::size_t azimuth_bins = 360);

  std::size_t direction_count() const { return azimuth_bins_ * elevations_deg_.size(); }
  std::size_t azimuth_bins() const { return azimuth_bins_; }
  std::size_t bin_count() const { return bin_count_; }
  std::size_t channels() const { return channels_; }
  const std::vector<double>& elevations_deg() const { return elevations_deg_; }
  std::size_t azimuth_bin(std::size_t direction) const { return direction % azimuth_bins_; }

  // The channels() values of the steering vector of `direction` at covariance bin `bin`.
  const std::complex<float>* steering(std::size_t direction, std::size_t bin) const {
    return steering_.data() + (direction * bin_count_ + bin) * channels_;
  }

  // per_azimuth[i] = max over elevations of per_direction[(e, i)].
  void best_over_elevations(std::span<const float> per_direction,
                            std::span<float> per_azimuth) const;

 private:
  std::size_t azimuth_bins_;
  std::size_t bin_count_;
  std::size_t channels_;
  std::vector<double> elevations_deg_;
  std::vector<std::complex<float>> steering_;  // [direction][bin][channel]
};

}  // namespace earshot
