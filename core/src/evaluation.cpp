#include "earshot/core/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "earshot/core/doa_coding.hpp"

namespace earshot {

namespace {

KnownCountScore score_of(const KnownCountAccumulator::Sums& sums) {
  KnownCountScore s;
  s.frames = sums.frames;
  s.sources = sums.sources;
  if (sums.sources > 0) {
    s.mae_deg = sums.error_sum / static_cast<double>(sums.sources);
    s.accuracy = static_cast<double>(sums.correct) / static_cast<double>(sums.sources);
  }
  return s;
}

std::vector<ScoredAzimuth> best_first(std::vector<ScoredAzimuth> predictions) {
  std::stable_sort(
      predictions.begin(), predictions.end(),
      [](const ScoredAzimuth& a, const ScoredAzimuth& b) { return a.score > b.score; });
  return predictions;
}

// Errors of the true sources after greedy one-to-one matching; 180 where unmatched.
std::vector<double> matched_errors(const std::vector<double>& truth,
                                   const std::vector<ScoredAzimuth>& predictions) {
  struct Candidate {
    double distance;
    std::size_t source;
    std::size_t prediction;
  };
  std::vector<Candidate> candidates;
  for (std::size_t s = 0; s < truth.size(); ++s) {
    for (std::size_t p = 0; p < predictions.size(); ++p) {
      candidates.push_back({angular_distance_deg(truth[s], predictions[p].azimuth_deg), s, p});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
  std::vector<double> errors(truth.size(), 180.0);
  std::vector<bool> source_used(truth.size(), false), prediction_used(predictions.size(), false);
  for (const Candidate& c : candidates) {
    if (source_used[c.source] || prediction_used[c.prediction]) continue;
    source_used[c.source] = prediction_used[c.prediction] = true;
    errors[c.source] = c.distance;
  }
  return errors;
}

}  // namespace

void KnownCountAccumulator::add(const EvaluatedFrame& frame) {
  const std::size_t n = frame.true_azimuths_deg.size();
  if (n == 0) return;
  std::vector<ScoredAzimuth> kept = best_first(frame.predictions);
  if (kept.size() > n) kept.resize(n);
  const std::vector<double> errors = matched_errors(frame.true_azimuths_deg, kept);
  for (Sums* sums : {&overall_, n == 1 ? &one_ : nullptr, n == 2 ? &two_ : nullptr}) {
    if (sums == nullptr) continue;
    sums->frames += 1;
    sums->sources += n;
    for (double e : errors) {
      sums->error_sum += e;
      sums->correct += e < ea_deg_ ? 1 : 0;
    }
  }
}

KnownCountMetrics KnownCountAccumulator::metrics() const {
  return {score_of(overall_), score_of(one_), score_of(two_)};
}

KnownCountMetrics evaluate_known_count(const std::vector<EvaluatedFrame>& frames, double ea_deg) {
  KnownCountAccumulator accumulator(ea_deg);
  for (const EvaluatedFrame& frame : frames) accumulator.add(frame);
  return accumulator.metrics();
}

void judge_frame(const EvaluatedFrame& frame, double ea_deg, std::vector<ScoredOutcome>& out) {
  const std::vector<double>& truth = frame.true_azimuths_deg;
  if (truth.empty() && !frame.predictions.empty()) {
    double best = frame.predictions.front().score;
    for (const ScoredAzimuth& p : frame.predictions) best = std::max(best, p.score);
    out.push_back({best, ScoredOutcome::Kind::quiet_frame});
  }
  std::vector<bool> matched(truth.size(), false);
  for (const ScoredAzimuth& p : best_first(frame.predictions)) {
    std::size_t nearest = truth.size();
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < truth.size(); ++s) {
      const double d = angular_distance_deg(truth[s], p.azimuth_deg);
      if (!matched[s] && d <= ea_deg && d < nearest_distance) {
        nearest = s;
        nearest_distance = d;
      }
    }
    if (nearest < truth.size()) matched[nearest] = true;
    out.push_back({p.score, nearest < truth.size() ? ScoredOutcome::Kind::true_positive
                                                   : ScoredOutcome::Kind::false_positive});
  }
}

PrecisionRecallBuilder::PrecisionRecallBuilder(std::size_t sources, std::size_t quiet_frames,
                                               double point_step)
    : point_step_(point_step), quiet_frames_(quiet_frames) {
  curve_.sources = sources;
  curve_.quiet_at_best_f1.frames = quiet_frames;
}

void PrecisionRecallBuilder::add(const ScoredOutcome& outcome) {
  if (open_ && outcome.score != score_) {
    if (!(outcome.score < score_)) {
      throw std::invalid_argument("precision/recall: outcomes must come by non-increasing score");
    }
    close_threshold();
  }
  if (!open_) {
    open_ = true;
    score_ = outcome.score;
  }
  switch (outcome.kind) {
    case ScoredOutcome::Kind::quiet_frame:
      ++quiet_detected_;
      if (outcome.score >= 0.0) ++quiet_at_zero_;
      return;
    case ScoredOutcome::Kind::true_positive: ++true_positives_; break;
    case ScoredOutcome::Kind::false_positive: break;
  }
  ++curve_.predictions;
  pending_prediction_ = true;
}

// A threshold keeps every outcome of equal score: one point per distinct score.
void PrecisionRecallBuilder::close_threshold() {
  open_ = false;
  if (!pending_prediction_) return;  // only quiet frames at this score: no point of its own
  pending_prediction_ = false;
  PrecisionRecallPoint point;
  point.threshold = score_;
  point.precision = static_cast<double>(true_positives_) / static_cast<double>(curve_.predictions);
  point.recall = curve_.sources > 0
                     ? static_cast<double>(true_positives_) / static_cast<double>(curve_.sources)
                     : 0.0;
  const double sum = point.precision + point.recall;
  point.f1 = sum > 0.0 ? 2.0 * point.precision * point.recall / sum : 0.0;
  curve_.average_precision += (point.recall - previous_recall_) * point.precision;
  previous_recall_ = point.recall;
  if (point.f1 > curve_.best_f1.f1) {
    curve_.best_f1 = point;
    curve_.quiet_at_best_f1.with_detection = quiet_detected_;
  }
  const bool keep = curve_.points.empty() ||
                    std::abs(point.precision - curve_.points.back().precision) >= point_step_ ||
                    std::abs(point.recall - curve_.points.back().recall) >= point_step_;
  if (keep) curve_.points.push_back(point);
  last_ = point;
  last_kept_ = keep;
}

PrecisionRecallCurve PrecisionRecallBuilder::finish() {
  if (open_) close_threshold();
  if (!last_kept_) curve_.points.push_back(last_);
  last_kept_ = true;
  // No point with F1 > 0: best F1 stays at threshold 0, where a detection is any score >= 0.
  if (curve_.best_f1.f1 == 0.0) curve_.quiet_at_best_f1.with_detection = quiet_at_zero_;
  return curve_;
}

PrecisionRecallCurve evaluate_unknown_count(const std::vector<EvaluatedFrame>& frames,
                                            double ea_deg) {
  std::vector<ScoredOutcome> outcomes;
  std::size_t sources = 0, quiet_frames = 0;
  for (const EvaluatedFrame& frame : frames) {
    sources += frame.true_azimuths_deg.size();
    quiet_frames += frame.true_azimuths_deg.empty() ? 1 : 0;
    judge_frame(frame, ea_deg, outcomes);
  }
  std::stable_sort(
      outcomes.begin(), outcomes.end(),
      [](const ScoredOutcome& a, const ScoredOutcome& b) { return a.score > b.score; });
  PrecisionRecallBuilder builder(sources, quiet_frames);
  for (const ScoredOutcome& o : outcomes) builder.add(o);
  return builder.finish();
}

void count_quiet_frame(const EvaluatedFrame& frame, double threshold, QuietFrameScore& score) {
  if (!frame.true_azimuths_deg.empty()) return;
  ++score.frames;
  const bool detected =
      std::any_of(frame.predictions.begin(), frame.predictions.end(),
                  [threshold](const ScoredAzimuth& p) { return p.score >= threshold; });
  score.with_detection += detected ? 1 : 0;
}

QuietFrameScore evaluate_quiet_frames(const std::vector<EvaluatedFrame>& frames, double threshold) {
  QuietFrameScore score;
  for (const EvaluatedFrame& frame : frames) count_quiet_frame(frame, threshold, score);
  return score;
}

}  // namespace earshot
