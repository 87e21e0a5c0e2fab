// The simulated scene: the placed array's frames, rendering through the room with the
// array turned, ego-noise and diffuse noise statistics, and mixing at an exact SNR.

#include "earshot/sim/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "earshot/core/baselines.hpp"
#include "earshot/core/doa_coding.hpp"
#include "earshot/core/feature_extractor.hpp"
#include "support/test_support.hpp"

namespace earshot::sim {
namespace {

constexpr double kFs = 48000.0;
constexpr double kDeg = std::numbers::pi / 180.0;

Room anechoic(Vec3 size) {
  Room room{size, {}};
  room.absorption.fill(1.0);
  return room;
}

TEST(Scene, APlacedArraySeesDirectionsInItsOwnFrame) {
  const PlacedArray placed(ArrayGeometry::pepper(), {3.0, 2.5, 1.2}, 70.0 * kDeg);
  const Vec3 in_array_frame{1.5 * std::cos(10 * kDeg) * std::cos(30 * kDeg),
                            1.5 * std::cos(10 * kDeg) * std::sin(30 * kDeg),
                            1.5 * std::sin(10 * kDeg)};
  const Vec3 room_point = placed.to_room(in_array_frame);
  // Turned by 70 degrees, the source is at 100 degrees in the room.
  EXPECT_NEAR(std::atan2(room_point.y - 2.5, room_point.x - 3.0) / kDeg, 100.0, 1e-9);
  const auto d = placed.direction_of(room_point);
  EXPECT_NEAR(d.azimuth_deg, 30.0, 1e-9);
  EXPECT_NEAR(d.elevation_deg, 10.0, 1e-9);
  EXPECT_NEAR(d.distance_m, 1.5, 1e-12);
  // Straight behind is +180, never -180.
  EXPECT_EQ(placed.direction_of(placed.to_room({-1, 0, 0})).azimuth_deg, 180.0);
}

TEST(Scene, ATurnedArrayMeasuresTheTdoaOfItsOwnFrame) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const PlacedArray placed(pepper, {20, 20, 5}, -125.0 * kDeg);
  const double azimuth = 40 * kDeg, elevation = -0.1;
  const Vec3 toward = direction_from_angles(azimuth, elevation);
  const Vec3 source = placed.to_room({12 * toward.x, 12 * toward.y, 12 * toward.z});
  RirOptions options;
  options.length = 4096;
  const std::vector<float> dry = testing::white_noise(20000, 5);
  std::mt19937_64 rng(1);
  const std::vector<float> wet = render_in_room(anechoic({40, 40, 20}), placed, Directivity::omni(),
                                                source, dry, 0, 20000, rng, options);
  const FeatureConfig config;
  FeatureExtractor extractor(pepper, config, FeatureKind::gcc_phat);
  std::vector<float> gcc(extractor.output_size());
  extractor.compute(
      std::span<const float>(wet).subspan(8000 * pepper.size(), config.window * pepper.size()),
      gcc);
  for (std::size_t p = 0; p < pepper.pairs().size(); ++p) {
    const double tdoa = pepper.far_field_tdoa(pepper.pairs()[p], toward, 343.0) * kFs;
    const std::size_t lag =
        testing::argmax(gcc.data() + p * config.delay_count(), config.delay_count());
    EXPECT_NEAR(static_cast<double>(lag) - config.max_delay, tdoa, 1.0) << "pair " << p;
  }
}

TEST(Scene, AStillSceneRendersBlockByBlockAsAtOnce) {
  // The cross-fade windows sum to one: with nothing moving, the blocks add up to the
  // one-shot render (images only: no random tail to differ).
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  Room room{{5, 4, 3}, {}};
  room.absorption.fill(0.5);
  RirOptions options;
  options.late_tail_after_db = 0;
  options.length = 3000;
  const Vec3 at{2.5, 2.0, 1.2}, source{3.8, 2.7, 1.5};
  const double yaw = 0.3;
  const std::vector<float> dry = testing::white_noise(30000, 3);
  std::mt19937_64 rng_once(1), rng_blocks(1);
  const std::vector<float> once =
      render_in_room(room, PlacedArray(pepper, at, yaw), Directivity::cardioid(), source, dry, 1234,
                     40000, rng_once, options);
  const std::vector<float> blocks = render_moving_in_room(
      room, pepper, at, Directivity::cardioid(),
      [&](double) {
        return ScenePose{source, yaw};
      },
      dry, 1234, 40000, rng_blocks, 1000, options);
  ASSERT_EQ(blocks.size(), once.size());
  float peak = 0, worst = 0;
  for (std::size_t k = 0; k < once.size(); ++k) {
    peak = std::max(peak, std::abs(once[k]));
    worst = std::max(worst, std::abs(once[k] - blocks[k]));
  }
  EXPECT_GT(peak, 0.1f);
  EXPECT_LT(worst, 1e-5f * peak);
}

TEST(Scene, AHeadTurningPastAStillSourceHearsItMoveTheOtherWay) {
  // Anechoic: a source 3 m straight ahead of the base while the head turns left at
  // 60 deg/s; in each frame the array hears it at minus the head's yaw at the frame's middle.
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const Vec3 at{20, 20, 5};
  const double base_yaw = 0.4;
  const Vec3 source{at.x + 3 * std::cos(base_yaw), at.y + 3 * std::sin(base_yaw), at.z};
  const auto head_yaw = [](double t_s) { return 60.0 * kDeg * t_s; };
  RirOptions options;
  options.length = 2048;
  const std::size_t length = 72000;  // 1.5 s
  const std::vector<float> dry = testing::white_noise(length, 11);
  std::mt19937_64 rng(2);
  const std::vector<float> wet = render_moving_in_room(
      anechoic({40, 40, 10}), pepper, at, Directivity::omni(),
      [&](double sample) {
        return ScenePose{source, base_yaw + head_yaw(sample / kFs)};
      },
      dry, 0, length, rng, 960, options);
  const FeatureConfig config;
  auto srp = make_baseline(BaselineMethod::srp_phat, pepper);
  std::vector<float> scores(kAzimuthBins);
  int frames = 0;
  for (std::size_t start = 0; start + config.window <= length; start += config.hop) {
    srp->localize({wet.data() + start * pepper.size(), config.window * pepper.size()}, scores);
    const double heard = static_cast<double>(testing::argmax(scores.data(), scores.size()));
    const double middle_s =
        (static_cast<double>(start) + 0.5 * static_cast<double>(config.window - 1)) / kFs;
    EXPECT_LE(angular_distance_deg(heard, -head_yaw(middle_s) / kDeg), 3.0)
        << "frame at " << middle_s << " s";
    ++frames;
  }
  EXPECT_EQ(frames, 16);
}

TEST(Scene, MicrophonesLookWhereTheArrayLooks) {
  // Pepper's microphones look forward: a source behind the turned robot is attenuated
  // by the cardioid pattern, one in front is not.
  const PlacedArray placed(ArrayGeometry::pepper(), {10, 10, 2}, 90.0 * kDeg);
  RirOptions options;
  options.highpass_hz = 0;
  options.length = 2048;
  const std::vector<float> impulse = {1.0f};
  std::mt19937_64 rng(1);
  auto gain = [&](const Vec3& array_point) {
    const auto wet = render_in_room(anechoic({20, 20, 10}), placed, Directivity::cardioid(),
                                    placed.to_room(array_point), impulse, 0, 2048, rng, options);
    double area = 0;
    for (std::size_t t = 0; t < 2048; ++t) area += wet[t * 4];
    return area;
  };
  const double front = gain({2, 0, 0}), behind = gain({-2, 0, 0});
  EXPECT_GT(front, 0.4);  // ~1/2 m
  EXPECT_LT(std::abs(behind), 0.1 * front);
}

TEST(Scene, FanNoiseHasUnitRmsAndAHumInItsRange) {
  std::mt19937_64 rng(42);
  const std::size_t n = 1 << 14;
  const std::vector<float> fan = fan_noise(n, kFs, {}, rng);
  double power = 0;
  for (float v : fan) power += static_cast<double>(v) * v;
  EXPECT_NEAR(power / static_cast<double>(n), 1.0, 1e-6);
  // The strongest line below 300 Hz is the hum's fundamental, within 90-250 Hz.
  double best = 0, best_hz = 0;
  for (double hz = 40; hz < 300; hz += kFs / static_cast<double>(n)) {
    std::complex<double> x = 0;
    for (std::size_t t = 0; t < n; ++t) {
      x += static_cast<double>(fan[t]) *
           std::polar(1.0, -2 * std::numbers::pi * hz * static_cast<double>(t) / kFs);
    }
    if (std::abs(x) > best) {
      best = std::abs(x);
      best_hz = hz;
    }
  }
  EXPECT_GE(best_hz, 89.0);
  EXPECT_LE(best_hz, 251.0);
  std::mt19937_64 again(42), other(43);
  EXPECT_EQ(fan_noise(n, kFs, {}, again), fan);
  EXPECT_NE(fan_noise(n, kFs, {}, other), fan);
}

// Welch estimate of the coherence of channels a and b of `x` at `hz`.
double coherence(const std::vector<float>& x, std::size_t channels, std::size_t a, std::size_t b,
                 double hz) {
  const std::size_t block = 256, n = x.size() / channels;
  std::complex<double> cross = 0;
  double p0 = 0, p1 = 0;
  for (std::size_t start = 0; start + block <= n; start += block) {
    std::complex<double> u = 0, v = 0;
    for (std::size_t t = 0; t < block; ++t) {
      const double tt = static_cast<double>(t);
      const double w = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * tt / static_cast<double>(block));
      const auto e = std::polar(w, -2 * std::numbers::pi * hz * tt / kFs);
      u += static_cast<double>(x[(start + t) * channels + a]) * e;
      v += static_cast<double>(x[(start + t) * channels + b]) * e;
    }
    cross += u * std::conj(v);
    p0 += std::norm(u);
    p1 += std::norm(v);
  }
  return cross.real() / std::sqrt(p0 * p1);
}

