// Head-to-base azimuths against the rotation matrices written out by hand, and the joint
// history's interpolation against samples whose values between are known by construction.

#include "earshot/core/head_pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "earshot/core/doa_coding.hpp"

namespace earshot {
namespace {

constexpr double kPi = std::numbers::pi;
double radians(double deg) { return deg * kPi / 180.0; }
double degrees(double rad) { return rad * 180.0 / kPi; }

TEST(HeadPose, ALevelHeadOnlyAddsItsYaw) {
  EXPECT_NEAR(head_to_base_azimuth_deg(30.0, {radians(40.0), 0.0}), 70.0, 1e-9);
  EXPECT_NEAR(head_to_base_azimuth_deg(-90.0, {radians(-45.0), 0.0}), -135.0, 1e-9);
  // Across the seam: 170 + 30 is -160 in (-180, 180].
  EXPECT_NEAR(head_to_base_azimuth_deg(170.0, {radians(30.0), 0.0}), -160.0, 1e-9);
  EXPECT_NEAR(base_to_head_azimuth_deg(-160.0, {radians(30.0), 0.0}), 170.0, 1e-9);
}

TEST(HeadPose, APitchedHeadFlattensTheAzimuthsBetweenFrontAndSide) {
  // Head pitched 60 deg: a level speaker at base azimuth atan(1/2) = 26.565 deg lies along
  // (0.894, 0.447, 0); in the head frame x shrinks by cos 60 = 1/2, so the array hears it
  // at 45 deg. Straight ahead and to the side do not move.
  const HeadPose nodding{0.0, radians(60.0)};
  EXPECT_NEAR(head_to_base_azimuth_deg(45.0, nodding), degrees(std::atan(0.5)), 1e-9);
  EXPECT_NEAR(base_to_head_azimuth_deg(degrees(std::atan(0.5)), nodding), 45.0, 1e-9);
  EXPECT_NEAR(head_to_base_azimuth_deg(0.0, nodding), 0.0, 1e-9);
  EXPECT_NEAR(head_to_base_azimuth_deg(90.0, nodding), 90.0, 1e-9);
  EXPECT_NEAR(head_to_base_azimuth_deg(180.0, nodding), 180.0, 1e-9);
  // The sign of the pitch does not matter to a level speaker.
  EXPECT_NEAR(head_to_base_azimuth_deg(45.0, {0.0, radians(-60.0)}), degrees(std::atan(0.5)), 1e-9);
}

TEST(HeadPose, AgreesWithTheRotationMatricesOnRandomPoses) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> azimuth(-180.0, 180.0);
  std::uniform_real_distribution<double> yaw(-radians(119.5), radians(119.5));  // Pepper's range
  std::uniform_real_distribution<double> pitch(-radians(40.5), radians(36.5));
  for (int k = 0; k < 1000; ++k) {
    const double base_deg = azimuth(rng);
    const HeadPose pose{yaw(rng), pitch(rng)};
    // d_head = Ry(pitch)^T Rz(yaw)^T d_base, d_base level.
    const double b = radians(base_deg);
    const double x1 = std::cos(b) * std::cos(pose.yaw_rad) + std::sin(b) * std::sin(pose.yaw_rad);
    const double y1 = -std::cos(b) * std::sin(pose.yaw_rad) + std::sin(b) * std::cos(pose.yaw_rad);
    const double x2 = std::cos(pose.pitch_rad) * x1;  // the z row does not enter the azimuth
    const double head_deg = degrees(std::atan2(y1, x2));
    ASSERT_NEAR(angular_distance_deg(base_to_head_azimuth_deg(base_deg, pose), head_deg), 0.0, 1e-9)
        << "base " << base_deg << " yaw " << pose.yaw_rad << " pitch " << pose.pitch_rad;
    ASSERT_NEAR(angular_distance_deg(head_to_base_azimuth_deg(head_deg, pose), base_deg), 0.0,
                1e-9);
  }
}

TEST(HeadPoseHistory, InterpolatesBetweenSamplesAndExtrapolatesBriefly) {
  HeadPoseHistory history({.capacity = 8, .max_age_s = 0.5});
  EXPECT_FALSE(history.at(0.0).has_value());  // nothing yet
  ASSERT_TRUE(history.add(10.0, {0.0, 0.0}));
  ASSERT_TRUE(history.add(10.1, {0.2, -0.1}));
  ASSERT_TRUE(history.add(10.2, {0.4, -0.2}));
  const auto mid = history.at(10.125);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->yaw_rad, 0.25, 1e-12);
  EXPECT_NEAR(mid->pitch_rad, -0.125, 1e-12);
  EXPECT_NEAR(history.at(10.1)->yaw_rad, 0.2, 1e-12);  // on a sample
  // After the newest, at the last two samples' velocity (2 rad/s), for up to 0.5 s.
  EXPECT_NEAR(history.at(10.25)->yaw_rad, 0.5, 1e-12);
  EXPECT_NEAR(history.at(10.7)->yaw_rad, 1.4, 1e-12);
  EXPECT_FALSE(history.at(10.71).has_value());
  EXPECT_FALSE(history.at(9.99).has_value());  // before the first sample
}

