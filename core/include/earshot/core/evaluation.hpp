#pragma once
// The paper's evaluation protocol (docs/DESIGN.md): MAE and ACC with a known number of
// sources, and the precision/recall curve over the threshold with an unknown number.

#include <cstddef>
#include <cstdint>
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

// The same, a frame at a time, for sets too long to hold (frames in any order).
class KnownCountAccumulator {
 public:
  explicit KnownCountAccumulator(double ea_deg = 5.0) : ea_deg_(ea_deg) {}
  void add(const EvaluatedFrame& frame);
  KnownCountMetrics metrics() const;

  struct Sums {
    std::size_t frames = 0;
    std::size_t sources = 0;
    double error_sum = 0.0;
    std::size_t correct = 0;
  };

 private:
  double ea_deg_;
  Sums overall_, one_, two_;
};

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

struct PrecisionRecallPoint {
  double threshold = 0.0;  // predictions with score >= threshold are kept
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
};

struct PrecisionRecallCurve {
  std::vector<PrecisionRecallPoint> points;  // decreasing threshold
  PrecisionRecallPoint best_f1;
  double average_precision = 0.0;  // sum over every point of (R_k - R_{k-1}) * P_k
  std::size_t sources = 0;
  std::size_t predictions = 0;
  QuietFrameScore quiet_at_best_f1;  // source-free frames with a detection at best F1's threshold
};

// All predictions of all frames, visited by decreasing score: one is correct when it is
// within E_a (<=) of a true source of its frame not matched yet (the nearest such).
// One point per distinct score.
PrecisionRecallCurve evaluate_unknown_count(const std::vector<EvaluatedFrame>& frames,
                                            double ea_deg = 5.0);

QuietFrameScore evaluate_quiet_frames(const std::vector<EvaluatedFrame>& frames, double threshold);
// One frame of it, for a caller that streams the frames: counted only when it has no source.
void count_quiet_frame(const EvaluatedFrame& frame, double threshold, QuietFrameScore& score);

// The unknown-number protocol in two steps, so that a set too long to hold can be sorted
// outside memory (earshot eval): each frame's predictions judged on their own, then every
// outcome of the set visited by decreasing score.
struct ScoredOutcome {
  enum class Kind : std::uint8_t { true_positive, false_positive, quiet_frame };
  double score = 0.0;
  Kind kind = Kind::false_positive;
};

// Appends one outcome per prediction of `frame`, judged as evaluate_unknown_count judges it
// (a frame's predictions meet only its own sources, so the frame's order is the set's);
// a frame without a source also gives its best score as a quiet_frame outcome.
void judge_frame(const EvaluatedFrame& frame, double ea_deg, std::vector<ScoredOutcome>& out);

// Builds the curve from a set's outcomes visited by non-increasing score. `point_step`
// thins the stored points (AP and best F1 still see every one): a point is kept when its
// precision or recall moved by at least that much since the last kept point, and the last
// point always. 0 keeps one point per distinct score.
class PrecisionRecallBuilder {
 public:
  PrecisionRecallBuilder(std::size_t sources, std::size_t quiet_frames, double point_step = 0.0);
  void add(const ScoredOutcome& outcome);  // throws std::invalid_argument if the score rose
  PrecisionRecallCurve finish();

 private:
  void close_threshold();

  PrecisionRecallCurve curve_;
  double point_step_;
  std::size_t quiet_frames_;
  std::size_t true_positives_ = 0;
  std::size_t quiet_detected_ = 0;
  std::size_t quiet_at_zero_ = 0;  // quiet frames scoring >= 0 (best F1 when no point has F1 > 0)
  double previous_recall_ = 0.0;
  bool open_ = false;                // outcomes of the current score are pending
  bool pending_prediction_ = false;  // ... and one of them is a prediction
  double score_ = 0.0;
  PrecisionRecallPoint last_;  // the last point, kept or not
  bool last_kept_ = true;
};

}  // namespace earshot