double sinc_coherence(double hz, double d) {
  const double kd = 2 * std::numbers::pi * hz / 343.0 * d;
  return std::sin(kd) / kd;
}

TEST(Scene, DiffuseNoiseHasTheSphericalCoherence) {
  // Between two microphones d apart, spherically isotropic noise has coherence
  // sin(k d) / (k d) (Cook et al., 1955), whatever else it is.
  const ArrayGeometry pair("pair", {{{0, 0, 0}, std::nullopt}, {{0.1, 0, 0}, std::nullopt}});
  std::mt19937_64 rng(7);
  const std::size_t n = 1 << 18;  // 1024 blocks of 256: the estimate's spread is ~0.03
  const std::vector<float> x = diffuse_noise(pair, n, kFs, rng);
  EXPECT_NEAR(mean_power(x, 2), 1.0, 0.05);
  for (const double hz : {500.0, 1500.0, 3000.0}) {
    EXPECT_NEAR(coherence(x, 2, 0, 1, hz), sinc_coherence(hz, 0.1), 0.08) << hz << " Hz";
  }
  // Every pair of Pepper's four microphones at once (5.8, 6.9 and 9.0 cm apart).
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const std::vector<float> y = diffuse_noise(pepper, n, kFs, rng);
  EXPECT_NEAR(mean_power(y, 4), 1.0, 0.05);
  for (const MicPair& p : pepper.pairs()) {
    const Vec3 d = pepper.microphone(p.i).position - pepper.microphone(p.j).position;
    for (const double hz : {1000.0, 3000.0, 6000.0}) {
      EXPECT_NEAR(coherence(y, 4, p.i, p.j, hz), sinc_coherence(hz, std::sqrt(dot(d, d))), 0.08)
          << "pair " << p.i << "-" << p.j << ", " << hz << " Hz";
    }
  }
}

