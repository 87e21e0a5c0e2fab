// The evaluation protocol on small hand-made frames whose answers are worked out by
// hand in the comments.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "earshot/core/doa_coding.hpp"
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

// Random frames: 0-3 sources, 0-6 predictions near them or anywhere, scores on a coarse
// grid so that many tie.
std::vector<EvaluatedFrame> random_frames(std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> azimuth(-179.9, 180.0), jitter(-8.0, 8.0);
  std::uniform_int_distribution<int> sources(0, 3), predictions(0, 6), grid(0, 40);
  std::vector<EvaluatedFrame> frames(count);
  for (EvaluatedFrame& f : frames) {
    for (int s = sources(rng); s > 0; --s) f.true_azimuths_deg.push_back(azimuth(rng));
    for (int p = predictions(rng); p > 0; --p) {
      double a = azimuth(rng);
      if (!f.true_azimuths_deg.empty() && grid(rng) % 2 == 0) {
        a = f.true_azimuths_deg[static_cast<std::size_t>(grid(rng)) % f.true_azimuths_deg.size()] +
            jitter(rng);
        if (a > 180.0) a -= 360.0;
        if (a <= -180.0) a += 360.0;
      }
      f.predictions.push_back({a, grid(rng) / 40.0});
    }
  }
  return frames;
}

// The protocol as first written: every prediction of the set visited by decreasing score
// (stable), each matched to its frame's nearest unmatched source within E_a.
PrecisionRecallCurve curve_by_global_visit(const std::vector<EvaluatedFrame>& frames, double ea) {
  struct Visit {
    double score;
    std::size_t frame;
    double azimuth;
  };
  std::vector<Visit> visits;
  std::vector<std::vector<bool>> matched(frames.size());
  PrecisionRecallCurve curve;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    curve.sources += frames[f].true_azimuths_deg.size();
    matched[f].assign(frames[f].true_azimuths_deg.size(), false);
    for (const ScoredAzimuth& p : frames[f].predictions)
      visits.push_back({p.score, f, p.azimuth_deg});
  }
  std::stable_sort(visits.begin(), visits.end(),
                   [](const Visit& a, const Visit& b) { return a.score > b.score; });
  std::size_t tp = 0;
  double previous_recall = 0.0;
  for (std::size_t k = 0; k < visits.size(); ++k) {
    const std::vector<double>& truth = frames[visits[k].frame].true_azimuths_deg;
    std::size_t nearest = truth.size();
    double best = 1e9;
    for (std::size_t s = 0; s < truth.size(); ++s) {
      const double d = angular_distance_deg(truth[s], visits[k].azimuth);
      if (!matched[visits[k].frame][s] && d <= ea && d < best) {
        nearest = s;
        best = d;
      }
    }
    if (nearest < truth.size()) {
      matched[visits[k].frame][nearest] = true;
      ++tp;
    }
    if (k + 1 < visits.size() && visits[k + 1].score == visits[k].score) continue;
    PrecisionRecallPoint p{visits[k].score, static_cast<double>(tp) / static_cast<double>(k + 1),
                           static_cast<double>(tp) / static_cast<double>(curve.sources), 0.0};
    p.f1 = p.precision + p.recall > 0 ? 2 * p.precision * p.recall / (p.precision + p.recall) : 0;
    curve.average_precision += (p.recall - previous_recall) * p.precision;
    previous_recall = p.recall;
    if (p.f1 > curve.best_f1.f1) curve.best_f1 = p;
    curve.points.push_back(p);
  }
  return curve;
}

