#pragma once
// The paper's likelihood coding of source azimuths on a circular grid (docs/DESIGN.md):
// encoding true azimuths into the network target, and decoding a network output (or
// any per-azimuth score) into predictions, best first. No allocation.

#include <cstddef>
#include <numbers>
#include <span>

namespace earshot {

inline constexpr std::size_t kAzimuthBins = 360;  // bin i is azimuth i * 360/n degrees
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

// Absolute wrapped difference of two azimuths, in [0, 180] degrees.
double angular_distance_deg(double a_deg, double b_deg);
// The same azimuth in (-180, 180] degrees.
double wrap_azimuth_deg(double azimuth_deg);
// The azimuth rounded to a tenth of a degree and still in (-180, 180]: -179.96 becomes
// 180.0, where "%.1f" would print -180.0, which every reader of azimuths refuses. For
// the text outputs that print one decimal (CSV, JSON lines).
double azimuth_to_tenths(double azimuth_deg);

// out[i] = max over sources j of exp(-d(theta_i, theta_j)^2 / sigma^2), 0 without sources.
void encode_likelihood(std::span<const double> source_azimuths_deg, std::span<float> out,
                       double sigma_deg = 8.0);

// docs/DESIGN.md's xi, for a method whose maker chose none (Localizer::detection_threshold).
inline constexpr float kDefaultDetectionThreshold = 0.5f;

struct DecodeOptions {
  float threshold = kDefaultDetectionThreshold;  // xi: a prediction's score must exceed it
  double neighbourhood_deg = 8.0;  // sigma_n: it must be the maximum within this distance
  std::size_t max_predictions = 10;
};

struct Prediction {
  double azimuth_deg = 0.0;  // in (-180, 180]
  float score = 0.0f;
  std::size_t bin = 0;
};

// Every bin whose value exceeds the threshold and is the largest within the
// neighbourhood (on the circle; among equal values the lowest bin wins), best first,
// at most min(out.size(), max_predictions). Returns how many were written.
std::size_t decode_likelihood(std::span<const float> likelihood, const DecodeOptions& options,
                              std::span<Prediction> out);

}  // namespace earshot
