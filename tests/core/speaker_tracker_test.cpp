// The speaker tracker against scenes whose truth is known by construction: speakers at
// given azimuths (static, walking, across the +-180 seam, crossing), their peaks scattered
// by a seeded Gaussian, pauses and spurious peaks placed by hand.

#include "earshot/core/speaker_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace earshot {
namespace {

constexpr double kHopS = 4096.0 / 48000.0;  // one frame every 85.3 ms, as earshotd

Prediction peak(double azimuth_deg, float score = 0.9f) {
  return {wrap_azimuth_deg(azimuth_deg), score, 0};
}

// The track with `id` in `tracks`, or nullptr.
const TrackedSource* find(std::span<const TrackedSource> tracks, std::uint32_t id) {
  for (const TrackedSource& t : tracks) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

TEST(SpeakerTracker, AStaticSpeakerIsOneTrackSmootherThanItsPeaks) {
  SpeakerTracker tracker;
  std::mt19937 rng(7);
  std::normal_distribution<double> scatter(0.0, 4.0);
  const double truth = 40.0;
  double raw_sq = 0, tracked_sq = 0;
  int counted = 0;
  for (int f = 0; f < 120; ++f) {
    const Prediction p = peak(truth + scatter(rng));
    const auto tracks = tracker.update({&p, 1}, f * kHopS);
    if (f < 1) {
      EXPECT_TRUE(tracks.empty()) << "confirmed after " << f + 1 << " frame, not 2";
      continue;
    }
    ASSERT_EQ(tracks.size(), 1u) << "frame " << f;
    EXPECT_EQ(tracks[0].id, 1u);
    EXPECT_EQ(tracks[0].state, TrackState::active);
    EXPECT_FLOAT_EQ(tracks[0].score, 0.9f);
    if (f >= 20) {  // after the filter has settled
      raw_sq += std::pow(angular_distance_deg(p.azimuth_deg, truth), 2);
      tracked_sq += std::pow(angular_distance_deg(tracks[0].azimuth_deg, truth), 2);
      ++counted;
    }
  }
  const double raw_rms = std::sqrt(raw_sq / counted);
  const double tracked_rms = std::sqrt(tracked_sq / counted);
  EXPECT_NEAR(raw_rms, 4.0, 1.0);  // the scatter we made
  EXPECT_LT(tracked_rms, 0.7 * raw_rms) << "raw " << raw_rms << ", tracked " << tracked_rms;
}

TEST(SpeakerTracker, AWalkerAcrossTheSeamKeepsOneIdentityAndItsVelocity) {
  SpeakerTracker tracker;
  std::mt19937 rng(11);
  std::normal_distribution<double> scatter(0.0, 3.0);
  const double speed = 60.0;  // deg/s: 1 m/s at 1 m
  double azimuth_sq = 0, velocity_sq = 0, worst = 0;
  int counted = 0;
  for (int f = 0; f < 60; ++f) {  // 5.1 s: from 150 deg through 180 to -154 deg
    const double t = f * kHopS;
    const double truth = wrap_azimuth_deg(150.0 + speed * t);
    const Prediction p = peak(truth + scatter(rng));
    const auto tracks = tracker.update({&p, 1}, t);
    if (f < 2) continue;
    ASSERT_EQ(tracks.size(), 1u) << "frame " << f << " at " << truth << " deg";
    EXPECT_EQ(tracks[0].id, 1u) << "frame " << f;
    if (f >= 20) {  // after the filter has found the velocity
      const double error = angular_distance_deg(tracks[0].azimuth_deg, truth);
      azimuth_sq += error * error;
      velocity_sq += std::pow(tracks[0].velocity_deg_s - speed, 2);
      worst = std::max(worst, error);
      ++counted;
    }
  }
  // Smoother than the 3-degree scatter of the peaks, without lagging the walker.
  EXPECT_LT(std::sqrt(azimuth_sq / counted), 2.0);
  EXPECT_LT(worst, 3 * 3.0);
  EXPECT_LT(std::sqrt(velocity_sq / counted), 10.0);
}

TEST(SpeakerTracker, APauseShorterThanTheSilenceKeepsTheIdentityALongerOneDoesNot) {
  TrackerOptions options;
  options.silence_s = 2.0;
  SpeakerTracker tracker(options);
  double t = 0;
  const auto talk = [&](int frames) {
    std::span<const TrackedSource> tracks;
    for (int f = 0; f < frames; ++f, t += kHopS) {
      const Prediction p = peak(-100.0);
      tracks = tracker.update({&p, 1}, t);
    }
    return tracks;
  };
  const auto pause = [&](double seconds) {
    std::span<const TrackedSource> tracks;
    for (const double end = t + seconds; t < end; t += kHopS) tracks = tracker.update({}, t);
    return tracks;
  };
  ASSERT_EQ(talk(10).size(), 1u);
  const auto paused = pause(1.5);
  ASSERT_EQ(paused.size(), 1u) << "deleted during a 1.5 s pause";
  EXPECT_EQ(paused[0].state, TrackState::coasting);
  EXPECT_EQ(paused[0].score, 0.0f);
  EXPECT_LT(angular_distance_deg(paused[0].azimuth_deg, -100.0), 1.0) << "drifted while coasting";
  const auto resumed = talk(1);  // the first peak after the pause is the same speaker at once
  ASSERT_EQ(resumed.size(), 1u);
  EXPECT_EQ(resumed[0].id, 1u);
  EXPECT_EQ(resumed[0].state, TrackState::active);

  EXPECT_TRUE(pause(2.5).empty()) << "kept through a silence longer than silence_s";
  ASSERT_TRUE(talk(1).empty()) << "a new speaker needs 2 frames";
  const auto again = talk(1);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].id, 2u) << "a speaker after a long silence gets a new identity";
}

