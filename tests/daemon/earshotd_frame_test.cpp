// earshotd in the robot's base frame (output.frame = "base"), end to end on loopback DDS:
// a real sensor_msgs/JointState publisher in this process plays the robot with its head
// turned, earshotd replays a clip whose speaker the array hears at 60 deg, and the
// detections must come in the base frame, at 60 deg plus the head's yaw; without joint
// states earshotd stays in the head frame and says so.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <regex>
#include <thread>

#include "daemon/source_clip.hpp"
#include "earshot/core/doa_coding.hpp"
#include "earshot/io/dds_topics.hpp"
#include "earshot/io/joint_states.hpp"
#include "support/dds_isolation.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using ::testing::HasSubstr;

double wall_clock_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string earshotd_arguments(const testing::TempDir& dir, const std::string& arguments) {
  testing::write_text(dir / "srp-phat.toml", testing::kSrpPhatConfig);
  return "--config " + (dir / "srp-phat.toml").string() +
         " --output none --output.frame base --wait-for-subscriber 60 " + arguments;
}

struct Received {
  std::vector<io::DdsDetections> detections;
  std::vector<io::DdsStatus> status;
};

// Everything the daemon publishes until it exits.
Received receive_until_exit(io::DdsSubscriber& subscriber, testing::BackgroundProgram& daemon) {
  Received got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool exited = false;
  while (std::chrono::steady_clock::now() < deadline) {
    subscriber.wait(DDS_MSECS(50));
    for (auto& d : subscriber.take_detections()) got.detections.push_back(std::move(d));
    for (auto& s : subscriber.take_status()) got.status.push_back(std::move(s));
    if (exited) break;  // one more take after the exit: the last samples
    exited = !daemon.running();
  }
  return got;
}

// The frame's arithmetic is core's (tests/core/head_pose_test.cpp runs on every target);
// these run on the host and under TSan, not under qemu (CI time).
bool emulated() { return std::string(EARSHOT_EMULATOR).size() > 0; }

TEST(EarshotdFrame, WithTheHeadTurnedTheDetectionsAreInTheBaseFrame) {
  if (emulated()) GTEST_SKIP() << "host and TSan only (CI time)";
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  constexpr double kYawDeg = 40.0;
  // The robot: its head turned 40 deg left and pitched 10 deg down, at 50 Hz, stamped
  // with the wall clock as ROS time is on the robot.
  io::JointStateWriter robot(-1, "joint_states");
  std::atomic<bool> done{false};
  std::thread joints([&] {
    while (!done.load()) {
      robot.write({wall_clock_now_s(),
                   {"HeadYaw", "HeadPitch", "HipRoll"},
                   {kYawDeg * std::numbers::pi / 180.0, 0.1745, 0.0}});
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  io::DdsSubscriber subscriber(io::DdsSettings{});
  // A real-time replay: frames are stamped with the wall clock, as in live capture.
  testing::BackgroundProgram daemon(
      EARSHOT_CLI, earshotd_arguments(dir, "--replay " + clip.string()), dir, "earshotd");
  const Received got = receive_until_exit(subscriber, daemon);
  done.store(true);
  joints.join();
  const testing::CliRun run = daemon.wait(std::chrono::seconds(10));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("azimuths in the base frame 'base_link'"));
  // A real-time replay on a slow build (TSan: 140 ms a frame against an 85 ms hop) drops
  // hops to keep up, so the frames are counted, not assumed: every frame processed is
  // published. Discovery of the joint writer races the replay's first frames (a
  // best-effort reader gets no sample from before it matched): nearly all are in the base.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      run.err, m, std::regex(R"(frames in the base frame (\d+), in the head frame (\d+))")))
      << run.err;
  const std::size_t in_base = std::stoul(m[1]), frames = in_base + std::stoul(m[2]);
  ASSERT_GE(frames, 10u) << run.err;
  EXPECT_LE(frames, 34u);
  EXPECT_GE(in_base + 4, frames) << run.err;
  ASSERT_EQ(got.detections.size(), frames) << run.err;

  // Pitch 10 deg: the array hears a level speaker at base azimuth b at
  // atan(tan(b - yaw) / cos 10); 60 deg heard is 59.6 deg turned, 99.6 deg in the base.
  const double expected =
      kYawDeg +
      std::atan(std::tan(testing::kSourceAzimuth * std::numbers::pi / 180.0) * std::cos(0.1745)) *
          180.0 / std::numbers::pi;
  std::size_t on_target = 0;
  for (const io::DdsDetections& d : got.detections) {
    if (d.sources.empty()) continue;
    const double azimuth = d.sources[0].azimuth * 180.0 / std::numbers::pi;
    if (angular_distance_deg(azimuth, expected) > 3.0) continue;
    ++on_target;
    EXPECT_EQ(d.header.frame_id, "base_link") << "frame " << d.frame_index;
  }
  // All but the frames before a speaker is confirmed (one, and one more after a change of
  // frame) and those still in the head frame.
  EXPECT_GE(on_target + 2 + (frames - in_base), frames)
      << "expected " << expected << " deg in the base frame";
  EXPECT_GE(on_target, frames / 2);
  EXPECT_EQ(got.detections.back().header.frame_id, "base_link");
  ASSERT_FALSE(got.status.empty());
  bool said_base = false;
  for (const io::DdsStatus& s : got.status) said_base = said_base || s.frame == "base";
  EXPECT_TRUE(said_base) << got.status.back().frame;
}

TEST(EarshotdFrame, WithoutJointStatesItStaysInTheHeadFrameAndSaysSo) {
  if (emulated()) GTEST_SKIP() << "host and TSan only (CI time)";
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  io::DdsSubscriber subscriber(io::DdsSettings{});
  testing::BackgroundProgram daemon(
      EARSHOT_CLI, earshotd_arguments(dir, "--replay " + clip.string() + " --pace fast"), dir,
      "earshotd");
  const Received got = receive_until_exit(subscriber, daemon);
  const testing::CliRun run = daemon.wait(std::chrono::seconds(10));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("warning: azimuths in the head frame 'earshot_array': no joint "
                                 "states on /joint_states"));
  EXPECT_THAT(run.err, HasSubstr("frames in the base frame 0, in the head frame 34; joint "
                                 "states: 0 received"));
  ASSERT_FALSE(got.detections.empty());
  for (const io::DdsDetections& d : got.detections) EXPECT_EQ(d.header.frame_id, "earshot_array");
  ASSERT_FALSE(got.status.empty());
  EXPECT_EQ(got.status.back().frame, "head: no joint states on /joint_states");
  std::size_t on_target = 0;
  for (const io::DdsDetections& d : got.detections) {
    if (!d.sources.empty() && angular_distance_deg(d.sources[0].azimuth * 180.0 / std::numbers::pi,
                                                   testing::kSourceAzimuth) <= 3.0) {
      ++on_target;
    }
  }
  EXPECT_GE(on_target, 31u);
}

}  // namespace
}  // namespace earshot
