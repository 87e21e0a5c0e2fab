#include "earshot/daemon/head_frame.hpp"

#include <cstdio>

namespace earshot::daemon {

namespace {

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

}  // namespace

HeadFrame::HeadFrame(dds_entity_t participant, const io::JointStateSettings& settings,
                     double max_age_s)
    : reader_(participant, settings),
      history_({.capacity = 256, .max_age_s = max_age_s}),
      topic_("/" + settings.topic),
      joints_(settings.pitch_joint.empty() ? settings.yaw_joint
                                           : settings.yaw_joint + " and " + settings.pitch_joint),
      max_age_s_(max_age_s) {}

std::optional<HeadPose> HeadFrame::pose_at(double time_s) {
  reader_.poll(history_);
  const io::JointStateCounts& counts = reader_.counts();
  received_.store(counts.received);
  without_head_.store(counts.without_head);
  refused_.store(counts.refused);
  const std::optional<HeadPose> pose = history_.at(time_s);
  Verdict verdict = Verdict::base;
  if (!pose) {
    const std::optional<double> newest = history_.newest_time_s();
    if (counts.received == 0) {
      verdict = Verdict::no_joint_states;
    } else if (!newest) {
      verdict = Verdict::no_head_joints;
    } else if (time_s > *newest) {
      verdict = Verdict::stale;
      gap_s_.store(time_s - *newest);
    } else if (time_s < *history_.oldest_time_s()) {
      verdict = Verdict::ahead;
      gap_s_.store(*history_.oldest_time_s() - time_s);
    } else {
      verdict = Verdict::gap;
    }
  }
  verdict_.store(verdict);
  (pose ? frames_in_base_ : frames_in_head_).fetch_add(1);
  return pose;
}

std::string HeadFrame::describe() const {
  switch (verdict_.load()) {
    case Verdict::base: return "base";
    case Verdict::no_frame_yet:
      return received_.load() == 0 ? "head: no joint states on " + topic_ + " yet"
                                   : "head: no frame yet";
    case Verdict::no_joint_states: return "head: no joint states on " + topic_;
    case Verdict::no_head_joints:
      return "head: the joint states on " + topic_ + " do not name " + joints_;
    case Verdict::stale:
      return "head: no joint state on " + topic_ + " within " + seconds_text(max_age_s_) +
             " before the frame (the newest is " + seconds_text(gap_s_.load()) + " older)";
    case Verdict::gap:
      return "head: the joint states on " + topic_ + " pause for more than " +
             seconds_text(max_age_s_) + " at the frame";
    case Verdict::ahead:
      return "head: the joint states on " + topic_ + " are stamped " + seconds_text(gap_s_.load()) +
             " after the audio (clocks apart?)";
  }
  return "head";
}

std::string HeadFrame::counts_text() const {
  return "joint states: " + std::to_string(received_.load()) + " received, " +
         std::to_string(without_head_.load()) + " without " + joints_ + ", " +
         std::to_string(refused_.load()) + " out of order";
}

}  // namespace earshot::daemon