TEST(UnknownCount, JudgingEachFrameAloneGivesTheCurveOfTheGlobalVisit) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::vector<EvaluatedFrame> frames = random_frames(400, seed);
    const PrecisionRecallCurve expected = curve_by_global_visit(frames, 5.0);
    const PrecisionRecallCurve c = evaluate_unknown_count(frames, 5.0);
    ASSERT_EQ(c.points.size(), expected.points.size()) << seed;
    ASSERT_GT(c.points.size(), 20u);  // ties and all: a real curve
    for (std::size_t k = 0; k < c.points.size(); ++k) {
      EXPECT_EQ(c.points[k].threshold, expected.points[k].threshold) << k;
      EXPECT_DOUBLE_EQ(c.points[k].precision, expected.points[k].precision) << k;
      EXPECT_DOUBLE_EQ(c.points[k].recall, expected.points[k].recall) << k;
    }
    EXPECT_DOUBLE_EQ(c.average_precision, expected.average_precision);
    EXPECT_EQ(c.best_f1.threshold, expected.best_f1.threshold);
    // The source-free frames at best F1's threshold, as evaluate_quiet_frames counts them.
    const QuietFrameScore quiet = evaluate_quiet_frames(frames, c.best_f1.threshold);
    EXPECT_EQ(c.quiet_at_best_f1.frames, quiet.frames);
    EXPECT_EQ(c.quiet_at_best_f1.with_detection, quiet.with_detection);
    EXPECT_GT(quiet.with_detection, 0u);
  }
}

TEST(UnknownCount, ThinnedPointsKeepApBestF1AndTheEnds) {
  const std::vector<EvaluatedFrame> frames = random_frames(3000, 9);
  std::vector<ScoredOutcome> outcomes;
  std::size_t sources = 0, quiet = 0;
  for (const EvaluatedFrame& f : frames) {
    sources += f.true_azimuths_deg.size();
    quiet += f.true_azimuths_deg.empty() ? 1 : 0;
    judge_frame(f, 5.0, outcomes);
  }
  std::stable_sort(
      outcomes.begin(), outcomes.end(),
      [](const ScoredOutcome& a, const ScoredOutcome& b) { return a.score > b.score; });
  const PrecisionRecallCurve every = evaluate_unknown_count(frames, 5.0);
  PrecisionRecallBuilder builder(sources, quiet, 0.02);
  for (const ScoredOutcome& o : outcomes) builder.add(o);
  const PrecisionRecallCurve thin = builder.finish();
  EXPECT_LT(thin.points.size(), every.points.size());
  EXPECT_DOUBLE_EQ(thin.average_precision, every.average_precision);
  EXPECT_EQ(thin.best_f1.threshold, every.best_f1.threshold);
  EXPECT_EQ(thin.predictions, every.predictions);
  EXPECT_EQ(thin.points.front().threshold, every.points.front().threshold);
  EXPECT_EQ(thin.points.back().threshold, every.points.back().threshold);
  for (std::size_t k = 1; k + 1 < thin.points.size(); ++k) {
    const bool moved = std::abs(thin.points[k].precision - thin.points[k - 1].precision) >= 0.02 ||
                       std::abs(thin.points[k].recall - thin.points[k - 1].recall) >= 0.02;
    EXPECT_TRUE(moved) << k;
  }
  // A score that rises is refused: the outcomes must come sorted.
  PrecisionRecallBuilder unsorted(1, 0);
  unsorted.add({0.5, ScoredOutcome::Kind::true_positive});
  EXPECT_THROW(unsorted.add({0.6, ScoredOutcome::Kind::false_positive}), std::invalid_argument);
}

TEST(KnownCount, FramesAddedOneAtATimeGiveTheSameMetrics) {
  const std::vector<EvaluatedFrame> frames = hand_made_frames();
  KnownCountAccumulator accumulator(5.0);
  for (const EvaluatedFrame& f : frames) accumulator.add(f);
  const KnownCountMetrics m = accumulator.metrics();
  EXPECT_NEAR(m.overall.mae_deg, 470.0 / 6.0, 1e-12);  // as HandComputedMaeAndAccuracy
  EXPECT_NEAR(m.two_sources.accuracy, 0.5, 1e-12);
  EXPECT_EQ(m.one_source.frames, 2u);
}

}  // namespace
}  // namespace earshot
