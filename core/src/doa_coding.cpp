#include "earshot/core/doa_coding.hpp"

#include <algorithm>
#include <cmath>

namespace earshot {

double angular_distance_deg(double a_deg, double b_deg) {
  const double d = std::fmod(std::abs(a_deg - b_deg), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

double wrap_azimuth_deg(double azimuth_deg) {
  double a = std::fmod(azimuth_deg, 360.0);  // (-360, 360)
  if (a > 180.0) a -= 360.0;
  if (a <= -180.0) a += 360.0;
  return a;
}

double azimuth_to_tenths(double azimuth_deg) {
  double tenths = std::round(wrap_azimuth_deg(azimuth_deg) * 10.0) / 10.0;
  if (tenths <= -180.0) tenths += 360.0;
  return tenths;
}

void encode_likelihood(std::span<const double> source_azimuths_deg, std::span<float> out,
                       double sigma_deg) {
  const double bin_deg = 360.0 / static_cast<double>(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    double best = 0.0;
    for (double source : source_azimuths_deg) {
      const double d = angular_distance_deg(static_cast<double>(i) * bin_deg, source);
      best = std::max(best, std::exp(-(d * d) / (sigma_deg * sigma_deg)));
    }
    out[i] = static_cast<float>(best);
  }
}

std::size_t decode_likelihood(std::span<const float> likelihood, const DecodeOptions& options,
                              std::span<Prediction> out) {
  const std::size_t n = likelihood.size();
  const std::size_t capacity = std::min(out.size(), options.max_predictions);
  if (n == 0 || capacity == 0) return 0;
  const double bin_deg = 360.0 / static_cast<double>(n);
  // Bins within the neighbourhood on either side (at most half the circle).
  const auto reach = std::min<std::size_t>(
      n / 2, static_cast<std::size_t>(std::floor(options.neighbourhood_deg / bin_deg + 1e-9)));
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float value = likelihood[i];
    if (!(value > options.threshold)) continue;
    bool is_peak = true;
    for (std::size_t step = 1; step <= reach && is_peak; ++step) {
      const std::size_t before = (i + n - step) % n;
      const std::size_t after = (i + step) % n;
      // Ties go to the lower bin index, so a plateau yields one prediction.
      const auto beats = [&](std::size_t j) {
        return likelihood[j] > value || (likelihood[j] == value && j < i);
      };
      if (beats(before) || beats(after)) is_peak = false;
    }
    if (!is_peak) continue;
    const Prediction candidate{wrap_azimuth_deg(static_cast<double>(i) * bin_deg), value, i};
    // Insertion into the best-first list, dropping the weakest when full.
    std::size_t pos = count;
    while (pos > 0 && out[pos - 1].score < value) --pos;
    if (pos >= capacity) continue;
    const std::size_t last = std::min(count, capacity - 1);
    for (std::size_t k = last; k > pos; --k) out[k] = out[k - 1];
    out[pos] = candidate;
    count = std::min(count + 1, capacity);
  }
  return count;
}

}  // namespace earshot