// 2000 frames with a stray peak in a quarter of them, anywhere on the circle: how many
// strays, and how many false speakers the tracker made of them.
std::pair<std::size_t, std::uint32_t> strays_and_false_speakers(const TrackerOptions& options) {
  SpeakerTracker tracker(options);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> anywhere(-180.0, 180.0);
  std::bernoulli_distribution stray(0.25);
  std::uint32_t last_id = 0;
  std::size_t strays = 0;
  for (int f = 0; f < 2000; ++f) {
    const Prediction p = peak(anywhere(rng), 0.99f);
    const bool has = stray(rng);
    strays += has;
    for (const TrackedSource& s : tracker.update({&p, has ? 1u : 0u}, f * kHopS)) {
      last_id = std::max(last_id, s.id);
    }
  }
  return {strays, last_id};
}

TEST(SpeakerTracker, SpuriousPeaksRarelyMakeASpeaker) {
  // 3 of 4: a candidate is confirmed when two more strays fall in its gate (about +-18
  // deg at a 20-degree gate, p = 0.1 * 0.25 per frame) in the next 3 frames:
  // 3 * 0.026^2 = 0.2 % of the strays, about 1 in 500.
  TrackerOptions three_of_four;
  three_of_four.confirm_hits = 3;
  three_of_four.confirm_frames = 4;
  three_of_four.gate_deg = 20.0;
  const auto [strays, false_speakers] = strays_and_false_speakers(three_of_four);
  EXPECT_GT(strays, 400u);
  EXPECT_LE(false_speakers, 5u) << false_speakers << " false speakers from " << strays;

  // The defaults, 2 of 3: one more stray in its gate in the next 2 frames confirms it. A
  // new candidate's gate is 4 innovation deviations, sqrt(4^2 + 4^2 + (30 deg/s * dt)^2)
  // and a little process noise: +-25 deg one hop on, +-31 deg two, under gate_deg's 40;
  // p <= 0.25 * (50 + 62) / 360, at most 7.8 % of the strays. The averaged network output
  // has no such strays: no setting put a track in a validation split's speaker-free clip
  // (docs/TRAINING.md).
  const auto [strays_again, default_false_speakers] = strays_and_false_speakers(TrackerOptions{});
  EXPECT_EQ(strays_again, strays);
  EXPECT_LE(default_false_speakers, strays * 78 / 1000)
      << default_false_speakers << " false speakers from " << strays;

  // Heard once in its first frames, then gone: a candidate, never a speaker.
  SpeakerTracker tracker;
  const Prediction once = peak(60.0);
  EXPECT_TRUE(tracker.update({&once, 1}, 0.0).empty());
  for (int f = 1; f < 12; ++f) EXPECT_TRUE(tracker.update({}, f * kHopS).empty());
}

