// The image-source room model against what geometry and acoustics say independently:
// exact fractional delays and 1/r, Schroeder-measured RT60 against the requested one,
// a cardioid's rejection from behind, and the geometric TDOA through our GCC-PHAT.

#include "earshot/sim/room_acoustics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "earshot/core/feature_extractor.hpp"
#include "earshot/sim/fft_convolution.hpp"
#include "support/test_support.hpp"

namespace earshot::sim {
namespace {

constexpr double kFs = 48000.0;
constexpr double kC = 343.0;

Room anechoic(Vec3 size) {
  Room room{size, {}};
  room.absorption.fill(1.0);  // nothing reflects: only the direct path
  return room;
}

// The response's DFT at `hz`: a pure delay of tau samples with gain g has
// g exp(-2 pi i hz tau / fs) in band, whatever the interpolator.
std::complex<double> response_at(const std::vector<float>& h, double hz) {
  std::complex<double> sum = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    sum += static_cast<double>(h[k]) *
           std::polar(1.0, -2 * std::numbers::pi * hz * static_cast<double>(k) / kFs);
  }
  return sum;
}

TEST(RoomAcoustics, AnechoicDirectPathArrivesAtTheExactDelayWithOneOverR) {
  const Room room = anechoic({20, 20, 10});
  Microphone mic{{5, 5, 2}, std::nullopt};
  RirOptions options;
  options.highpass_hz = 0;  // keep the pulse's shape exact
  options.length = 4096;
  for (const double distance : {0.5, 1.0, 1.7, 3.3}) {
    const Vec3 source{5 + distance * 0.6, 5 + distance * 0.8, 2};
    const std::vector<float> h = image_source_rir(room, source, mic, Directivity::omni(), options);
    const double delay = distance / kC * kFs;  // fractional samples
    for (const double hz : {500.0, 2000.0, 6000.0}) {
      const std::complex<double> x = response_at(h, hz);
      EXPECT_NEAR(std::abs(x), 1.0 / distance, 0.005 / distance)
          << distance << " m, " << hz << " Hz";
      // Phase error 0.005 rad at 6 kHz is 0.006 samples of delay.
      const double residual =
          std::arg(x * std::polar(1.0, 2 * std::numbers::pi * hz * delay / kFs));
      EXPECT_NEAR(residual, 0.0, 0.005) << distance << " m, " << hz << " Hz";
    }
  }
}

TEST(RoomAcoustics, AWholeSampleDelayIsASingleTap) {
  const Room room = anechoic({20, 20, 10});
  Microphone mic{{5, 5, 2}, std::nullopt};
  RirOptions options;
  options.highpass_hz = 0;
  options.length = 2048;
  // 343 m/s, 48 kHz: 100 samples is 0.714583 m.
  const double distance = 100.0 * kC / kFs;
  const auto h = image_source_rir(room, {5 + distance, 5, 2}, mic, Directivity::omni(), options);
  EXPECT_NEAR(h[100], 1.0 / distance, 1e-5);
  EXPECT_NEAR(h[99], 0.0, 1e-6);
  EXPECT_NEAR(h[101], 0.0, 1e-6);
}

TEST(RoomAcoustics, SchroederRt60MatchesTheRequestedOne) {
  const Vec3 size{6.0, 5.0, 3.0};
  const Vec3 source{4.2, 1.3, 1.6};
  const Microphone mic{{1.7, 3.1, 1.2}, std::nullopt};
  for (const double rt60 : {0.2, 0.4, 0.6, 0.8}) {
    Room room{size, {}};
    room.absorption.fill(sabine_absorption(size, rt60));
    EXPECT_NEAR(sabine_rt60(room), rt60, 1e-9);
    const auto h = image_source_rir(room, source, mic, Directivity::omni());
    EXPECT_GE(h.size(), static_cast<std::size_t>(rt60 * kFs));  // length follows RT60
    const double measured = schroeder_rt60(h, kFs);
    EXPECT_NEAR(measured, rt60, 0.2 * rt60) << "requested " << rt60 << " s";
  }
}

TEST(RoomAcoustics, ACardioidRejectsSoundFromBehind) {
  const Room room = anechoic({20, 20, 10});
  RirOptions options;
  options.highpass_hz = 0;
  options.length = 2048;
  const Microphone forward{{10, 10, 2}, Vec3{1, 0, 0}};
  auto gain_from = [&](const Directivity& pattern, Vec3 toward) {
    const Vec3 source{10 + toward.x, 10 + toward.y, 2 + toward.z};
    double area = 0;
    for (float v : image_source_rir(room, source, forward, pattern, options)) area += v;
    return area * 1.0;  // distance 1 m: the area is the directivity gain
  };
  const Directivity cardioid = Directivity::cardioid();
  EXPECT_NEAR(gain_from(cardioid, {1, 0, 0}), 1.0, 1e-3);   // on axis
  EXPECT_NEAR(gain_from(cardioid, {0, 1, 0}), 0.5, 1e-3);   // side: a + (1 - a) cos 90
  EXPECT_NEAR(gain_from(cardioid, {-1, 0, 0}), 0.0, 1e-3);  // behind: the null
  const double c60 = std::cos(std::numbers::pi / 3);
  EXPECT_NEAR(gain_from(cardioid, {-c60, std::sin(std::numbers::pi / 3), 0}), 0.5 - 0.5 * c60,
              1e-3);
  const Directivity super = Directivity::supercardioid();
  EXPECT_NEAR(gain_from(super, {-1, 0, 0}), 0.37 - 0.63, 1e-3);  // rear lobe, inverted
  EXPECT_NEAR(gain_from(Directivity::omni(), {-1, 0, 0}), 1.0, 1e-3);
}

TEST(RoomAcoustics, AFarSourceGivesTheGeometricTdoaThroughGccPhat) {
  // A big anechoic room, the Pepper array in its middle, a source 15 m away.
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const Room room = anechoic({40, 40, 20});
  const Vec3 centre{20, 20, 5};
  const double azimuth = 1.1, elevation = 0.15;
  const Vec3 toward = direction_from_angles(azimuth, elevation);
  const Vec3 source{centre.x + 15 * toward.x, centre.y + 15 * toward.y, centre.z + 15 * toward.z};
  RirOptions options;
  options.length = 4096;
  const std::size_t n = 16384;
  const std::vector<float> noise = testing::white_noise(n + options.length, 3);
  std::vector<float> interleaved(n * pepper.size());
  for (std::size_t m = 0; m < pepper.size(); ++m) {
    Microphone mic = pepper.microphone(m);
    mic.position = {centre.x + mic.position.x, centre.y + mic.position.y,
                    centre.z + mic.position.z};
    const auto h = image_source_rir(room, source, mic, Directivity::omni(), options);
    const std::vector<float> wet = fft_convolve(noise, h);
    for (std::size_t t = 0; t < n; ++t) {
      interleaved[t * pepper.size() + m] = wet[t + options.length];
    }
  }
  const FeatureConfig config;
  FeatureExtractor extractor(pepper, config, FeatureKind::gcc_phat);
  std::vector<float> gcc(extractor.output_size());
  extractor.compute(std::span<const float>(interleaved)
                        .subspan(4096 * pepper.size(), config.window * pepper.size()),
                    gcc);
  for (std::size_t p = 0; p < pepper.pairs().size(); ++p) {
    const double tdoa = pepper.far_field_tdoa(pepper.pairs()[p], toward, kC) * kFs;
    const std::size_t lag =
        testing::argmax(gcc.data() + p * config.delay_count(), config.delay_count());
    EXPECT_NEAR(static_cast<double>(lag) - config.max_delay, tdoa, 1.0) << "pair " << p;
  }
}

TEST(FftConvolution, EqualsDirectConvolution) {
  const std::vector<float> x = testing::white_noise(1000, 11);
  const std::vector<float> h = testing::white_noise(77, 12);
  const std::vector<float> y = fft_convolve(x, h);
  ASSERT_EQ(y.size(), x.size() + h.size() - 1);
  for (std::size_t t = 0; t < y.size(); ++t) {
    double direct = 0;
    for (std::size_t k = 0; k < h.size(); ++k) {
      if (t >= k && t - k < x.size()) direct += static_cast<double>(h[k]) * x[t - k];
    }
    ASSERT_NEAR(y[t], direct, 1e-5) << t;
  }
  EXPECT_TRUE(fft_convolve({}, h).empty());
}

TEST(FftConvolution, FriendlySizesHaveOnlySmallPrimeFactors) {
  EXPECT_EQ(fft_friendly_size(1), 1u);
  EXPECT_EQ(fft_friendly_size(11), 12u);
  EXPECT_EQ(fft_friendly_size(1025), 1029u);  // 3 * 7^3
  EXPECT_EQ(fft_friendly_size(4096), 4096u);
}

TEST(RoomAcoustics, RefusesImpossibleGeometry) {
  Room room{{5, 4, 3}, {}};
  room.absorption.fill(0.3);
  const Microphone mic{{1, 1, 1}, std::nullopt};
  EXPECT_THROW(image_source_rir(room, {6, 1, 1}, mic, Directivity::omni()), std::invalid_argument);
  EXPECT_THROW(
      image_source_rir(room, {1, 2, 1}, Microphone{{1, 1, 3.5}, std::nullopt}, Directivity::omni()),
      std::invalid_argument);
  EXPECT_THROW(sabine_absorption({5, 0, 3}, 0.5), std::invalid_argument);
  EXPECT_THROW(sabine_absorption({5, 4, 3}, 0), std::invalid_argument);
  EXPECT_THROW(sabine_absorption({5, 4, 3}, 0.05), std::invalid_argument);  // would need a > 1
  EXPECT_THROW(directivity_from_string("shotgun"), std::invalid_argument);
}

}  // namespace
}  // namespace earshot::sim
