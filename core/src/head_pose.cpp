#include "earshot/core/head_pose.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "earshot/core/doa_coding.hpp"

namespace earshot {

namespace {

constexpr double kPi = std::numbers::pi;

// a - b wrapped to (-pi, pi]: yaw interpolated the shorter way round.
double angle_difference_rad(double a, double b) {
  double d = std::remainder(a - b, 2.0 * kPi);
  if (d <= -kPi) d += 2.0 * kPi;
  return d;
}

HeadPose blend(const HeadPose& a, const HeadPose& b, double t) {
  return {a.yaw_rad + t * angle_difference_rad(b.yaw_rad, a.yaw_rad),
          a.pitch_rad + t * (b.pitch_rad - a.pitch_rad)};
}

}  // namespace

double head_to_base_azimuth_deg(double head_azimuth_deg, const HeadPose& pose) {
  const double head = head_azimuth_deg / kDegreesPerRadian;
  const double turned = std::atan2(std::cos(pose.pitch_rad) * std::sin(head), std::cos(head));
  return wrap_azimuth_deg((turned + pose.yaw_rad) * kDegreesPerRadian);
}

double base_to_head_azimuth_deg(double base_azimuth_deg, const HeadPose& pose) {
  const double turned = base_azimuth_deg / kDegreesPerRadian - pose.yaw_rad;
  const double head = std::atan2(std::sin(turned), std::cos(pose.pitch_rad) * std::cos(turned));
  return wrap_azimuth_deg(head * kDegreesPerRadian);
}

const char* head_pose_history_options_error(const HeadPoseHistoryOptions& options) {
  if (options.capacity < 2) return "capacity: at least 2 samples";
  if (!std::isfinite(options.max_age_s) || options.max_age_s <= 0) {
    return "max_age_s: a positive number of seconds";
  }
  return nullptr;
}

HeadPoseHistory::HeadPoseHistory(const HeadPoseHistoryOptions& options) : options_(options) {
  if (const char* error = head_pose_history_options_error(options)) {
    throw std::invalid_argument(std::string("head pose history: ") + error);
  }
  ring_.resize(options.capacity);
}

const HeadPoseHistory::Sample& HeadPoseHistory::sample(std::size_t k) const {
  return ring_[(head_ + ring_.size() - count_ + k) % ring_.size()];
}

std::optional<double> HeadPoseHistory::newest_time_s() const {
  if (count_ == 0) return std::nullopt;
  return sample(count_ - 1).time_s;
}

std::optional<double> HeadPoseHistory::oldest_time_s() const {
  if (count_ == 0) return std::nullopt;
  return sample(0).time_s;
}

bool HeadPoseHistory::add(double time_s, const HeadPose& pose) {
  const bool finite =
      std::isfinite(time_s) && std::isfinite(pose.yaw_rad) && std::isfinite(pose.pitch_rad);
  if (!finite || (count_ > 0 && time_s <= sample(count_ - 1).time_s)) {
    ++refused_;
    return false;
  }
  ring_[head_] = {time_s, pose};
  head_ = (head_ + 1) % ring_.size();
  if (count_ < ring_.size()) ++count_;
  return true;
}

std::optional<HeadPose> HeadPoseHistory::at(double time_s) const {
  if (count_ == 0 || !std::isfinite(time_s) || time_s < sample(0).time_s) return std::nullopt;
  const Sample& newest = sample(count_ - 1);
  if (time_s >= newest.time_s) {
    const double ahead = time_s - newest.time_s;
    if (ahead > options_.max_age_s) return std::nullopt;
    if (count_ < 2) return newest.pose;
    const Sample& before = sample(count_ - 2);
    const double span = newest.time_s - before.time_s;
    if (span > options_.max_age_s) return newest.pose;  // no recent motion to go on
    return blend(before.pose, newest.pose, 1.0 + ahead / span);
  }
  // The first sample after time_s, by bisection over the ring's time order.
  std::size_t lo = 0, hi = count_ - 1;  // sample(lo) <= time_s < sample(hi)
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    (sample(mid).time_s <= time_s ? lo : hi) = mid;
  }
  const Sample& a = sample(lo);
  const Sample& b = sample(hi);
  if (b.time_s - a.time_s > options_.max_age_s) return std::nullopt;
  return blend(a.pose, b.pose, (time_s - a.time_s) / (b.time_s - a.time_s));
}

}  // namespace earshot