TEST(SpeakerTracker, ConfirmationCountsFramesNotSeconds) {
  // 3 of the first 4 frames: hit, miss, hit, hit confirms on the fourth frame; hit, miss,
  // miss, hit, hit never does (the candidate is gone after its fourth frame).
  const Prediction p = peak(70.0);
  TrackerOptions options;
  options.confirm_hits = 3;
  options.confirm_frames = 4;
  const auto run = [&](const std::vector<bool>& heard, double frame_s) {
    SpeakerTracker tracker(options);
    std::vector<std::size_t> counts;
    for (std::size_t f = 0; f < heard.size(); ++f) {
      counts.push_back(
          tracker.update({&p, heard[f] ? 1u : 0u}, static_cast<double>(f) * frame_s).size());
    }
    return counts;
  };
  EXPECT_EQ(run({true, false, true, true}, kHopS), (std::vector<std::size_t>{0, 0, 0, 1}));
  EXPECT_EQ(run({true, false, false, true, true}, kHopS),
            (std::vector<std::size_t>{0, 0, 0, 0, 0}));
  // A worker that keeps only every fourth hop (a slow machine): frames 0.34 s apart still
  // confirm the speaker on the third.
  EXPECT_EQ(run({true, true, true, true}, 4 * kHopS), (std::vector<std::size_t>{0, 0, 1, 1}));
  // The defaults, 2 of the first 3: hit, miss, hit confirms on the third; hit, miss, miss,
  // hit never does.
  options = {};
  EXPECT_EQ(run({true, false, true}, kHopS), (std::vector<std::size_t>{0, 0, 1}));
  EXPECT_EQ(run({true, false, false, true}, kHopS), (std::vector<std::size_t>{0, 0, 0, 0}));
  EXPECT_EQ(run({true, true}, 4 * kHopS), (std::vector<std::size_t>{0, 1}));
}

TEST(SpeakerTracker, TwoSpeakersGetTwoIdentitiesAndKeepThemWhenTheyCross) {
  SpeakerTracker tracker;
  std::mt19937 rng(13);
  std::normal_distribution<double> scatter(0.0, 2.0);
  const double speed = 30.0;
  std::uint32_t id_of_a = 0, id_of_b = 0;
  for (int f = 0; f < 60; ++f) {  // A walks -45 -> +40, B +45 -> -40; they meet at 2.6 s
    const double t = f * kHopS;
    const double a = -45.0 + speed * t, b = 45.0 - speed * t;
    std::vector<Prediction> peaks;
    // Closer than the decoding's 8-degree neighbourhood, the two make one peak.
    if (std::abs(a - b) < 8.0) {
      peaks.push_back(peak((a + b) / 2 + scatter(rng)));
    } else {
      peaks.push_back(peak(a + scatter(rng), 0.9f));
      peaks.push_back(peak(b + scatter(rng), 0.8f));
    }
    const auto tracks = tracker.update(peaks, t);
    if (f == 5) {
      ASSERT_EQ(tracks.size(), 2u);
      for (const TrackedSource& s : tracks) {
        (angular_distance_deg(s.azimuth_deg, a) < 10 ? id_of_a : id_of_b) = s.id;
      }
      ASSERT_NE(id_of_a, 0u);
      ASSERT_NE(id_of_b, 0u);
    }
    if (f > 5) {
      ASSERT_LE(tracks.size(), 2u) << "frame " << f;
      if (std::abs(a - b) > 20.0) {
        const TrackedSource* ta = find(tracks, id_of_a);
        const TrackedSource* tb = find(tracks, id_of_b);
        ASSERT_NE(ta, nullptr) << "frame " << f;
        ASSERT_NE(tb, nullptr) << "frame " << f;
        EXPECT_LT(angular_distance_deg(ta->azimuth_deg, a), 6.0) << "frame " << f;
        EXPECT_LT(angular_distance_deg(tb->azimuth_deg, b), 6.0) << "frame " << f;
      }
    }
  }
}

