// The image-source room model against what geometry and acoustics say independently:
// exact fractional delays and 1/r, Schroeder-measured RT60 against the requested one,
// a cardioid's rejection from behind, and the geometric TDOA through our GCC-PHAT.

#include "earshot/sim/room_acoustics.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>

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

// Energy of h[begin, end), summed over the microphones.
double energy(const std::vector<std::vector<float>>& h, std::size_t begin, std::size_t end) {
  double sum = 0;
  for (const std::vector<float>& channel : h) {
    for (std::size_t k = begin; k < end && k < channel.size(); ++k) {
      sum += static_cast<double>(channel[k]) * channel[k];
    }
  }
  return sum;
}

TEST(RoomAcoustics, TheLateTailContinuesTheImagesDecayLevelAndCoherence) {
  // 50 s under qemu-i386; the tail's pieces (diffuse field, decay) are checked emulated by
  // the scene's coherence test and SchroederRt60MatchesTheRequestedOne.
  if (EARSHOT_EMULATED) GTEST_SKIP() << "host only: too slow emulated (CI time)";
  // The same responses with images throughout and with the statistical tail after 20 dB
  // of decay (0.12 s at RT60 0.4 s): identical before the transition, the same decay
  // (Schroeder T20), the same energy after it (within a dB over 10 placements), and the
  // diffuse coherence sin(kd)/(kd) between two microphones 10 cm apart.
  const Vec3 size{6.0, 5.0, 3.0};
  const double rt60 = 0.4;
  Room room{size, {}};
  room.absorption.fill(sabine_absorption(size, rt60));
  const std::vector<Microphone> mics = {{{2.0, 2.5, 1.2}, std::nullopt},
                                        {{2.1, 2.5, 1.2}, std::nullopt}};
  RirOptions images_only;
  images_only.late_tail_after_db = 0;
  const RirOptions hybrid;  // the tail after 20 dB
  std::mt19937_64 rng(5);
  const std::size_t first_tail_after_direct = static_cast<std::size_t>(20.0 / 60.0 * rt60 * kFs);
  const std::vector<double> bands_hz = {400.0, 1000.0, 2000.0};
  std::vector<std::complex<double>> cross_tail(bands_hz.size());
  std::vector<std::array<double, 2>> power_tail(bands_hz.size());
  double late_exact = 0, late_tail = 0, mean_t20_exact = 0, mean_t20_tail = 0;
  for (int placement = 0; placement < 10; ++placement) {
    const Vec3 source{3.5 + 0.2 * placement, 1.0 + 0.3 * placement, 1.0 + 0.1 * placement};
    const auto exact =
        room_impulse_responses(room, source, mics, Directivity::omni(), images_only, rng);
    const auto tail = room_impulse_responses(room, source, mics, Directivity::omni(), hybrid, rng);
    ASSERT_EQ(exact.size(), 2u);
    ASSERT_EQ(tail.front().size(), exact.front().size());
    const double direct = std::sqrt(dot(source - mics[0].position, source - mics[0].position));
    const auto first = static_cast<std::size_t>(direct / kC * kFs) + first_tail_after_direct;
    for (std::size_t m = 0; m < 2; ++m) {
      for (std::size_t k = 0; k + 64 < first; ++k) ASSERT_NEAR(tail[m][k], exact[m][k], 1e-6) << k;
      const double t20_tail = schroeder_rt60(tail[m], kFs);
      EXPECT_NEAR(t20_tail, rt60, 0.15 * rt60);
      mean_t20_tail += t20_tail / 20;
      mean_t20_exact += schroeder_rt60(exact[m], kFs) / 20;
    }
    late_exact += energy(exact, first + 64, exact[0].size());
    late_tail += energy(tail, first + 64, tail[0].size());
    // Cross and auto spectra of the tails, summed over a 200 Hz band. (A specular
    // shoebox's own late part is not diffuse enough for this: its few axial images
    // dominate, and over 10 placements its coherence strays by 0.2-0.3 from the sinc.)
    for (std::size_t b = 0; b < bands_hz.size(); ++b) {
      for (double hz = bands_hz[b] - 100; hz <= bands_hz[b] + 100; hz += 10) {
        auto spectrum = [&](const std::vector<float>& h) {
          return response_at(std::vector<float>(h.begin() + static_cast<long>(first) + 64, h.end()),
                             hz);
        };
        const auto t0 = spectrum(tail[0]), t1 = spectrum(tail[1]);
        cross_tail[b] += t0 * std::conj(t1);
        power_tail[b][0] += std::norm(t0);
        power_tail[b][1] += std::norm(t1);
      }
    }
  }
  EXPECT_NEAR(mean_t20_tail, mean_t20_exact, 0.04 * rt60);
  EXPECT_NEAR(10 * std::log10(late_tail / late_exact), 0.0, 1.0);
  for (std::size_t b = 0; b < bands_hz.size(); ++b) {
    const double kd = 2 * std::numbers::pi * bands_hz[b] / kC * 0.1;
    const double expected = std::sin(kd) / kd;
    auto coherence = [](std::complex<double> cross, std::array<double, 2> power) {
      return cross.real() / std::sqrt(power[0] * power[1]);
    };
    EXPECT_NEAR(coherence(cross_tail[b], power_tail[b]), expected, 0.15) << bands_hz[b] << " Hz";
  }
}

TEST(RoomAcoustics, NoTailWhereNothingReflects) {
  // Anechoic: the images before the transition have no energy, so neither has the tail.
  const Room room = anechoic({20, 20, 10});
  const std::vector<Microphone> mics = {{{5, 5, 2}, std::nullopt}};
  RirOptions options;
  options.length = 48000;
  std::mt19937_64 rng(2);
  const auto h = room_impulse_responses(room, {6, 5, 2}, mics, Directivity::omni(), options, rng);
  EXPECT_NEAR(energy(h, 0, h[0].size()), 1.0, 0.05);  // the direct path at 1 m
  EXPECT_LT(energy(h, 2000, h[0].size()), 1e-6);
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