TEST(Scene, MixingReachesTheRequestedSnr) {
  std::mt19937_64 rng(3);
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const std::size_t n = 48000;
  std::vector<float> speech = testing::white_noise(n * 4, 9, 0.2f);
  std::vector<std::uint8_t> active(n, 0);
  for (std::size_t t = 0; t < n; ++t) {
    active[t] = (t / 4800) % 2;  // speech in every other 100 ms
    if (!active[t]) {
      for (std::size_t m = 0; m < 4; ++m) speech[t * 4 + m] = 0;
    }
  }
  const std::vector<float> noise = diffuse_noise(pepper, n, kFs, rng);
  for (const double snr : {-5.0, 0.0, 7.5, 20.0}) {
    const double g = noise_gain_for_snr(speech, noise, 4, snr, active);
    // Achieved SNR, measured independently over the active frames.
    double ps = 0, pn = 0;
    for (std::size_t t = 0; t < n; ++t) {
      if (!active[t]) continue;
      for (std::size_t m = 0; m < 4; ++m) {
        ps += static_cast<double>(speech[t * 4 + m]) * speech[t * 4 + m];
        pn += g * g * static_cast<double>(noise[t * 4 + m]) * noise[t * 4 + m];
      }
    }
    EXPECT_NEAR(10 * std::log10(ps / pn), snr, 0.5) << snr;
  }
  EXPECT_THROW(noise_gain_for_snr(std::vector<float>(8, 0.0f), std::vector<float>(8, 1.0f), 4, 0),
               std::invalid_argument);
}

}  // namespace
}  // namespace earshot::sim
