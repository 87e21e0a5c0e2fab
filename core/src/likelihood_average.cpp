#include "earshot/core/likelihood_average.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "earshot/core/doa_coding.hpp"

namespace earshot {

namespace {

constexpr double kDegreesPerBin = 360.0 / kAzimuthBins;

// `map` read at `azimuth_deg` on the circle, linearly between the two bins around it.
double value_at(std::span<const float> map, double azimuth_deg) {
  double position = std::fmod(azimuth_deg / kDegreesPerBin, static_cast<double>(kAzimuthBins));
  if (position < 0) position += kAzimuthBins;
  const double floor = std::floor(position);
  const double weight = position - floor;
  const std::size_t low = static_cast<std::size_t>(floor) % kAzimuthBins;
  const std::size_t high = (low + 1) % kAzimuthBins;
  return map[low] * (1.0 - weight) + map[high] * weight;
}

bool same_pose(const HeadPose& a, const HeadPose& b) {
  return a.yaw_rad == b.yaw_rad && a.pitch_rad == b.pitch_rad;
}

}  // namespace

const char* average_frames_error(std::size_t frames) {
  static const std::string error =
      "average frames: a whole number from 1 to " + std::to_string(kMaxAverageFrames);
  if (frames < 1 || frames > kMaxAverageFrames) return error.c_str();
  return nullptr;
}

LikelihoodAverage::LikelihoodAverage(std::size_t frames)
    : frames_(frames), sum_(kAzimuthBins), base_of_bin_(kAzimuthBins) {
  if (const char* error = average_frames_error(frames)) throw std::invalid_argument(error);
  maps_.resize((frames_ - 1) * kAzimuthBins);
  poses_.resize(frames_ - 1);
}

void LikelihoodAverage::add(std::span<float> likelihood, const std::optional<HeadPose>& pose) {
  if (likelihood.size() != kAzimuthBins) {
    throw std::invalid_argument("likelihood average: a map of " +
                                std::to_string(likelihood.size()) + " bins, expected " +
                                std::to_string(kAzimuthBins));
  }
  if (frames_ == 1) return;
  if (count_ > 0 && posed_ != pose.has_value()) clear();
  posed_ = pose.has_value();
  const HeadPose now = pose.value_or(HeadPose{});

  std::copy(likelihood.begin(), likelihood.end(), sum_.begin());
  bool base_known = false;  // base_of_bin_ holds the pose now's (computed once a frame)
  for (std::size_t k = 0; k < count_; ++k) {
    // The held maps, oldest first (the order fixes the float sums).
    const std::size_t slot = (next_ + (frames_ - 1) - count_ + k) % (frames_ - 1);
    const std::span<const float> map(maps_.data() + slot * kAzimuthBins, kAzimuthBins);
    if (same_pose(poses_[slot], now)) {
      for (std::size_t b = 0; b < kAzimuthBins; ++b) sum_[b] += map[b];
      continue;
    }
    const HeadPose& then = poses_[slot];
    if (then.pitch_rad == 0.0 && now.pitch_rad == 0.0) {
      // A level head: the turn is a shift by the yaw it turned through.
      const double shift_deg = (now.yaw_rad - then.yaw_rad) * kDegreesPerRadian;
      for (std::size_t b = 0; b < kAzimuthBins; ++b) {
        sum_[b] += value_at(map, static_cast<double>(b) * kDegreesPerBin + shift_deg);
      }
      continue;
    }
    // Bin b of the head now looks at a level speaker at base_of_bin_[b], which the head
    // then heard at base_to_head_azimuth_deg(base_of_bin_[b], then).
    if (!base_known) {
      for (std::size_t b = 0; b < kAzimuthBins; ++b) {
        base_of_bin_[b] = head_to_base_azimuth_deg(static_cast<double>(b) * kDegreesPerBin, now);
      }
      base_known = true;
    }
    for (std::size_t b = 0; b < kAzimuthBins; ++b) {
      sum_[b] += value_at(map, base_to_head_azimuth_deg(base_of_bin_[b], then));
    }
  }

  // This frame's map, as heard, joins the ring (over its oldest when full).
  std::copy(likelihood.begin(), likelihood.end(), maps_.begin() + next_ * kAzimuthBins);
  poses_[next_] = now;
  next_ = (next_ + 1) % (frames_ - 1);
  const double taken = static_cast<double>(count_ + 1);
  count_ = std::min(count_ + 1, frames_ - 1);
  for (std::size_t b = 0; b < kAzimuthBins; ++b) {
    likelihood[b] = static_cast<float>(sum_[b] / taken);
  }
}

}  // namespace earshot
