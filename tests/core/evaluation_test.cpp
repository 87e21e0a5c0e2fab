// The evaluation protocol on small hand-made frames whose answers are worked out by
// hand in the comments.

#include <gtest/gtest.h>

#include <vector>

#include "earshot/core/evaluation.hpp"

namespace earshot {
namespace {

std::vector<EvaluatedFrame> hand_made_frames() {
  return {
      // A: the best prediction is 90 deg off; the right one scores lower.
      {{10.0}, {{12.0, 0.9}, {100.0, 0.95}}},
      // B: two sources across +-180; the third prediction is beyond N = 2.
      {{-170.0, 50.0}, {{175.0, 0.8}, {52.0, 0.7}, {0.0, 0.1}}},
      // C: a source with no prediction.
      {{30.0}, {}},
      // D: no source, one false alarm.
      {{}, {{0.0, 0.99}}},
      // E: two sources, one prediction.
      {{0.0, 90.0}, {{3.0, 0.6}}},
  };
}

TEST(KnownCount, HandComputedMaeAndAccuracy) {
  const KnownCountMetrics m = evaluate_known_count(hand_made_frames(), 5.0);
  // Errors: A 90; B 2 and 15 (|-170 - 175| wraps to 15); C 180; E 3 and 180.
  EXPECT_EQ(m.overall.frames, 4u);
  EXPECT_EQ(m.overall.sources, 6u);
  EXPECT_NEAR(m.overall.mae_deg, 470.0 / 6.0, 1e-12);
  EXPECT_NEAR(m.overall.accuracy, 2.0 / 6.0, 1e-12);
  EXPECT_EQ(m.one_source.frames, 2u);
  EXPECT_NEAR(m.one_source.mae_deg, 135.0, 1e-12);
  EXPECT_NEAR(m.one_source.accuracy, 0.0, 1e-12);
  EXPECT_EQ(m.two_sources.frames, 2u);
  EXPECT_NEAR(m.two_sources.mae_deg, 200.0 / 4.0, 1e-12);
  EXPECT_NEAR(m.two_sources.accuracy, 0.5, 1e-12);
}

TEST(KnownCount, GreedyMatchingTakesTheClosestPairFirst) {
  // Sources 0 and 10, predictions 6 and 20: (10, 6) = 4 is taken first, leaving
  // (0, 20) = 20, although 6 + 10 would be smaller.
  const KnownCountMetrics m = evaluate_known_count({{{0.0, 10.0}, {{6.0, 0.9}, {20.0, 0.8}}}});
  EXPECT_NEAR(m.overall.mae_deg, 12.0, 1e-12);
  EXPECT_NEAR(m.overall.accuracy, 0.5, 1e-12);  // 4 < 5, 20 is not
}

TEST(KnownCount, AccuracyIsStrictlyBelowEa) {
  const KnownCountMetrics m = evaluate_known_count({{{0.0}, {{5.0, 1.0}}}}, 5.0);
  EXPECT_NEAR(m.overall.accuracy, 0.0, 1e-12);
  EXPECT_NEAR(m.overall.mae_deg, 5.0, 1e-12);
}

TEST(UnknownCount, HandComputedCurve) {
  const PrecisionRecallCurve c = evaluate_unknown_count(hand_made_frames(), 5.0);
  EXPECT_EQ(c.sources, 6u);
  EXPECT_EQ(c.predictions, 7u);
  // Visiting 0.99 (D, FP), 0.95 (A, FP), 0.9 (A, TP), 0.8 (B, FP), 0.7 (B, TP),
  // 0.6 (E, TP), 0.1 (B, FP).
  const double precision[7] = {0.0, 0.0, 1.0 / 3, 1.0 / 4, 2.0 / 5, 3.0 / 6, 3.0 / 7};
  const double recall[7] = {0.0, 0.0, 1.0 / 6, 1.0 / 6, 2.0 / 6, 3.0 / 6, 3.0 / 6};
  const double threshold[7] = {0.99, 0.95, 0.9, 0.8, 0.7, 0.6, 0.1};
  ASSERT_EQ(c.points.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) {
    EXPECT_DOUBLE_EQ(c.points[k].threshold, threshold[k]) << k;
    EXPECT_NEAR(c.points[k].precision, precision[k], 1e-12) << k;
    EXPECT_NEAR(c.points[k].recall, recall[k], 1e-12) << k;
  }
  EXPECT_NEAR(c.best_f1.f1, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(c.best_f1.threshold, 0.6);
  // AP = 1/6 * 1/3 + 1/6 * 2/5 + 1/6 * 1/2 = 37/180.
  EXPECT_NEAR(c.average_precision, 37.0 / 180.0, 1e-12);
}

TEST(UnknownCount, DuplicatesAreFalseAndEaIsInclusive) {
  const std::vector<EvaluatedFrame> frames = {
      {{0.0}, {{4.0, 0.9}, {-5.0, 0.8}}},  // the second finds its source taken
      {{0.0}, {{5.0, 0.8}}},               // exactly E_a away: correct
  };
  const PrecisionRecallCurve c = evaluate_unknown_count(frames, 5.0);
  // 0.9: TP; then both 0.8 predictions together (one threshold): 1 TP, 1 FP.
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_NEAR(c.points[0].precision, 1.0, 1e-12);
  EXPECT_NEAR(c.points[0].recall, 0.5, 1e-12);
  EXPECT_NEAR(c.points[1].precision, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(c.points[1].recall, 1.0, 1e-12);
}

TEST(UnknownCount, NoPredictionsGiveAnEmptyCurve) {
  const PrecisionRecallCurve c = evaluate_unknown_count({{{0.0}, {}}, {{}, {}}});
  EXPECT_TRUE(c.points.empty());
  EXPECT_EQ(c.sources, 1u);
  EXPECT_EQ(c.average_precision, 0.0);
}

TEST(QuietFrames, CountsFramesWithoutASourceThatHoldADetection) {
  std::vector<EvaluatedFrame> frames = hand_made_frames();  // D: one quiet frame, 0.99
  frames.push_back({{}, {}});                               // quiet, nothing predicted
  frames.push_back({{}, {{40.0, 0.3}, {-60.0, 0.5}}});      // quiet, best score 0.5
  const QuietFrameScore at_half = evaluate_quiet_frames(frames, 0.5);
  EXPECT_EQ(at_half.frames, 3u);
  EXPECT_EQ(at_half.with_detection, 2u);  // D and the last (>= is a detection)
  EXPECT_DOUBLE_EQ(at_half.rate(), 2.0 / 3.0);
  EXPECT_EQ(evaluate_quiet_frames(frames, 0.6).with_detection, 1u);  // D only
  EXPECT_EQ(evaluate_quiet_frames(frames, 0.995).with_detection, 0u);
  // Frames with sources never count, whatever they predict.
  EXPECT_EQ(evaluate_quiet_frames({{{10.0}, {{0.0, 1.0}}}}, 0.5).frames, 0u);
  EXPECT_EQ(evaluate_quiet_frames({}, 0.5).rate(), 0.0);
}

}  // namespace
}  // namespace earshot
