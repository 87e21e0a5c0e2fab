#include "earshot/core/direction_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace earshot {

DirectionGrid::DirectionGrid(const ArrayGeometry& array, const CovarianceConfig& covariance,
                             std::vector<double> elevations_deg, double speed_of_sound,
                             std::size_t azimuth_bins)
    : azimuth_bins_(azimuth_bins),
      bin_count_(covariance.bin_count()),
      channels_(array.size()),
      elevations_deg_(std::move(elevations_deg)) {
  if (elevations_deg_.empty()) throw std::invalid_argument("direction grid: no elevation given");
  for (double e : elevations_deg_) {
    if (!(e >= -90.0 && e <= 90.0)) {
      throw std::invalid_argument("direction grid: elevation " + std::to_string(e) +
                                  " deg outside [-90, 90]");
    }
  }
  if (azimuth_bins_ == 0 || !(speed_of_sound > 0.0)) {
    throw std::invalid_argument("direction grid: need azimuth bins and a positive speed of sound");
  }
  const Vec3 centre = array.centroid();
  constexpr double kDeg = std::numbers::pi / 180.0;
  steering_.resize(direction_count() * bin_count_ * channels_);
  for (std::size_t e = 0; e < elevations_deg_.size(); ++e) {
    for (std::size_t a = 0; a < azimuth_bins_; ++a) {
      const double azimuth = 360.0 * static_cast<double>(a) / static_cast<double>(azimuth_bins_);
      const Vec3 u = direction_from_angles(azimuth * kDeg, elevations_deg_[e] * kDeg);
      const std::size_t direction = e * azimuth_bins_ + a;
      for (std::size_t m = 0; m < channels_; ++m) {
        const double arrival = -dot(array.microphone(m).position - centre, u) / speed_of_sound;
        for (std::size_t b = 0; b < bin_count_; ++b) {
          const double f = covariance.bin_hz(covariance.first_bin() + b);
          const double phase = -2.0 * std::numbers::pi * f * arrival;
          steering_[(direction * bin_count_ + b) * channels_ + m] = {
              static_cast<float>(std::cos(phase)), static_cast<float>(std::sin(phase))};
        }
      }
    }
  }
}

void DirectionGrid::best_over_elevations(std::span<const float> per_direction,
                                         std::span<float> per_azimuth) const {
  for (std::size_t a = 0; a < azimuth_bins_; ++a) {
    float best = per_direction[a];
    for (std::size_t e = 1; e < elevations_deg_.size(); ++e) {
      best = std::max(best, per_direction[e * azimuth_bins_ + a]);
    }
    per_azimuth[a] = best;
  }
}

}  // namespace earshot
