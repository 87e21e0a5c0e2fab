// Likelihood coding against values computed by hand from o_i = max_j exp(-d^2/sigma^2).

#include <gtest/gtest.h>

#include <cstdio>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "earshot/core/doa_coding.hpp"

namespace earshot {
namespace {

std::vector<float> encode(std::vector<double> azimuths) {
  std::vector<float> out(kAzimuthBins, -1.0f);
  encode_likelihood(azimuths, out);
  return out;
}

std::vector<Prediction> decode(const std::vector<float>& likelihood, DecodeOptions options = {}) {
  std::array<Prediction, 16> buffer{};
  const std::size_t n = decode_likelihood(likelihood, options, buffer);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n)};
}

TEST(AngularDistance, WrapsAroundTheCircle) {
  EXPECT_DOUBLE_EQ(angular_distance_deg(170.0, -170.0), 20.0);
  EXPECT_DOUBLE_EQ(angular_distance_deg(-90.0, 90.0), 180.0);
  EXPECT_DOUBLE_EQ(angular_distance_deg(359.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(angular_distance_deg(10.0, 10.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_azimuth_deg(180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrap_azimuth_deg(-180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrap_azimuth_deg(181.0), -179.0);
  EXPECT_DOUBLE_EQ(wrap_azimuth_deg(359.0), -1.0);
  EXPECT_DOUBLE_EQ(wrap_azimuth_deg(-541.0), 179.0);
}

TEST(AngularDistance, TenthsOfADegreeStayInTheHalfOpenRange) {
  // "%.1f" of -179.96 is "-180.0", outside (-180, 180]; rounded here it is 180.0.
  EXPECT_EQ(azimuth_to_tenths(-179.96), 180.0);
  EXPECT_EQ(azimuth_to_tenths(-179.94), -179.9);
  EXPECT_EQ(azimuth_to_tenths(179.96), 180.0);
  EXPECT_EQ(azimuth_to_tenths(-180.0), 180.0);
  EXPECT_EQ(azimuth_to_tenths(12.34), 12.3);
  EXPECT_EQ(azimuth_to_tenths(372.36), 12.4);
  char text[16];
  std::snprintf(text, sizeof text, "%.1f", azimuth_to_tenths(-179.96));
  EXPECT_STREQ(text, "180.0");
}

TEST(EncodeLikelihood, NoSourceIsAllZeros) {
  for (float v : encode({})) EXPECT_EQ(v, 0.0f);
}

TEST(EncodeLikelihood, OneSource) {
  const std::vector<float> o = encode({10.0});
  EXPECT_FLOAT_EQ(o[10], 1.0f);
  EXPECT_FLOAT_EQ(o[11], std::exp(-1.0f / 64.0f));
  EXPECT_FLOAT_EQ(o[18], std::exp(-1.0f));  // one sigma away
  EXPECT_FLOAT_EQ(o[2], std::exp(-1.0f));
  EXPECT_FLOAT_EQ(o[26], std::exp(-4.0f));  // two sigmas
  EXPECT_FLOAT_EQ(o[190], std::exp(-(180.0f * 180.0f) / 64.0f));
}

TEST(EncodeLikelihood, SourcesNearPlusMinus180) {
  // -178 deg is bin 182; 179.5 deg sits half-way between bins 179 and 180.
  const std::vector<float> o = encode({-178.0, 179.5});
  EXPECT_FLOAT_EQ(o[182], 1.0f);
  EXPECT_FLOAT_EQ(o[179], std::exp(-0.25f / 64.0f));
  EXPECT_FLOAT_EQ(o[180], std::exp(-0.25f / 64.0f));  // 0.5 from 179.5 beats 2 from -178
  EXPECT_FLOAT_EQ(o[175], std::exp(-(4.5f * 4.5f) / 64.0f));
  EXPECT_FLOAT_EQ(o[186], std::exp(-16.0f / 64.0f));
  // And -180 == 180 lands on bin 180.
  EXPECT_FLOAT_EQ(encode({-180.0})[180], 1.0f);
  EXPECT_FLOAT_EQ(encode({-1.0})[359], 1.0f);
}

TEST(EncodeLikelihood, TwoAndThreeSourcesTakeTheMaximum) {
  const std::vector<float> o = encode({0.0, 20.0});
  EXPECT_FLOAT_EQ(o[0], 1.0f);
  EXPECT_FLOAT_EQ(o[20], 1.0f);
  EXPECT_FLOAT_EQ(o[10], std::exp(-100.0f / 64.0f));  // equidistant
  EXPECT_FLOAT_EQ(o[12], std::exp(-64.0f / 64.0f));   // 8 from 20 beats 12 from 0
  const std::vector<float> three = encode({-120.0, 0.0, 120.0});
  EXPECT_FLOAT_EQ(three[240], 1.0f);
  EXPECT_FLOAT_EQ(three[120], 1.0f);
  EXPECT_FLOAT_EQ(three[60], std::exp(-3600.0f / 64.0f));
  EXPECT_FLOAT_EQ(three[5], std::exp(-25.0f / 64.0f));
}

TEST(DecodeLikelihood, RecoversSourcesBestFirst) {
  // Four sources of different strengths: o = max over j of a_j * code(theta_j).
  const double azimuths[4] = {45.0, -60.0, 150.0, -150.0};
  const float strengths[4] = {0.9f, 1.0f, 0.95f, 0.7f};
  std::vector<float> o(kAzimuthBins, 0.0f);
  for (int j = 0; j < 4; ++j) {
    const std::vector<float> code = encode({azimuths[j]});
    for (std::size_t i = 0; i < kAzimuthBins; ++i) o[i] = std::max(o[i], strengths[j] * code[i]);
  }
  const std::vector<Prediction> p = decode(o);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_DOUBLE_EQ(p[0].azimuth_deg, -60.0);
  EXPECT_FLOAT_EQ(p[0].score, 1.0f);
  EXPECT_DOUBLE_EQ(p[1].azimuth_deg, 150.0);
  EXPECT_DOUBLE_EQ(p[2].azimuth_deg, 45.0);
  EXPECT_FLOAT_EQ(p[2].score, 0.9f);
  EXPECT_DOUBLE_EQ(p[3].azimuth_deg, -150.0);
  EXPECT_EQ(p[3].bin, 210u);
}

TEST(DecodeLikelihood, ThresholdAndNoSource) {
  EXPECT_TRUE(decode(encode({})).empty());
  std::vector<float> o = encode({30.0});
  for (float& v : o) v *= 0.4f;
  EXPECT_TRUE(decode(o).empty());  // 0.4 < xi = 0.5
  DecodeOptions low;
  low.threshold = 0.3f;
  ASSERT_EQ(decode(o, low).size(), 1u);
  EXPECT_DOUBLE_EQ(decode(o, low)[0].azimuth_deg, 30.0);
}

TEST(DecodeLikelihood, SourcesCloserThanTheNeighbourhoodMerge) {
  // 10 and 15 deg: both bins are 1, within 8 deg of each other: one prediction, at the
  // lower bin. 10 and 19 deg (9 apart) stay two.
  const std::vector<Prediction> merged = decode(encode({10.0, 15.0}));
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_DOUBLE_EQ(merged[0].azimuth_deg, 10.0);
  EXPECT_EQ(decode(encode({10.0, 19.0})).size(), 2u);
}

TEST(DecodeLikelihood, NeighbourhoodWrapsAround) {
  std::vector<float> o(kAzimuthBins, 0.0f);
  o[359] = 0.8f;  // -1 deg
  o[3] = 0.9f;    // 4 deg away across 0
  o[180] = 0.6f;
  const std::vector<Prediction> p = decode(o);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].azimuth_deg, 3.0);
  EXPECT_DOUBLE_EQ(p[1].azimuth_deg, 180.0);
  // A plateau across 0 gives one prediction, at bin 0.
  std::vector<float> plateau(kAzimuthBins, 0.0f);
  plateau[358] = plateau[359] = plateau[0] = plateau[1] = 0.7f;
  const std::vector<Prediction> q = decode(plateau);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].bin, 0u);
}

TEST(DecodeLikelihood, ThresholdZeroListsAtMostTenLocalMaxima) {
  std::vector<float> o(kAzimuthBins, 0.0f);
  for (std::size_t i = 0; i < 360; i += 20) o[i] = 0.01f * static_cast<float>(i + 1);
  DecodeOptions all;
  all.threshold = 0.0f;
  const std::vector<Prediction> p = decode(o, all);
  ASSERT_EQ(p.size(), 10u);  // 18 maxima, the 10 best kept
  EXPECT_EQ(p[0].bin, 340u);
  EXPECT_EQ(p[9].bin, 160u);
  for (std::size_t k = 1; k < p.size(); ++k) EXPECT_GT(p[k - 1].score, p[k].score);
}

}  // namespace
}  // namespace earshot
