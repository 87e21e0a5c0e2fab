#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_extractor.hpp"

namespace earshot {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(ArrayGeometry, PepperMatchesDesignTable) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  ASSERT_EQ(pepper.size(), 4u);
  EXPECT_DOUBLE_EQ(pepper.microphone(0).position.x, -0.0267);
  EXPECT_DOUBLE_EQ(pepper.microphone(0).position.y, +0.0343);
  EXPECT_DOUBLE_EQ(pepper.microphone(3).position.x, +0.0313);
  EXPECT_DOUBLE_EQ(pepper.microphone(3).position.y, -0.0343);
  // docs/DESIGN.md: the centroid sits at x = +2.3 mm.
  EXPECT_NEAR(pepper.centroid().x, 0.0023, 1e-12);
  EXPECT_NEAR(pepper.centroid().y, 0.0, 1e-12);
  for (const Microphone& mic : pepper.microphones()) {
    ASSERT_TRUE(mic.look.has_value());
    EXPECT_DOUBLE_EQ(mic.look->x, 1.0);
  }
}

TEST(ArrayGeometry, PairsAreLexicographic) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const auto& pairs = pepper.pairs();
  const std::size_t expected[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  ASSERT_EQ(pairs.size(), 6u);
  for (std::size_t p = 0; p < 6; ++p) {
    EXPECT_EQ(pairs[p].i, expected[p][0]);
    EXPECT_EQ(pairs[p].j, expected[p][1]);
  }
}

TEST(ArrayGeometry, FarFieldTdoaSignAndSize) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const double c = 343.0;
  // From straight ahead the front microphones (2, 3) hear first: for pair (0, 2) the
  // sound reaches j = 2 5.8 cm / c *earlier*, a negative delay.
  const Vec3 front = direction_from_angles(0.0, 0.0);
  EXPECT_NEAR(pepper.far_field_tdoa({0, 2}, front, c), -0.058 / c, 1e-12);
  EXPECT_NEAR(pepper.far_field_tdoa({0, 1}, front, c), 0.0, 1e-12);
  // From the left (+y, azimuth +90 deg) microphone 0 (y > 0) hears before 1.
  const Vec3 left = direction_from_angles(90.0 * kDeg, 0.0);
  EXPECT_NEAR(pepper.far_field_tdoa({0, 1}, left, c), +0.0686 / c, 1e-12);
  // Straight above every microphone of this planar array hears at once.
  const Vec3 up = direction_from_angles(0.0, 90.0 * kDeg);
  for (const MicPair& pair : pepper.pairs()) {
    EXPECT_NEAR(pepper.far_field_tdoa(pair, up, c), 0.0, 1e-12);
  }
}

TEST(ArrayGeometry, DirectionFromAnglesFollowsRep103) {
  const Vec3 v = direction_from_angles(30.0 * kDeg, 20.0 * kDeg);
  EXPECT_NEAR(std::atan2(v.y, v.x), 30.0 * kDeg, 1e-12);
  EXPECT_NEAR(std::asin(v.z), 20.0 * kDeg, 1e-12);
  EXPECT_NEAR(dot(v, v), 1.0, 1e-12);
}

TEST(ArrayGeometry, RejectsBadArrays) {
  EXPECT_THROW(ArrayGeometry("one", {{{0, 0, 0}, {}}}), std::invalid_argument);
  EXPECT_THROW(ArrayGeometry("same", {{{0, 0, 0}, {}}, {{0, 0, 0}, {}}}), std::invalid_argument);
  EXPECT_THROW(ArrayGeometry("look", {{{0, 0, 0}, Vec3{2, 0, 0}}, {{1, 0, 0}, {}}}),
               std::invalid_argument);
  EXPECT_THROW(ArrayGeometry("nan", {{{NAN, 0, 0}, {}}, {{1, 0, 0}, {}}}), std::invalid_argument);
}

// Pepper's positions written in millimetres as if metres: 69 m apart is no robot's array.
// Refused with the numbers (it was used as it was, every delay meaningless).
TEST(ArrayGeometry, RejectsAnApertureNoRobotHas) {
  std::vector<Microphone> millimetres;
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  for (const Microphone& mic : pepper.microphones()) {
    const Vec3& p = mic.position;
    millimetres.push_back({{p.x * 1000.0, p.y * 1000.0, p.z * 1000.0}, mic.look});
  }
  try {
    (void)ArrayGeometry("mm", millimetres);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("array 'mm': microphones 0 and 1 are "));
    EXPECT_THAT(e.what(), ::testing::HasSubstr(" m apart, more than 2 m: positions are in metres"));
  }
  EXPECT_NO_THROW(ArrayGeometry("2m", {{{0, 0, 0}, {}}, {{1.99, 0, 0}, {}}}));
}

// The features' delay window (+-25 samples at 48 kHz: 0.179 m at 343 m/s) must hold every
// pair's largest delay: 0.30 m is 42 samples, refused with the numbers; 0.17 m fits.
TEST(ArrayGeometry, TheFeaturesRefuseAnArrayWiderThanTheirDelayWindow) {
  const ArrayGeometry wide("wide", {{{0, 0, 0}, {}}, {{0.30, 0, 0}, {}}});
  try {
    FeatureExtractor extractor(wide, FeatureConfig{}, FeatureKind::gccfb);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "array 'wide': microphones 0 and 1 are 0.300 m apart, a delay of up to 42.0 "
                 "samples at 48000 Hz; the features cover +-25 samples (0.179 m at 343 m/s)");
  }
  const ArrayGeometry fits("fits", {{{0, 0, 0}, {}}, {{0.17, 0, 0}, {}}});
  EXPECT_NO_THROW(FeatureExtractor(fits, FeatureConfig{}, FeatureKind::gcc_phat));
  EXPECT_NO_THROW(FeatureExtractor(ArrayGeometry::pepper(), FeatureConfig{}, FeatureKind::gccfb));
}

}  // namespace
}  // namespace earshot
