#pragma once
// The head's joint angles as ROS 2 publishes them (sensor_msgs/msg/JointState on
// rt/joint_states, as naoqi_driver does on Pepper): a reader that turns each sample's
// named joints into a HeadPose at the sample's stamp, and a writer (tests, tools).

#include <cstdint>
#include <string>
#include <vector>

#include "earshot/core/head_pose.hpp"
#include "earshot/io/dds.hpp"

namespace earshot::io {

struct JointStateSettings {
  std::string topic = "joint_states";  // the ROS name; on DDS rt/<topic>
  std::string yaw_joint = "HeadYaw";
  std::string pitch_joint = "HeadPitch";  // empty: the head does not pitch (0)
};

struct JointStateCounts {
  std::uint64_t received = 0;      // samples taken
  std::uint64_t without_head = 0;  // lacking a named joint, or its position: not used
  std::uint64_t refused = 0;       // older than the newest kept (HeadPoseHistory::add)
};

// Reads rt/<topic> on an existing participant (earshotd's publisher's: no second
// discovery), best effort, a queue of `depth` samples.
class JointStateReader {
 public:
  JointStateReader(dds_entity_t participant, const JointStateSettings& settings, int depth = 64);

  // Takes every sample waiting (never blocks) into `history`, at its header's stamp.
  void poll(HeadPoseHistory& history);
  const JointStateCounts& counts() const { return counts_; }
  dds_entity_t reader() const { return reader_.get(); }

 private:
  JointStateSettings settings_;
  dds::Entity topic_, reader_;
  JointStateCounts counts_;
};

struct JointSample {
  double time_s = 0;  // the header's stamp
  std::vector<std::string> names;
  std::vector<double> positions;  // radians, one per name
};

// Publishes JointState samples on its own participant (a test's or a tool's robot).
class JointStateWriter {
 public:
  JointStateWriter(int domain_id, const std::string& topic);
  void write(const JointSample& sample);
  // Waits until a reader matches, at most `timeout_s`; false when none came.
  bool wait_for_reader(double timeout_s) const;

 private:
  std::string name_;  // rt/<topic>
  dds::Entity participant_, topic_, writer_;
};

}  // namespace earshot::io