TEST(SpeakerTracker, PeaksBelowTheMinimumScoreAreNotEvidence) {
  TrackerOptions options;
  options.min_score = 0.5f;
  SpeakerTracker tracker(options);
  for (int f = 0; f < 10; ++f) {
    const Prediction p = peak(10.0, 0.4f);
    EXPECT_TRUE(tracker.update({&p, 1}, f * kHopS).empty());
  }
}

TEST(SpeakerTracker, ResetStartsIdentitiesAgain) {
  SpeakerTracker tracker;
  const Prediction p = peak(0.0);
  for (int f = 0; f < 3; ++f) tracker.update({&p, 1}, f * kHopS);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  tracker.reset();
  EXPECT_TRUE(tracker.tracks().empty());
  for (int f = 0; f < 3; ++f) tracker.update({&p, 1}, f * kHopS);  // time may start again
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].id, 1u);
}

TEST(SpeakerTracker, RefusesBadOptionsAndTimeGoingBackNamingThem) {
  TrackerOptions bad;
  bad.gate_deg = std::nan("");
  try {
    SpeakerTracker tracker(bad);
    FAIL() << "NaN gate accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tracking.gate_deg"), std::string::npos) << e.what();
  }
  bad = {};
  bad.confirm_hits = 0;
  EXPECT_NE(tracker_options_error(bad), nullptr);
  bad = {};
  bad.confirm_frames = 1;  // fewer than the 2 hits
  EXPECT_NE(tracker_options_error(bad), nullptr);
  EXPECT_EQ(tracker_options_error(TrackerOptions{}), nullptr);

  SpeakerTracker tracker;
  tracker.update({}, 1.0);
  EXPECT_THROW(tracker.update({}, 0.5), std::invalid_argument);
  EXPECT_THROW(tracker.update({}, std::nan("")), std::invalid_argument);
  const std::vector<Prediction> eleven(11, peak(0.0));
  EXPECT_THROW(tracker.update(eleven, 2.0), std::invalid_argument);
}

TEST(SpeakerTracker, ManyCandidatesNeverCrowdOutAKnownSpeaker) {
  SpeakerTracker tracker;
  double t = 0;
  for (int f = 0; f < 5; ++f, t += kHopS) {
    const Prediction p = peak(90.0);
    tracker.update({&p, 1}, t);
  }
  ASSERT_EQ(tracker.tracks().size(), 1u);
  // Ten peaks a frame at new places, more candidates than the tracker has room for.
  for (int f = 0; f < 30; ++f, t += kHopS) {
    std::vector<Prediction> peaks{peak(90.0, 0.95f)};
    for (int k = 0; k < 9; ++k) peaks.push_back(peak(-170.0 + 20.0 * k + 7.0 * (f % 3), 0.6f));
    const auto tracks = tracker.update(peaks, t);
    ASSERT_NE(find(tracks, 1), nullptr) << "frame " << f;
    EXPECT_EQ(find(tracks, 1)->state, TrackState::active);
  }
}

}  // namespace
}  // namespace earshot
