#pragma once
// The paper's evaluation protocol (docs/DESIGN.md): MAE and ACC with a known number of
// sources, and the precision/recall curve over the threshold with an unknown number.

#include <cstddef>
#include <vector>

namespace earshot {

struct ScoredAzimuth {
  double azimuth_deg = 0.0;
  double score = 0.0;
};

// One frame: its true sources and the method's predictions (any order; the metrics
// sort by score).
struct EvaluatedFrame {
  std::vector<double> true_azimuths_deg;
  std::vector<ScoredAzimuth> predictions;
};

struct KnownCountScore {
  std::size_t frames = 0;
  std::size_t sources = 0;
  double mae_deg = 0.0;   // mean error over true sources
  double accuracy = 0.0;  // fraction of true sources with error < E_a
};

struct KnownCountMetrics {
  KnownCountScore overall;      // frames with N >= 1
  KnownCountScore one_source;   // N = 1
  KnownCountScore two_sources;  // N = 2
};

// Per frame with N >= 1 true sources: the N best predictions, matched one to one to the
// sources greedily, smallest angular distance first; a source left unmatched counts as
// an error of 180 degrees and as wrong.
KnownCountMetrics evaluate_known_count(const std::vector<EvaluatedFrame>& frames,
                                       double ea_deg = 5.0);

struct PrecisionRecallPoint {
  double threshold = 0.0;  // predictions with score >= threshold are kept
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
};

struct PrecisionRecallCurve {
  std::vector<PrecisionRecallPoint> points;  // decreasing threshold
  PrecisionRecallPoint best_f1;
  double average_precision = 0.0;  // sum over points of (R_k - R_{k-1}) * P_k
  std::size_t sources = 0;
  std::size_t predictions = 0;
};

// All predictions of all frames, visited by decreasing score: one is correct when it is
// within E_a (<=) of a true source of its frame not matched yet (the nearest such).
// One point per distinct score.
PrecisionRecallCurve evaluate_unknown_count(const std::vector<EvaluatedFrame>& frames,
                                            double ea_deg = 5.0);

// Frames without a source (N = 0, silence or noise only) and how many of them hold a
// prediction scoring >= threshold: the phantom speakers a listener would be told about at
// that detection threshold.
struct QuietFrameScore {
  std::size_t frames = 0;
  std::size_t with_detection = 0;
  double rate() const {
    return frames > 0 ? static_cast<double>(with_detection) / static_cast<double>(frames) : 0.0;
  }
};

QuietFrameScore evaluate_quiet_frames(const std::vector<EvaluatedFrame>& frames, double threshold);

}  // namespace earshot
