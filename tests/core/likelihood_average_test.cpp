// The average of a frame's likelihood map with those of the frames before it: the mean
// of hand-made maps, the frames at a start and after clear(), the ring when full, and
// the earlier maps turned by the head's yaw and pitch into the head's frame of now,
// against the geometry of core/head_pose.hpp worked by hand.

#include "earshot/core/likelihood_average.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "earshot/core/doa_coding.hpp"

namespace earshot {
namespace {

using Map = std::array<float, kAzimuthBins>;

Map filled(float value) {
  Map map;
  map.fill(value);
  return map;
}

Map peak_at(std::size_t bin, float value) {
  Map map = filled(0.0f);
  map[bin] = value;
  return map;
}

HeadPose yaw_deg(double yaw) { return {yaw * std::numbers::pi / 180.0, 0.0}; }

TEST(LikelihoodAverage, OneFrameLeavesEveryMapAsItIs) {
  LikelihoodAverage average(1);
  Map map = peak_at(7, 0.625f);
  for (int k = 0; k < 3; ++k) {
    average.add(map, std::nullopt);
    EXPECT_EQ(map, peak_at(7, 0.625f));
  }
  EXPECT_EQ(average.size(), 0u);
}

TEST(LikelihoodAverage, TheMeanOfThisFrameAndTheOnesBeforeFewerAtTheStart) {
  LikelihoodAverage average(3);
  Map a = filled(0.3f), b = filled(0.6f), c = filled(0.9f), d = filled(0.0f);
  average.add(a, std::nullopt);  // alone: itself
  EXPECT_FLOAT_EQ(a[0], 0.3f);
  average.add(b, std::nullopt);  // (0.3 + 0.6) / 2
  EXPECT_FLOAT_EQ(b[100], 0.45f);
  average.add(c, std::nullopt);  // (0.3 + 0.6 + 0.9) / 3
  EXPECT_FLOAT_EQ(c[359], 0.6f);
  average.add(d, std::nullopt);  // the first one has left: (0.6 + 0.9 + 0) / 3
  EXPECT_FLOAT_EQ(d[0], 0.5f);
  EXPECT_EQ(average.size(), 2u);
  // The maps kept are those heard, not the averages written back.
  Map e = filled(0.0f);
  average.add(e, std::nullopt);  // (0.9 + 0 + 0) / 3
  EXPECT_FLOAT_EQ(e[5], 0.3f);
}

TEST(LikelihoodAverage, ASpeakerWhoStaysAddsUpAndAOneFramePeakFades) {
  LikelihoodAverage average(3);
  Map first = peak_at(40, 0.9f);
  average.add(first, std::nullopt);
  Map second = peak_at(40, 0.8f);
  second[200] = 0.6f;  // a phantom, this frame only
  average.add(second, std::nullopt);
  Map third = peak_at(40, 0.7f);
  average.add(third, std::nullopt);
  EXPECT_FLOAT_EQ(third[40], 0.8f);
  EXPECT_FLOAT_EQ(third[200], 0.2f);  // below any threshold a model chose
}

TEST(LikelihoodAverage, ClearForgetsTheFramesBefore) {
  LikelihoodAverage average(4);
  Map a = filled(1.0f);
  average.add(a, std::nullopt);
  average.add(a, std::nullopt);
  average.clear();
  EXPECT_EQ(average.size(), 0u);
  Map b = filled(0.25f);
  average.add(b, std::nullopt);
  EXPECT_FLOAT_EQ(b[0], 0.25f);
}

TEST(LikelihoodAverage, TheHeadsYawTurnsTheEarlierMaps) {
  // A speaker at base azimuth 30: with the head at yaw 0 heard at bin 30, after the head
  // turned 10 degrees to the left at bin 20. Averaged in the head's frame of now, both
  // peaks fall on bin 20.
  LikelihoodAverage average(2);
  Map before = peak_at(30, 1.0f);
  average.add(before, yaw_deg(0.0));
  Map now = peak_at(20, 0.5f);
  average.add(now, yaw_deg(10.0));
  EXPECT_NEAR(now[20], 0.75f, 1e-6f);
  EXPECT_NEAR(now[30], 0.0f, 1e-6f);
  // Without turning, the earlier peak would have stayed at bin 30.
  LikelihoodAverage unturned(2);
  Map a = peak_at(30, 1.0f), b = peak_at(20, 0.5f);
  unturned.add(a, std::nullopt);
  unturned.add(b, std::nullopt);
  EXPECT_FLOAT_EQ(b[30], 0.5f);
}

TEST(LikelihoodAverage, AFractionOfABinIsReadBetweenTheBinsAndAcrossZero) {
  // The head turned 0.25 degrees to the right: bin b now looks where bin b - 0.25 was.
  LikelihoodAverage average(2);
  Map before = filled(0.0f);
  before[0] = 1.0f;  // the earlier map: 1 at bin 0, 0.5 at bin 359
  before[359] = 0.5f;
  average.add(before, yaw_deg(0.0));
  Map now = filled(0.0f);
  average.add(now, yaw_deg(-0.25));
  // Bin 0 reads 0.25 of bin 359 and 0.75 of bin 0; bin 1 reads 0.25 of bin 0.
  EXPECT_NEAR(now[0], (0.25 * 0.5 + 0.75 * 1.0) / 2, 1e-6);
  EXPECT_NEAR(now[1], (0.25 * 1.0) / 2, 1e-6);
  EXPECT_NEAR(now[359], (0.75 * 0.5) / 2, 1e-6);
}

TEST(LikelihoodAverage, APitchedHeadsMapIsReadWhereItHeardTheSpeaker) {
  // A head pitched 60 degrees hears a level speaker at base azimuth 45 at atan(tan 45 /
  // cos 60) = atan 2 = 63.435 degrees. The earlier map is a ramp (value = its bin), so
  // after the head came level, bin 45 reads the ramp at 63.435.
  LikelihoodAverage average(2);
  Map ramp;
  for (std::size_t b = 0; b < kAzimuthBins; ++b) ramp[b] = static_cast<float>(b) / 360.0f;
  average.add(ramp, HeadPose{0.0, 60.0 * std::numbers::pi / 180.0});
  Map now = filled(0.0f);
  average.add(now, HeadPose{0.0, 0.0});
  const double heard = std::atan(2.0) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(now[45], heard / 360.0 / 2, 1e-5);
  EXPECT_NEAR(now[90], 90.0 / 360.0 / 2, 1e-5);  // the side: pitch changes nothing
}

TEST(LikelihoodAverage, ALevelHeadsShiftIsTheGeneralTurnsWithoutPitch) {
  // The shift a level head takes, and the per-bin turn through head_pose.hpp a pitched
  // one takes, agree as the pitch goes to zero (a random map, yaws of any size).
  Map random;
  unsigned state = 12345;
  for (float& v : random)
    v = static_cast<float>((state = state * 1103515245u + 12345u) >> 16 & 1023u) / 1024.0f;
  for (const double turn : {-170.0, -33.3, 0.7, 91.0}) {
    LikelihoodAverage level(2), nearly(2);
    Map a = random, b = random;
    level.add(a, yaw_deg(10.0));
    nearly.add(b, HeadPose{10.0 * std::numbers::pi / 180.0, 1e-9});
    Map now_level = filled(0.0f), now_nearly = filled(0.0f);
    level.add(now_level, yaw_deg(10.0 + turn));
    nearly.add(now_nearly, yaw_deg(10.0 + turn));
    for (std::size_t bin = 0; bin < kAzimuthBins; ++bin)
      ASSERT_NEAR(now_level[bin], now_nearly[bin], 1e-5f) << "turn " << turn << " bin " << bin;
  }
}

TEST(LikelihoodAverage, AMapWithAPoseIsNotAveragedWithOneWithout) {
  LikelihoodAverage average(3);
  Map a = filled(1.0f);
  average.add(a, std::nullopt);
  Map b = filled(0.0f);
  average.add(b, yaw_deg(0.0));  // the pose came: the earlier map is forgotten
  EXPECT_FLOAT_EQ(b[0], 0.0f);
  Map c = filled(0.5f);
  average.add(c, std::nullopt);  // and went
  EXPECT_FLOAT_EQ(c[0], 0.5f);
  EXPECT_EQ(average.size(), 1u);
}

TEST(LikelihoodAverage, RefusesALengthOutOfRangeAndAMapOfAnotherSize) {
  EXPECT_THROW(LikelihoodAverage{0}, std::invalid_argument);
  EXPECT_THROW(LikelihoodAverage{kMaxAverageFrames + 1}, std::invalid_argument);
  EXPECT_NO_THROW(LikelihoodAverage{kMaxAverageFrames});
  EXPECT_NE(average_frames_error(0), nullptr);
  EXPECT_EQ(average_frames_error(3), nullptr);
  LikelihoodAverage average(2);
  std::vector<float> short_map(359, 0.0f);
  EXPECT_THROW(average.add(short_map, std::nullopt), std::invalid_argument);
}

}  // namespace
}  // namespace earshot