TEST(HeadPoseHistory, AGapLongerThanTheMaximumAgeLeavesThePoseUnknown) {
  HeadPoseHistory history({.capacity = 8, .max_age_s = 0.5});
  history.add(0.0, {0.1, 0.0});
  history.add(2.0, {0.3, 0.0});
  EXPECT_FALSE(history.at(1.0).has_value());
  // After a gap there is no motion to extrapolate: the newest pose holds.
  EXPECT_NEAR(history.at(2.3)->yaw_rad, 0.3, 1e-12);
}

TEST(HeadPoseHistory, RefusesSamplesOutOfOrderOrNotFinite) {
  HeadPoseHistory history;
  EXPECT_TRUE(history.add(1.0, {0.1, 0.0}));
  EXPECT_FALSE(history.add(1.0, {0.2, 0.0}));  // same time
  EXPECT_FALSE(history.add(0.5, {0.2, 0.0}));  // older
  EXPECT_FALSE(history.add(2.0, {std::nan(""), 0.0}));
  EXPECT_EQ(history.refused(), 3u);
  EXPECT_EQ(history.size(), 1u);
  EXPECT_NEAR(history.at(1.0)->yaw_rad, 0.1, 1e-12);
}

TEST(HeadPoseHistory, KeepsOnlyItsNewestSamplesAsARing) {
  HeadPoseHistory history({.capacity = 4, .max_age_s = 0.5});
  for (int k = 0; k < 10; ++k) history.add(0.1 * k, {0.01 * k, 0.0});
  EXPECT_EQ(history.size(), 4u);
  EXPECT_FALSE(history.at(0.55).has_value());  // sample 5 is gone, 6..9 are kept
  EXPECT_NEAR(history.at(0.65)->yaw_rad, 0.065, 1e-12);
  EXPECT_NEAR(history.at(0.85)->yaw_rad, 0.085, 1e-12);
  EXPECT_NEAR(*history.newest_time_s(), 0.9, 1e-12);
}

TEST(HeadPoseHistory, InterpolatesTheYawTheShortWayRound) {
  HeadPoseHistory history;
  history.add(0.0, {kPi - 0.1, 0.0});
  history.add(0.2, {-kPi + 0.1, 0.0});  // 0.2 rad on, across the seam
  const auto pose = history.at(0.1);
  ASSERT_TRUE(pose.has_value());
  EXPECT_NEAR(std::abs(std::remainder(pose->yaw_rad - kPi, 2 * kPi)), 0.0, 1e-12);
}

TEST(HeadPoseHistory, RefusesUnusableOptions) {
  EXPECT_THROW(HeadPoseHistory({.capacity = 1}), std::invalid_argument);
  EXPECT_THROW(HeadPoseHistory({.capacity = 8, .max_age_s = 0.0}), std::invalid_argument);
  EXPECT_THROW(HeadPoseHistory({.capacity = 8, .max_age_s = std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace earshot
