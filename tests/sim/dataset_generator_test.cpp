// The data-set generator's noise and levels: the robot's fan is where its geometry says
// (GCC-PHAT of noise-only clips peaks at the delays the declared position gives, the same
// in every clip), silence and near-silence clips are what they say and have finite
// features, levels and clipping follow the spec.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/feature_extractor.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/error.hpp"
#include "earshot/sim/dataset_generator.hpp"
#include "support/test_support.hpp"

namespace earshot::sim {
namespace {

constexpr double kSpeedOfSound = 343.0;
constexpr double kFs = 48000.0;

// Pepper's array with one fan, declared 5 cm behind the array centre.
ArrayGeometry pepper_with_fan(double jitter_m) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const Vec3 c = pepper.centroid();
  return ArrayGeometry("pepper-fan", pepper.microphones(),
                       {NoiseSource{"fan", {c.x - 0.05, c.y, c.z}, jitter_m}});
}

// Noise-only clips: only the fan (diffuse and sensor noise far below it).
DatasetSpec fan_only_spec() {
  DatasetSpec spec;
  spec.name = "fan";
  spec.seed = 7;
  spec.clips = 3;
  spec.clip_seconds = {1.0, 1.0};
  spec.count_weights = {1};  // no speaker
  spec.synthetic_fraction = 0;
  spec.diffuse_to_fan_db = {-40.0, -40.0};
  spec.sensor_db = -60.0;
  return spec;
}

// The lag (samples, -25..25) of the largest GCC-PHAT value of each pair, averaged over
// the clip's frames.
std::vector<int> gcc_peak_lags(const GeneratedClip& clip, const ArrayGeometry& array) {
  const FeatureConfig config;
  FeatureExtractor gcc(array, config, FeatureKind::gcc_phat);
  std::vector<float> sum(gcc.output_size(), 0.0f), frame(gcc.output_size());
  const std::size_t channels = array.size();
  for (std::size_t start = 0; start + config.window <= clip.samples; start += config.hop) {
    gcc.compute({clip.audio.data() + start * channels, config.window * channels}, frame);
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += frame[k];
  }
  std::vector<int> lags;
  const std::size_t delays = config.delay_count();
  for (std::size_t p = 0; p < gcc.pair_count(); ++p) {
    const auto first = sum.begin() + static_cast<std::ptrdiff_t>(p * delays);
    const auto best = std::max_element(first, first + static_cast<std::ptrdiff_t>(delays));
    lags.push_back(static_cast<int>(best - first) - config.max_delay);
  }
  return lags;
}

double distance(const Vec3& a, const Vec3& b) {
  const Vec3 d = a - b;
  return std::sqrt(dot(d, d));
}

TEST(DatasetGenerator, TheFanIsWhereTheGeometryDeclaresItInEveryClip) {
  testing::TempDir dir;
  const ArrayGeometry array = pepper_with_fan(0.0);
  DatasetSpec spec = fan_only_spec();
  const std::filesystem::path geometry = dir / "pepper-fan.toml";
  testing::write_text(
      geometry,
      "name = \"pepper-fan\"\n"
      "[[microphones]]\nposition = [-0.0267, 0.0343, 0.0]\nlook = [1.0, 0.0, 0.0]\n"
      "[[microphones]]\nposition = [-0.0267, -0.0343, 0.0]\nlook = [1.0, 0.0, 0.0]\n"
      "[[microphones]]\nposition = [0.0313, 0.0343, 0.0]\nlook = [1.0, 0.0, 0.0]\n"
      "[[microphones]]\nposition = [0.0313, -0.0343, 0.0]\nlook = [1.0, 0.0, 0.0]\n"
      "[[noise_source]]\nkind = \"fan\"\nposition = [-0.0477, 0.0, 0.0]\n");
  spec.geometry = geometry.string();
  const DatasetGenerator generator(spec, dir.path());
  // The delays the declared position gives (near field: the fan is centimetres away).
  const Vec3 fan = array.noise_sources()[0].position;
  std::vector<int> expected;
  for (const MicPair& pair : array.pairs()) {
    const double seconds = (distance(fan, array.microphone(pair.j).position) -
                            distance(fan, array.microphone(pair.i).position)) /
                           kSpeedOfSound;
    expected.push_back(static_cast<int>(std::lround(seconds * kFs)));
  }
  // Pairs (0,2), (0,3), (1,2), (1,3) go from a rear to a front microphone: 6 samples.
  EXPECT_EQ(expected, (std::vector<int>{0, 6, 6, 6, 6, 0}));
  std::vector<std::vector<int>> per_clip;
  for (std::size_t k = 0; k < spec.clips; ++k) {
    const GeneratedClip clip = generator.generate(k);
    EXPECT_EQ(clip.kind, "noise");
    ASSERT_EQ(clip.ego_noise.size(), 1u);
    EXPECT_NEAR(clip.ego_noise[0].x, -0.0477, 1e-12);
    per_clip.push_back(gcc_peak_lags(clip, array));
    for (std::size_t p = 0; p < expected.size(); ++p) {
      EXPECT_NEAR(per_clip.back()[p], expected[p], 1) << "clip " << k << ", pair " << p;
    }
  }
  // Random heading and room in every clip, the same delays: the fan moves with the head.
  EXPECT_EQ(per_clip[0], per_clip[1]);
  EXPECT_EQ(per_clip[1], per_clip[2]);
}

TEST(DatasetGenerator, JitterMovesTheFanByAtMostItsRadius) {
  testing::TempDir dir;
  const ArrayGeometry array = pepper_with_fan(0.01);
  const Vec3 declared = array.noise_sources()[0].position;
  DatasetSpec spec = fan_only_spec();
  spec.clips = 8;
  // The generator reads its array from the spec: the built-in pepper carries a fan too.
  const DatasetGenerator generator(spec, dir.path());
  const NoiseSource& pepper_fan = generator.array().noise_sources().at(0);
  EXPECT_EQ(pepper_fan.kind, "fan");
  double largest = 0;
  for (std::size_t k = 0; k < spec.clips; ++k) {
    const GeneratedClip clip = generator.generate(k);
    ASSERT_EQ(clip.ego_noise.size(), 1u);
    const double moved = distance(clip.ego_noise[0], pepper_fan.position);
    EXPECT_LE(moved, pepper_fan.jitter_m + 1e-12);
    largest = std::max(largest, moved);
  }
  EXPECT_GT(largest, 0.0);  // it does move
  EXPECT_NEAR(declared.x, pepper_fan.position.x, 1e-9);
}

TEST(DatasetGenerator, SilenceAndNearSilenceHaveNoSourceAndFiniteFeatures) {
  testing::TempDir dir;
  DatasetSpec spec = fan_only_spec();
  spec.count_weights = {1, 1};
  spec.synthetic_fraction = 1;
  spec.texts = {"hello"};
  spec.silence_fraction = 0.5;
  spec.near_silence_fraction = 0.5;
  spec.near_silence_dbfs = {-80.0, -70.0};
  spec.clips = 12;
  const DatasetGenerator generator(spec, dir.path());
  const ArrayGeometry& array = generator.array();
  FeatureExtractor gccfb(array, FeatureConfig{}, FeatureKind::gccfb);
  std::vector<float> features(gccfb.output_size());
  int silent = 0, near = 0;
  for (std::size_t k = 0; k < spec.clips; ++k) {
    const GeneratedClip clip = generator.generate(k);
    EXPECT_TRUE(clip.sources.empty());
    double power = 0;
    for (float v : clip.audio) power += static_cast<double>(v) * v;
    power /= static_cast<double>(clip.audio.size());
    if (clip.kind == "silence") {
      ++silent;
      EXPECT_EQ(power, 0.0);
    } else {
      ASSERT_EQ(clip.kind, "near-silence");
      ++near;
      EXPECT_NEAR(10 * std::log10(power), clip.level_dbfs, 0.2);
      EXPECT_GE(clip.level_dbfs, -80.0);
      EXPECT_LE(clip.level_dbfs, -70.0);
    }
    gccfb.compute({clip.audio.data(), gccfb.input_size()}, features);
    for (float f : features) ASSERT_TRUE(std::isfinite(f)) << clip.kind;
  }
  EXPECT_GT(silent, 0);
  EXPECT_GT(near, 0);
}

TEST(DatasetGenerator, LevelsSpanTheSpecAndClippedClipsReachFullScale) {
  testing::TempDir dir;
  DatasetSpec spec = fan_only_spec();
  spec.clips = 6;
  spec.level_dbfs = {-50.0, -10.0};
  spec.channel_mismatch_db = 1.0;
  const DatasetGenerator generator(spec, dir.path());
  double lowest = 0, highest = -100;
  for (std::size_t k = 0; k < spec.clips; ++k) {
    const GeneratedClip clip = generator.generate(k);
    float peak = 0;
    for (float v : clip.audio) peak = std::max(peak, std::abs(v));
    EXPECT_FALSE(clip.clipped);
    EXPECT_NEAR(20 * std::log10(peak), clip.level_dbfs, 1e-3);
    lowest = std::min(lowest, clip.level_dbfs);
    highest = std::max(highest, clip.level_dbfs);
  }
  EXPECT_GE(lowest, -50.0);
  EXPECT_LE(highest, -10.0);
  EXPECT_GT(highest - lowest, 10.0);  // drawn, not fixed

  spec.clipping_fraction = 1.0;
  const DatasetGenerator clipping(spec, dir.path());
  const GeneratedClip clip = clipping.generate(0);
  EXPECT_TRUE(clip.clipped);
  EXPECT_GE(clip.level_dbfs, 3.0);
  const auto at_full_scale = std::count_if(clip.audio.begin(), clip.audio.end(),
                                           [](float v) { return std::abs(v) == 1.0f; });
  EXPECT_GT(at_full_scale, 10);
  for (float v : clip.audio) ASSERT_LE(std::abs(v), 1.0f);
}

// A recording "made on the robot": 4 channels of independent noise, half a second.
std::vector<float> robot_recording(std::size_t frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss(0.0f, 0.1f);
  std::vector<float> samples(frames * 4);
  for (float& v : samples) v = std::clamp(gauss(rng), -0.9f, 0.9f);
  return samples;
}

TEST(DatasetGenerator, RecordedEgoNoiseIsTheRecordingsSamplesAtTheStatedGain) {
  testing::TempDir dir;
  // The recording is one the simulator made itself: the robot idling (its fan), 0.6 s,
  // shorter than the 1 s clips, so it repeats.
  DatasetSpec idle = fan_only_spec();
  idle.clip_seconds = {0.6, 0.6};
  const GeneratedClip idling = DatasetGenerator(idle, dir.path()).generate(0);
  const std::size_t frames = idling.samples;
  io::write_wav16(dir / "idle.wav", idling.audio, 4, 48000);
  // What the generator reads back (16-bit): the reference for the comparison.
  io::AudioRequirements required;
  const io::AudioClip recording = io::read_audio_file(dir / "idle.wav", required);
  DatasetSpec spec = fan_only_spec();
  spec.noise_recordings = {dir / "idle.wav"};
  spec.diffuse_to_fan_db = {-60.0, -60.0};
  spec.sensor_db = -100.0;
  const DatasetGenerator generator(spec, dir.path());
  for (std::size_t k = 0; k < 2; ++k) {
    const GeneratedClip clip = generator.generate(k);
    EXPECT_EQ(clip.ego_recording, "idle.wav");
    EXPECT_TRUE(clip.ego_noise.empty()) << "the recording replaces the declared fan";
    ASSERT_LT(clip.ego_recording_offset, frames);
    ASSERT_GT(clip.ego_recording_gain, 0.0);
    double error = 0, power = 0;
    for (std::size_t n = 0; n < clip.samples; ++n) {
      for (std::size_t c = 0; c < 4; ++c) {
        const double expected =
            clip.ego_recording_gain *
            recording.interleaved[((clip.ego_recording_offset + n) % frames) * 4 + c];
        const double d = clip.audio[n * 4 + c] - expected;
        error += d * d;
        power += expected * expected;
      }
    }
    // What is left is the diffuse noise, 60 dB down, and float rounding.
    EXPECT_LT(std::sqrt(error / power), 3e-3) << "clip " << k;
  }
}

TEST(DatasetGenerator, RecordingsOfOtherRatesAreResampledAndWrongOnesNamed) {
  testing::TempDir dir;
  io::write_wav16(dir / "idle16k.wav", robot_recording(8000, 4), 4, 16000);
  DatasetSpec spec = fan_only_spec();
  spec.clips = 1;
  spec.noise_recordings = {dir / "idle16k.wav"};
  const DatasetGenerator generator(spec, dir.path());
  const GeneratedClip clip = generator.generate(0);
  EXPECT_EQ(clip.ego_recording, "idle16k.wav");
  EXPECT_LT(clip.ego_recording_offset, 24000u);  // 0.5 s at 48 kHz
  io::write_wav16(dir / "stereo.wav", std::vector<float>(2000, 0.1f), 2, 48000);
  spec.noise_recordings = {dir / "stereo.wav"};
  try {
    DatasetGenerator wrong(spec, dir.path());
    FAIL() << "a 2-channel recording for a 4-microphone array must be refused";
  } catch (const io::FileError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("stereo.wav"));
  }
}

}  // namespace
}  // namespace earshot::sim

