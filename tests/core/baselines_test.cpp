// Each classical baseline on noiseless anechoic far-field signals built from the
// geometry: one source within 2 degrees, two uncorrelated sources 90 degrees apart
// within 5 degrees each.

#include <gtest/gtest.h>

#include <array>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "earshot/core/baselines.hpp"
#include "earshot/core/doa_coding.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Independent white noise on every microphone: the noise-only recording GEVD-MUSIC
// whitens, also added faintly to its test signals.
std::vector<float> sensor_noise(std::size_t samples, std::uint32_t seed, float amplitude) {
  return testing::white_noise(samples * 4, seed, amplitude);
}

std::unique_ptr<Localizer> make(BaselineMethod method) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  if (method != BaselineMethod::gevd_music) return make_baseline(method, pepper);
  SpatialCovarianceEstimator estimator(CovarianceConfig{}, 4);
  std::vector<CovarianceMatrix> noise;
  estimator.estimate_long_term(sensor_noise(48000, 99u, 1e-4f), noise);
  return make_baseline(method, pepper, {}, noise);
}

std::vector<Prediction> predictions(Localizer& localizer, const std::vector<float>& frame) {
  std::vector<float> scores(kAzimuthBins);
  localizer.localize(frame, scores);
  for (float s : scores) EXPECT_TRUE(s >= 0.0f && s <= 1.0f + 1e-5f) << s;
  DecodeOptions all;
  all.threshold = 0.0f;
  std::array<Prediction, 10> found{};
  const std::size_t n = decode_likelihood(scores, all, found);
  return {found.begin(), found.begin() + static_cast<std::ptrdiff_t>(n)};
}

void add(std::vector<float>& signal, const std::vector<float>& other) {
  for (std::size_t i = 0; i < signal.size(); ++i) signal[i] += other[i];
}

class Baseline : public ::testing::TestWithParam<BaselineMethod> {};

}  // namespace

void PrintTo(BaselineMethod method, std::ostream* os) { *os << to_string(method); }

namespace {

TEST_P(Baseline, FindsOneFarFieldSourceWithinTwoDegrees) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  std::unique_ptr<Localizer> localizer = make(GetParam());
  for (double azimuth : {-150.0, -60.0, 0.0, 45.0, 120.0, 180.0}) {
    std::vector<float> frame =
        testing::plane_wave(pepper, direction_from_angles(azimuth * kDeg, 0.0), 7u);
    add(frame, sensor_noise(8192, 11u, 1e-6f));
    const std::vector<Prediction> found = predictions(*localizer, frame);
    ASSERT_FALSE(found.empty()) << azimuth;
    EXPECT_LE(angular_distance_deg(found[0].azimuth_deg, azimuth), 2.0)
        << localizer->name() << ": source at " << azimuth << ", found " << found[0].azimuth_deg;
  }
}

TEST_P(Baseline, FindsTwoUncorrelatedSources90DegreesApart) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  std::unique_ptr<Localizer> localizer = make(GetParam());
  for (const auto& [first, second] : {std::pair{30.0, 120.0}, std::pair{-100.0, 170.0}}) {
    std::vector<float> frame =
        testing::plane_wave(pepper, direction_from_angles(first * kDeg, 0.0), 21u, 8192, 0);
    add(frame,
        testing::plane_wave(pepper, direction_from_angles(second * kDeg, 0.0), 22u, 8192, 1));
    add(frame, sensor_noise(8192, 12u, 1e-6f));
    const std::vector<Prediction> found = predictions(*localizer, frame);
    ASSERT_GE(found.size(), 2u) << localizer->name();
    for (double truth : {first, second}) {
      const double error = std::min(angular_distance_deg(found[0].azimuth_deg, truth),
                                    angular_distance_deg(found[1].azimuth_deg, truth));
      EXPECT_LE(error, 5.0) << localizer->name() << ": source at " << truth << ", found "
                            << found[0].azimuth_deg << " and " << found[1].azimuth_deg;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllFive, Baseline,
                         ::testing::Values(BaselineMethod::srp_phat, BaselineMethod::srp_nonlin,
                                           BaselineMethod::mvdr_snr, BaselineMethod::sevd_music,
                                           BaselineMethod::gevd_music),
                         [](const auto& param_info) {
                           std::string name = to_string(param_info.param);
                           for (char& ch : name) ch = ch == '-' ? '_' : ch;
                           return name;
                         });

// A loud directional noise (the head fan, behind the array) over a weaker source:
// GEVD-MUSIC, given a recording of that noise field, must whiten it away and find the
// source; SEVD-MUSIC, which assumes white noise, finds the fan.
TEST(Baselines, GevdWhitensADirectionalNoiseSevdDoesNot) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const Vec3 fan = direction_from_angles(180.0 * kDeg, 0.0);
  std::vector<float> noise_only = testing::plane_wave(pepper, fan, 31u, 48000, -1, 3e-3f);
  add(noise_only, sensor_noise(48000, 32u, 1e-6f));
  SpatialCovarianceEstimator estimator(CovarianceConfig{}, 4);
  std::vector<CovarianceMatrix> noise;
  estimator.estimate_long_term(noise_only, noise);

  std::vector<float> frame =
      testing::plane_wave(pepper, direction_from_angles(45.0 * kDeg, 0.0), 33u, 8192, -1, 1e-3f);
  add(frame, testing::plane_wave(pepper, fan, 34u, 8192, -1, 3e-3f));
  add(frame, sensor_noise(8192, 35u, 1e-6f));

  auto gevd = make_baseline(BaselineMethod::gevd_music, pepper, {}, noise);
  const std::vector<Prediction> whitened = predictions(*gevd, frame);
  ASSERT_FALSE(whitened.empty());
  EXPECT_LE(angular_distance_deg(whitened[0].azimuth_deg, 45.0), 2.0) << whitened[0].azimuth_deg;
  auto sevd = make_baseline(BaselineMethod::sevd_music, pepper);
  const std::vector<Prediction> plain = predictions(*sevd, frame);
  ASSERT_FALSE(plain.empty());
  EXPECT_LE(angular_distance_deg(plain[0].azimuth_deg, 180.0), 2.0) << plain[0].azimuth_deg;
}

TEST(Baselines, GevdRefusesWithoutNoiseAndNamesParse) {
  EXPECT_THROW(make_baseline(BaselineMethod::gevd_music, ArrayGeometry::pepper()),
               std::invalid_argument);
  for (const std::string& name : baseline_names()) {
    EXPECT_EQ(to_string(baseline_from_string(name)), name);
  }
  EXPECT_THROW(baseline_from_string("beamformit"), std::invalid_argument);
}

TEST(SpatialCovariance, SevenBlocksAndHermitian) {
  const CovarianceConfig config;
  EXPECT_EQ(config.first_bin(), 5u);   // 100 Hz * 2048 / 48000 = 4.3
  EXPECT_EQ(config.last_bin(), 341u);  // 8000 Hz * 2048 / 48000 = 341.3
  SpatialCovarianceEstimator estimator(config, 4);
  std::vector<CovarianceMatrix> r;
  estimator.estimate(sensor_noise(8192, 5u, 0.1f), r);
  ASSERT_EQ(r.size(), 337u);
  for (const CovarianceMatrix& m : r) {
    EXPECT_LT((m - m.adjoint()).norm(), 1e-5f * m.norm());
    for (Eigen::Index i = 0; i < 4; ++i) EXPECT_GT(m(i, i).real(), 0.0f);
  }
}

}  // namespace
}  // namespace earshot
