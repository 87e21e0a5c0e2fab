#pragma once
// The robot's frame (docs/DESIGN.md, frames of reference): the array sits in the head,
// which turns (yaw) and nods (pitch) on the base. A direction the array hears is
// expressed in the base frame by the head's pose at the frame's time, which comes from a
// history of joint samples interpolated in time. No I/O, no clocks, no allocation after
// construction.
//
// Conventions (ROS REP 103, as Pepper's NAOqi joints): x forward, y left, z up; yaw is a
// rotation about z, positive to the left (counter-clockwise seen from above), pitch one
// about y, positive nose down. The head's frame is the base's turned by Rz(yaw) Ry(pitch).

#include <cstddef>
#include <optional>
#include <vector>

namespace earshot {

struct HeadPose {
  double yaw_rad = 0;
  double pitch_rad = 0;
};

// The base-frame azimuth of a speaker the array hears at `head_azimuth_deg`, taking
// speakers to be level with the base (elevation 0 there): a planar array pitched by theta
// measures the projection of the direction onto its plane, tan(head) = tan(base - yaw) /
// cos(theta). Result in (-180, 180].
double head_to_base_azimuth_deg(double head_azimuth_deg, const HeadPose& pose);
// The inverse: where in the head's frame a level speaker at `base_azimuth_deg` is heard.
double base_to_head_azimuth_deg(double base_azimuth_deg, const HeadPose& pose);

struct HeadPoseHistoryOptions {
  // Samples kept (a ring): at 100 Hz, 2.5 s of history.
  std::size_t capacity = 256;
  // How far past its newest sample the history is extrapolated (at the velocity of the
  // last two samples), and how far apart two samples may be to be interpolated: beyond,
  // the pose is unknown. Joint states come at 10-100 Hz; a frame is computed right after
  // its last sample, before the joint sample that follows it has arrived.
  double max_age_s = 0.5;
};

// Why `options` cannot be used, or nullptr.
const char* head_pose_history_options_error(const HeadPoseHistoryOptions& options);

// Joint samples in time order, and the pose at any time between (or shortly after) them.
class HeadPoseHistory {
 public:
  explicit HeadPoseHistory(const HeadPoseHistoryOptions& options = {});

  // Adds a sample; one not newer than the newest is refused (false) and counted: joint
  // states come in order, and one out of order says two publishers or a clock jump.
  bool add(double time_s, const HeadPose& pose);

  // The pose at `time_s`: linear between the two samples around it (the yaw along the
  // shorter way round), extrapolated for at most max_age_s after the newest; none before
  // the oldest kept sample, across a gap longer than max_age_s, or when nothing was added.
  std::optional<HeadPose> at(double time_s) const;

  std::size_t size() const { return count_; }
  std::size_t refused() const { return refused_; }
  std::optional<double> newest_time_s() const;
  std::optional<double> oldest_time_s() const;
  void clear() { count_ = 0; }

 private:
  struct Sample {
    double time_s;
    HeadPose pose;
  };
  const Sample& sample(std::size_t k) const;  // k = 0 is the oldest kept

  HeadPoseHistoryOptions options_;
  std::vector<Sample> ring_;
  std::size_t head_ = 0;  // where the next sample goes
  std::size_t count_ = 0;
  std::size_t refused_ = 0;
};

}  // namespace earshot