namespace earshot::sim {
namespace {

// Walkers and head turns, checked against the geometry of the clip's own record: a walker
// keeps to its speed, stays in the room and out of the robot's reach, and its azimuth
// moves no faster than its speed allows; a still speaker stays put in the base frame
// while the head turns; the head frame differs from the base's by the head's yaw.
TEST(DatasetGenerator, WalkersAndHeadTurnsFollowTheirPathsInBothFrames) {
  // Geometry only (the same on any machine), rendered through a minute of qemu: host only;
  // the moving renderer itself runs emulated in the scene's tests.
  if (EARSHOT_EMULATED) GTEST_SKIP() << "host only: too slow emulated (CI time)";
  testing::TempDir dir;
  DatasetSpec spec = fan_only_spec();
  spec.clips = 3;
  spec.clip_seconds = {1.5, 1.5};
  spec.size_min = {4.0, 4.0, 2.6};
  spec.size_max = {5.0, 5.0, 2.8};
  spec.rt60 = {0.1, 0.15};
  spec.count_weights = {0, 0, 1};  // two speakers
  spec.speech_dir = testing::source_tree("data/speech");
  spec.speech_files = {"vctk_p287_004.flac"};
  spec.moving_fraction = 0.5;
  spec.walk_speed = {1.0, 1.5};
  spec.head_turn_fraction = 1.0;
  spec.motion_update_s = 0.05;
  const DatasetGenerator generator(spec, dir.path());
  const FeatureConfig framing;
  std::size_t walkers = 0, still = 0;
  for (std::size_t c = 0; c < spec.clips; ++c) {
    const GeneratedClip clip = generator.generate(c);
    ASSERT_TRUE(clip.head.turns());
    ASSERT_EQ(clip.tracks.size(), clip.sources.size());
    for (std::size_t s = 0; s < clip.sources.size(); ++s) {
      const GeneratedSource& source = clip.sources[s];
      const SourceTrack& track = clip.tracks[s];
      ASSERT_EQ(track.head_azimuth_deg.size(), (clip.samples - framing.window) / framing.hop + 1);
      double previous = track.base_azimuth_deg.front();
      for (std::size_t k = 0; k < track.head_azimuth_deg.size(); ++k) {
        const double t = (static_cast<double>(k * framing.hop) + 4095.5) / kFs;
        // Head = base - yaw (a turn about z), whatever the elevation.
        const double yaw_deg = clip.head.yaw_at(t) * 180.0 / std::numbers::pi;
        EXPECT_NEAR(
            angular_distance_deg(track.head_azimuth_deg[k] + yaw_deg, track.base_azimuth_deg[k]),
            0.0, 1e-6);
        const Vec3 p = source.position_at(t);
        EXPECT_GT(p.x, 0.2);
        EXPECT_LT(p.x, clip.room_size.x - 0.2);
        EXPECT_GT(p.y, 0.2);
        EXPECT_LT(p.y, clip.room_size.y - 0.2);
        EXPECT_GE(distance(p, clip.array_position), spec.distance.min - 1e-9);
        // An azimuth moves at most speed / horizontal distance radians per second.
        const Vec3 d = p - clip.array_position;
        const double bound_deg = std::hypot(source.velocity.x, source.velocity.y) /
                                 std::hypot(d.x, d.y) * (4096.0 / kFs) * 180.0 / std::numbers::pi;
        if (k > 0) {
          EXPECT_LE(angular_distance_deg(track.base_azimuth_deg[k], previous),
                    1.1 * bound_deg + 1e-9);
        }
        previous = track.base_azimuth_deg[k];
      }
      if (source.moving()) {
        ++walkers;
        const double speed = std::hypot(source.velocity.x, source.velocity.y);
        EXPECT_GE(speed, 1.0);
        EXPECT_LE(speed, 1.5);
        EXPECT_EQ(source.velocity.z, 0.0);
        EXPECT_GE(source.walk_s, 1.0);
      } else {
        ++still;
        for (double a : track.base_azimuth_deg) {
          EXPECT_NEAR(angular_distance_deg(a, track.base_azimuth_deg.front()), 0.0, 1e-9);
        }
      }
    }
    // The head's turns keep to the spec: at most 60 deg/s, within +-60 deg.
    for (std::size_t k = 1; k < clip.head.knots.size(); ++k) {
      const auto& a = clip.head.knots[k - 1];
      const auto& b = clip.head.knots[k];
      EXPECT_LE(std::abs(b.yaw_rad - a.yaw_rad) / (b.time_s - a.time_s) * 180 / std::numbers::pi,
                60.0 + 1e-9);
      EXPECT_LE(std::abs(b.yaw_rad) * 180 / std::numbers::pi, 60.0 + 1e-9);
    }
  }
  EXPECT_GT(walkers, 0u);
  EXPECT_GT(still, 0u);
}

}  // namespace
}  // namespace earshot::sim
