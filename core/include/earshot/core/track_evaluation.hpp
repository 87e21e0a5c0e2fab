#pragma once
// How well tracks follow speakers (docs/DESIGN.md, evaluation of tracks): CLEAR-MOT's
// MOTA and MOTP (Bernardin and Stiefelhagen 2008), the identity measures IDF1, IDP and IDR
// (Ristani et al. 2016), identity switches, fragmentations, false tracks and missed
// speakers, over clips of frames whose true speakers and predicted tracks carry ids.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace earshot {

struct IdentifiedAzimuth {
  std::uint32_t id = 0;  // a speaker (truth) or a track (prediction), unique within a clip
  double azimuth_deg = 0;
};

// One clip: per frame, in time order, its true speakers and its predicted tracks.
struct TrackedClip {
  std::vector<std::vector<IdentifiedAzimuth>> truth;
  std::vector<std::vector<IdentifiedAzimuth>> tracks;  // as many frames as truth
};

struct TrackMetrics {
  std::size_t truth_detections = 0;  // sum over frames of the true speakers
  std::size_t track_detections = 0;  // sum over frames of the predicted tracks
  std::size_t matches = 0;           // true positives of the per-frame matching
  std::size_t misses = 0;            // true speakers matched to no track (FN)
  std::size_t false_positives = 0;   // tracks matched to no speaker (FP)
  std::size_t identity_switches = 0;
  std::size_t fragmentations = 0;
  double mota = 0;                   // 1 - (FN + FP + IDSW) / truth detections
  double motp_deg = 0;               // mean distance of the matches
  double precision = 0, recall = 0;  // of the per-frame matching
  double idf1 = 0, idp = 0, idr = 0;
  std::size_t speakers = 0;         // true ids, over all clips
  std::size_t tracks = 0;           // predicted ids, over all clips
  std::size_t false_tracks = 0;     // tracks matched to a speaker in none of their frames
  std::size_t missed_speakers = 0;  // speakers matched in fewer than 20 % of their frames
  // Per (clip, speaker): identity switches; its median, and the switches per speaker.
  double median_switches_per_speaker = 0;
};

// Each frame, a speaker and a track may correspond when at most `match_deg` apart. The
// correspondences of the previous frame are kept while they stay within it (CLEAR-MOT);
// the rest are made by an assignment of least total distance. A speaker whose track
// differs from the one it last had is an identity switch; a speaker matched, then not
// while still talking, then matched again, is a fragmentation. IDF1 matches whole
// speakers to whole tracks, one to one per clip, to maximize the frames where they agree.
TrackMetrics evaluate_tracks(const std::vector<TrackedClip>& clips, double match_deg = 20.0);

// The same, a frame at a time, for sets too long to hold (earshot eval --tracks): frames of
// a clip in time order, end_clip() after each clip's last. It holds per clip one record
// per speaker, per track and per (speaker, track) pair that ever agreed, not the frames.
class TrackEvaluator {
 public:
  explicit TrackEvaluator(double match_deg = 20.0);
  ~TrackEvaluator();
  TrackEvaluator(const TrackEvaluator&) = delete;
  TrackEvaluator& operator=(const TrackEvaluator&) = delete;

  void add_frame(const std::vector<IdentifiedAzimuth>& truth,
                 const std::vector<IdentifiedAzimuth>& tracks);
  void end_clip();               // a clip without frames (or a second call) counts nothing
  TrackMetrics metrics() const;  // of the clips ended so far

 private:
  struct Clip;
  double match_deg_;
  TrackMetrics sums_;  // counts only; the ratios are made by metrics()
  double distance_sum_ = 0;
  std::size_t idtp_ = 0;
  std::vector<std::size_t> switches_per_speaker_;
  std::unique_ptr<Clip> clip_;
};

// The assignment of least total cost of rows to columns (Hungarian method, O(n^3)):
// result[r] is row r's column, or -1 where its cost is `forbidden` or above, or where
// there are more rows than columns. `cost` is rows x columns, row-major.
std::vector<int> min_cost_assignment(const std::vector<double>& cost, std::size_t rows,
                                     std::size_t columns, double forbidden);

}  // namespace earshot
