#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "earshot/core/array_geometry.hpp"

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

}  // namespace
}  // namespace earshot
