// The head's joint states over a real DDS participant pair: a JointState writer as ROS 2's
// (reliable, keep-last 10) and earshotd's reader, which keeps only samples naming the
// head's joints, in order, at their stamps.

#include "earshot/io/joint_states.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "earshot/io/dds_topics.hpp"
#include "support/dds_isolation.hpp"

namespace earshot::io {
namespace {

// Polls until `count` samples were taken or 5 s passed.
void poll_until(JointStateReader& reader, HeadPoseHistory& history, std::uint64_t count) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (reader.counts().received < count && std::chrono::steady_clock::now() < deadline) {
    reader.poll(history);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(JointStates, TheReaderKeepsTheHeadsNamedJointsAtTheirStamps) {
  testing::isolate_dds();
  dds::Entity participant(dds::create_participant(-1));
  JointStateReader reader(participant.get(), {});  // HeadYaw, HeadPitch on rt/joint_states
  JointStateWriter writer(-1, "joint_states");
  ASSERT_TRUE(writer.wait_for_reader(5.0)) << "no discovery on loopback";

  // As naoqi_driver sends them: every joint of the robot, the head's among them.
  writer.write({100.0, {"HeadPitch", "HeadYaw", "LShoulderPitch"}, {-0.1, 0.5, 1.2}});
  writer.write({100.1, {"LShoulderPitch"}, {1.3}});  // an arm only: not the head
  writer.write({100.2, {"HeadYaw", "HeadPitch"}, {0.7, -0.3}});
  writer.write({100.15, {"HeadYaw", "HeadPitch"}, {9.0, 9.0}});  // out of order
  HeadPoseHistory history;
  poll_until(reader, history, 4);
  EXPECT_EQ(reader.counts().received, 4u);
  EXPECT_EQ(reader.counts().without_head, 1u);
  EXPECT_EQ(reader.counts().refused, 1u);
  ASSERT_EQ(history.size(), 2u);
  const auto pose = history.at(100.1);  // halfway
  ASSERT_TRUE(pose.has_value());
  EXPECT_NEAR(pose->yaw_rad, 0.6, 1e-9);
  EXPECT_NEAR(pose->pitch_rad, -0.2, 1e-9);
}

TEST(JointStates, OtherJointNamesAndAHeadThatDoesNotPitch) {
  testing::isolate_dds();
  dds::Entity participant(dds::create_participant(-1));
  JointStateReader reader(participant.get(), {"robot/joints", "NeckYaw", ""});
  JointStateWriter writer(-1, "robot/joints");
  ASSERT_TRUE(writer.wait_for_reader(5.0));
  writer.write({5.0, {"NeckYaw"}, {0.25}});
  writer.write({5.5, {"HeadYaw", "HeadPitch"}, {1.0, 1.0}});  // not this robot's names
  HeadPoseHistory history;
  poll_until(reader, history, 2);
  EXPECT_EQ(reader.counts().without_head, 1u);
  ASSERT_EQ(history.size(), 1u);
  EXPECT_NEAR(history.at(5.0)->yaw_rad, 0.25, 1e-12);
  EXPECT_EQ(history.at(5.0)->pitch_rad, 0.0);
}

TEST(JointStates, AWriterRefusesNamesWithoutPositions) {
  testing::isolate_dds();
  JointStateWriter writer(-1, "joint_states");
  EXPECT_THROW(writer.write({1.0, {"HeadYaw", "HeadPitch"}, {0.1}}), std::invalid_argument);
}

}  // namespace
}  // namespace earshot::io
