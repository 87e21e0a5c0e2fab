#include "earshot/core/evaluation.hpp"

#include <algorithm>
#include <limits>

#include "earshot/core/doa_coding.hpp"

namespace earshot {

namespace {

struct Accumulator {
  std::size_t frames = 0;
  std::size_t sources = 0;
  double error_sum = 0.0;
  std::size_t correct = 0;

  KnownCountScore score() const {
    KnownCountScore s;
    s.frames = frames;
    s.sources = sources;
    if (sources > 0) {
      s.mae_deg = error_sum / static_cast<double>(sources);
      s.accuracy = static_cast<double>(correct) / static_cast<double>(sources);
    }
    return s;
  }
};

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

KnownCountMetrics evaluate_known_count(const std::vector<EvaluatedFrame>& frames, double ea_deg) {
  Accumulator overall, one, two;
  for (const EvaluatedFrame& frame : frames) {
    const std::size_t n = frame.true_azimuths_deg.size();
    if (n == 0) continue;
    std::vector<ScoredAzimuth> kept = best_first(frame.predictions);
    if (kept.size() > n) kept.resize(n);
    const std::vector<double> errors = matched_errors(frame.true_azimuths_deg, kept);
    for (Accumulator* acc : {&overall, n == 1 ? &one : nullptr, n == 2 ? &two : nullptr}) {
      if (acc == nullptr) continue;
      acc->frames += 1;
      acc->sources += n;
      for (double e : errors) {
        acc->error_sum += e;
        acc->correct += e < ea_deg ? 1 : 0;
      }
    }
  }
  return {overall.score(), one.score(), two.score()};
}

PrecisionRecallCurve evaluate_unknown_count(const std::vector<EvaluatedFrame>& frames,
                                            double ea_deg) {
  struct Visit {
    double score;
    std::size_t frame;
    double azimuth_deg;
  };
  std::vector<Visit> visits;
  PrecisionRecallCurve curve;
  std::vector<std::vector<bool>> matched(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    curve.sources += frames[f].true_azimuths_deg.size();
    matched[f].assign(frames[f].true_azimuths_deg.size(), false);
    for (const ScoredAzimuth& p : frames[f].predictions)
      visits.push_back({p.score, f, p.azimuth_deg});
  }
  curve.predictions = visits.size();
  std::stable_sort(visits.begin(), visits.end(),
                   [](const Visit& a, const Visit& b) { return a.score > b.score; });

  std::size_t true_positives = 0;
  double previous_recall = 0.0;
  for (std::size_t k = 0; k < visits.size(); ++k) {
    const Visit& v = visits[k];
    const std::vector<double>& truth = frames[v.frame].true_azimuths_deg;
    std::size_t nearest = truth.size();
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < truth.size(); ++s) {
      const double d = angular_distance_deg(truth[s], v.azimuth_deg);
      if (!matched[v.frame][s] && d <= ea_deg && d < nearest_distance) {
        nearest = s;
        nearest_distance = d;
      }
    }
    if (nearest < truth.size()) {
      matched[v.frame][nearest] = true;
      ++true_positives;
    }
    // A threshold keeps every prediction of equal score: one point per distinct score.
    if (k + 1 < visits.size() && visits[k + 1].score == v.score) continue;
    PrecisionRecallPoint point;
    point.threshold = v.score;
    point.precision = static_cast<double>(true_positives) / static_cast<double>(k + 1);
    point.recall = curve.sources > 0
                       ? static_cast<double>(true_positives) / static_cast<double>(curve.sources)
                       : 0.0;
    const double sum = point.precision + point.recall;
    point.f1 = sum > 0.0 ? 2.0 * point.precision * point.recall / sum : 0.0;
    curve.average_precision += (point.recall - previous_recall) * point.precision;
    previous_recall = point.recall;
    if (point.f1 > curve.best_f1.f1) curve.best_f1 = point;
    curve.points.push_back(point);
  }
  return curve;
}

QuietFrameScore evaluate_quiet_frames(const std::vector<EvaluatedFrame>& frames, double threshold) {
  QuietFrameScore score;
  for (const EvaluatedFrame& frame : frames) {
    if (!frame.true_azimuths_deg.empty()) continue;
    ++score.frames;
    const bool detected =
        std::any_of(frame.predictions.begin(), frame.predictions.end(),
                    [threshold](const ScoredAzimuth& p) { return p.score >= threshold; });
    score.with_detection += detected ? 1 : 0;
  }
  return score;
}

}  // namespace earshot
