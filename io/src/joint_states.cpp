#include "earshot/io/joint_states.hpp"

#include <cstring>
#include <stdexcept>

#include "earshot/io/dds_topics.hpp"
#include "earshot_msgs.h"

namespace earshot::io {

namespace {

using JointStateMsg = sensor_msgs_msg_dds__JointState_;

// The position of the joint called `name`, or false when the sample has none.
bool joint_position(const JointStateMsg& msg, const std::string& name, double& position) {
  for (std::uint32_t k = 0; k < msg.name._length; ++k) {
    const char* joint = msg.name._buffer[k];
    if (joint != nullptr && name == joint) {
      if (k >= msg.position._length) return false;
      position = msg.position._buffer[k];
      return true;
    }
  }
  return false;
}

dds::Entity make_joint_topic(dds_entity_t participant, const std::string& topic) {
  return dds::create_topic(participant, &sensor_msgs_msg_dds__JointState__desc, "rt/" + topic);
}

}  // namespace

JointStateReader::JointStateReader(dds_entity_t participant, const JointStateSettings& settings,
                                   int depth)
    : settings_(settings), topic_(make_joint_topic(participant, settings.topic)) {
  if (settings_.yaw_joint.empty()) throw std::invalid_argument("joint states: no yaw joint named");
  // Best effort matches ROS 2's default (reliable) writers and never holds them back.
  dds::Qos qos;
  qos.best_effort().keep_last(depth);
  reader_ = dds::Entity(dds::check(dds_create_reader(participant, topic_.get(), qos.get(), nullptr),
                                   "DDS: cannot create the reader of rt/" + settings.topic));
}

void JointStateReader::poll(HeadPoseHistory& history) {
  dds::take_each(reader_.get(), [&](const void* sample, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    ++counts_.received;
    const auto& msg = *static_cast<const JointStateMsg*>(sample);
    HeadPose pose;
    const bool pitch_ok =
        settings_.pitch_joint.empty() || joint_position(msg, settings_.pitch_joint, pose.pitch_rad);
    if (!pitch_ok || !joint_position(msg, settings_.yaw_joint, pose.yaw_rad)) {
      ++counts_.without_head;  // another robot part's joints (publishers may split them)
      return;
    }
    const double time_s = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9;
    if (!history.add(time_s, pose)) ++counts_.refused;
  });
}

JointStateWriter::JointStateWriter(int domain_id, const std::string& topic)
    : name_("rt/" + topic),
      participant_(dds::create_participant(domain_id)),
      topic_(make_joint_topic(participant_.get(), topic)) {
  dds::Qos qos;
  qos.reliable().keep_last(10);  // ROS 2's default publisher QoS
  writer_ = dds::Entity(
      dds::check(dds_create_writer(participant_.get(), topic_.get(), qos.get(), nullptr),
                 "DDS: cannot create the writer of " + name_));
}

void JointStateWriter::write(const JointSample& sample) {
  if (sample.names.size() != sample.positions.size()) {
    throw std::invalid_argument("joint states: " + std::to_string(sample.names.size()) +
                                " names but " + std::to_string(sample.positions.size()) +
                                " positions");
  }
  std::vector<char*> names;
  for (const std::string& n : sample.names) names.push_back(const_cast<char*>(n.c_str()));
  std::vector<double> positions = sample.positions;
  const DdsHeader header = header_at(sample.time_s, "");
  JointStateMsg msg{};
  msg.header.stamp.sec = header.sec;
  msg.header.stamp.nanosec = header.nanosec;
  msg.header.frame_id = const_cast<char*>("");
  const auto count = static_cast<std::uint32_t>(names.size());
  msg.name._length = msg.name._maximum = count;
  msg.name._buffer = names.data();
  msg.name._release = false;
  msg.position._length = msg.position._maximum = count;
  msg.position._buffer = positions.data();
  msg.position._release = false;
  dds::check(dds_write(writer_.get(), &msg), "DDS: cannot write on " + name_);
}

bool JointStateWriter::wait_for_reader(double timeout_s) const {
  return dds::wait_for_readers(writer_.get(), 1, static_cast<dds_duration_t>(timeout_s * 1e9));
}

}  // namespace earshot::io
