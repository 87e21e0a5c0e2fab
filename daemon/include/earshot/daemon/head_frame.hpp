#pragma once
// The robot's base frame for earshotd (output.frame = "base"): the head's joint states,
// read on the publisher's DDS participant, kept in a HeadPoseHistory and interpolated at
// each frame's time for the worker. It also says, for the status topic and the log, which
// frame the last frame was in and why not the base when it was not.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "earshot/core/head_pose.hpp"
#include "earshot/daemon/worker.hpp"
#include "earshot/io/joint_states.hpp"

namespace earshot::daemon {

class HeadFrame final : public HeadPoseSource {
 public:
  HeadFrame(dds_entity_t participant, const io::JointStateSettings& settings, double max_age_s);

  // The worker's, once per frame: takes the joint states that came, then interpolates.
  std::optional<HeadPose> pose_at(double time_s) override;

  // From any thread: "base" when the last frame was turned into the base frame, else
  // "head: " and why not ("no joint states on /joint_states", ...).
  std::string describe() const;
  bool seen_a_frame() const { return verdict_.load() != Verdict::no_frame_yet; }
  std::uint64_t frames_in_base() const { return frames_in_base_.load(); }
  std::uint64_t frames_in_head() const { return frames_in_head_.load(); }
  // "joint states: 120 received, 0 without the head's joints, 0 out of order".
  std::string counts_text() const;

 private:
  enum class Verdict : int {
    no_frame_yet,
    base,
    no_joint_states,  // nothing came on the topic
    no_head_joints,   // samples came, none naming the head's joints
    stale,            // the newest is more than max_age_s older than the frame
    gap,              // the samples around the frame are more than max_age_s apart
    ahead,            // every sample kept is newer than the frame: clocks apart
  };

  io::JointStateReader reader_;
  HeadPoseHistory history_;
  std::string topic_;   // the ROS name, "/joint_states"
  std::string joints_;  // "HeadYaw and HeadPitch"
  double max_age_s_;
  std::atomic<Verdict> verdict_{Verdict::no_frame_yet};
  std::atomic<double> gap_s_{0};  // stale or ahead: how far the joint states are from the frame
  std::atomic<std::uint64_t> received_{0}, without_head_{0}, refused_{0};
  std::atomic<std::uint64_t> frames_in_base_{0}, frames_in_head_{0};
};

}  // namespace earshot::daemon
