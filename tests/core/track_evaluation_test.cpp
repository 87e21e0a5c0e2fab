// Track metrics on hand-made clips whose MOTA, IDF1, switches and fragmentations are
// counted by hand in the comments, and the assignment on problems solved by hand.

#include "earshot/core/track_evaluation.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace earshot {
namespace {

constexpr double kForbidden = std::numeric_limits<double>::infinity();

// A clip of `frames` frames in which `speaker` (id, azimuth) talks in every frame.
TrackedClip one_speaker(std::size_t frames, IdentifiedAzimuth speaker) {
  TrackedClip clip;
  clip.truth.assign(frames, {speaker});
  clip.tracks.assign(frames, {});
  return clip;
}

TEST(MinCostAssignment, FindsTheOptimumAndLeavesForbiddenPairsOut) {
  // 3 x 3: the best is r0-c1 (1) + r1-c0 (2) + r2-c2 (2) = 5; greedy, cheapest pair
  // first, would take r1-c1 (0), then r0-c2 (3) and r2-c0 (3): 6.
  EXPECT_EQ(min_cost_assignment({4, 1, 3, 2, 0, 5, 3, 2, 2}, 3, 3, kForbidden),
            (std::vector<int>{1, 0, 2}));
  // Only column 0 is allowed: the cheaper row gets it.
  EXPECT_EQ(min_cost_assignment({1, kForbidden, 2, kForbidden}, 2, 2, kForbidden),
            (std::vector<int>{0, -1}));
  // As many allowed pairs as possible before the least cost: r0-c1 + r1-c0 (10 + 10)
  // rather than r0-c0 alone (1), which would leave r1 without its only column.
  EXPECT_EQ(min_cost_assignment({1, 10, 10, kForbidden}, 2, 2, kForbidden),
            (std::vector<int>{1, 0}));
  // Rectangular, both ways.
  EXPECT_EQ(min_cost_assignment({5, 1, 7, 2, 8, 1}, 2, 3, kForbidden), (std::vector<int>{1, 2}));
  EXPECT_EQ(min_cost_assignment({5, 2, 1, 8, 7, 1}, 3, 2, kForbidden),
            (std::vector<int>{-1, 0, 1}));
  EXPECT_TRUE(min_cost_assignment({}, 0, 4, kForbidden).empty());
  EXPECT_THROW(min_cost_assignment({1, 2, 3}, 2, 2, kForbidden), std::invalid_argument);
}

TEST(TrackEvaluation, PerfectTracksUnderOtherIdsScoreOne) {
  TrackedClip clip;
  for (int f = 0; f < 10; ++f) {
    clip.truth.push_back({{1, 30.0 + f}, {2, -120.0}});
    clip.tracks.push_back({{3, -120.0}, {7, 30.0 + f}});
  }
  const TrackMetrics m = evaluate_tracks({clip});
  EXPECT_EQ(m.truth_detections, 20u);
  EXPECT_EQ(m.matches, 20u);
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_DOUBLE_EQ(m.motp_deg, 0.0);
  EXPECT_DOUBLE_EQ(m.idf1, 1.0);
  EXPECT_EQ(m.identity_switches, 0u);
  EXPECT_EQ(m.fragmentations, 0u);
  EXPECT_EQ(m.speakers, 2u);
  EXPECT_EQ(m.tracks, 2u);
  EXPECT_EQ(m.false_tracks, 0u);
  EXPECT_EQ(m.missed_speakers, 0u);
}

TEST(TrackEvaluation, ASwitchAFragmentAFalseTrackAndAMissedSpeaker) {
  // Clip a: speaker 1 at 0 deg for 10 frames, tracked by track 1 in frames 0-4 and by
  // track 2 (2 deg off) in 5-9: one switch. MOTA 1 - 1/10; IDF1 2*5 / (10 + 10).
  TrackedClip a = one_speaker(10, {1, 0.0});
  for (int f = 0; f < 10; ++f) a.tracks[f] = {{f < 5 ? 1u : 2u, f < 5 ? 0.0 : 2.0}};
  TrackMetrics m = evaluate_tracks({a});
  EXPECT_EQ(m.identity_switches, 1u);
  EXPECT_DOUBLE_EQ(m.mota, 0.9);
  EXPECT_DOUBLE_EQ(m.motp_deg, 1.0);  // (5 * 0 + 5 * 2) / 10
  EXPECT_DOUBLE_EQ(m.idf1, 0.5);
  EXPECT_DOUBLE_EQ(m.median_switches_per_speaker, 1.0);

  // Clip b: speaker 5 at 179 deg, tracked at -179 (2 deg away across the seam) in frames
  // 0-3 and 6-9 by the same track, lost in 4-5: a fragmentation, two misses. MOTA 0.8;
  // IDF1 2*8 / (10 + 8). A false track (id 9, at 90 deg, frames 0-2): 3 false positives.
  TrackedClip b = one_speaker(10, {5, 179.0});
  for (int f = 0; f < 10; ++f) {
    if (f < 4 || f > 5) b.tracks[f].push_back({4, -179.0});
    if (f < 3) b.tracks[f].push_back({9, 90.0});
  }
  m = evaluate_tracks({b});
  EXPECT_EQ(m.fragmentations, 1u);
  EXPECT_EQ(m.identity_switches, 0u);
  EXPECT_EQ(m.misses, 2u);
  EXPECT_EQ(m.false_positives, 3u);
  EXPECT_EQ(m.false_tracks, 1u);
  EXPECT_DOUBLE_EQ(m.mota, 1.0 - (2.0 + 3.0) / 10.0);
  EXPECT_DOUBLE_EQ(m.idf1, 2.0 * 8 / (10 + 11));
  EXPECT_DOUBLE_EQ(m.precision, 8.0 / 11.0);
  EXPECT_DOUBLE_EQ(m.recall, 0.8);

  // Clip c: speaker 2 tracked in 1 of its 10 frames: missed (under 20 %).
  TrackedClip c = one_speaker(10, {2, -45.0});
  c.tracks[0] = {{1, -45.0}};
  m = evaluate_tracks({c});
  EXPECT_EQ(m.missed_speakers, 1u);

  // All three together: the counts add up, ids are per clip.
  m = evaluate_tracks({a, b, c});
  EXPECT_EQ(m.truth_detections, 30u);
  EXPECT_EQ(m.identity_switches, 1u);
  EXPECT_EQ(m.fragmentations, 1u);
  EXPECT_EQ(m.speakers, 3u);
  EXPECT_EQ(m.tracks, 5u);  // 1, 2 in a; 4, 9 in b; 1 in c
  EXPECT_EQ(m.false_tracks, 1u);
  EXPECT_EQ(m.missed_speakers, 1u);
  EXPECT_DOUBLE_EQ(m.median_switches_per_speaker, 0.0);  // 0, 0, 1
  // IDTP 5 + 8 + 1 over 30 true and 10 + 11 + 1 predicted detections.
  EXPECT_DOUBLE_EQ(m.idf1, 2.0 * 14 / (30 + 22));
}

TEST(TrackEvaluation, KeepsLastFramesCorrespondencesWhileTheyHold) {
  // Speakers 1 (0 deg) and 2 (10 deg). Frame 0: tracks A = 0, B = 10. Frame 1: A = 8,
  // B = 2: the least-distance matching alone would swap them (2 + 2 < 8 + 8), but both
  // earlier pairs are still within 20 deg, so CLEAR-MOT keeps them: no switch.
  TrackedClip clip;
  clip.truth = {{{1, 0.0}, {2, 10.0}}, {{1, 0.0}, {2, 10.0}}};
  clip.tracks = {{{10, 0.0}, {11, 10.0}}, {{10, 8.0}, {11, 2.0}}};
  TrackMetrics m = evaluate_tracks({clip});
  EXPECT_EQ(m.identity_switches, 0u);
  EXPECT_DOUBLE_EQ(m.motp_deg, (0 + 0 + 8 + 8) / 4.0);
  // With a 5-degree match, frame 1's old pairs no longer hold: they are matched anew, by
  // least distance, and both speakers switch.
  m = evaluate_tracks({clip}, 5.0);
  EXPECT_EQ(m.identity_switches, 2u);
  EXPECT_DOUBLE_EQ(m.mota, 1.0 - 2.0 / 4.0);
}

TEST(TrackEvaluation, RefusesClipsWhoseTruthAndTracksDiffer) {
  TrackedClip clip = one_speaker(3, {1, 0.0});
  clip.tracks.pop_back();
  EXPECT_THROW(evaluate_tracks({clip}), std::invalid_argument);
}

}  // namespace
}  // namespace earshot
