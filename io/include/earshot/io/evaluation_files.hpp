#pragma once
// The CSV files of evaluation (docs/DESIGN.md): per-frame ground truth
//   clip,frame,n_sources,azimuths_deg        (azimuths separated by ';')
// and predictions, as `earshot localize` prints them
//   clip,frame,azimuth_deg,score
// and the head's joint states of a simulated clip. Malformed rows are errors naming the
// file and line, never skipped.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "earshot/core/evaluation.hpp"
#include "earshot/core/head_pose.hpp"
#include "earshot/io/error.hpp"

namespace earshot::io {

using FrameKey = std::pair<std::string, std::size_t>;  // clip, frame

struct GroundTruth {
  std::map<FrameKey, std::vector<double>> frames;  // true azimuths per frame
  std::size_t clips = 0;
  // Per frame, the speakers' ids in the order of its azimuths: only from a file with the
  // fifth column speaker_ids (the simulator writes it); empty otherwise.
  std::map<FrameKey, std::vector<std::uint32_t>> speaker_ids;
};

// CSV clip,frame,n_sources,azimuths_deg[,speaker_ids] (azimuths and ids separated by ';').
GroundTruth read_ground_truth(const std::filesystem::path& path);

// Predictions for frames of `truth` (CSV clip,frame,azimuth_deg,score, or `localize
// --track`'s with a fifth column track_id, checked and not kept); a clip or frame it does
// not know, or a track id given twice in one frame, is an error.
std::map<FrameKey, std::vector<ScoredAzimuth>> read_predictions(const std::filesystem::path& path,
                                                                const GroundTruth& truth);

// `localize --track`'s CSV (clip,frame,azimuth_deg,score,track_id; a file without the
// track_id column is an error): the tracks of each frame, checked as read_predictions
// checks, and a track id given twice in one frame is an error.
struct TrackedPrediction {
  double azimuth_deg = 0;
  double score = 0;
  std::uint32_t track_id = 0;
};
std::map<FrameKey, std::vector<TrackedPrediction>> read_tracked_predictions(
    const std::filesystem::path& path, const GroundTruth& truth);

// The head's joint states beside a simulated clip (`earshot sim` with [motion] writes
// joints/<clip>.csv): CSV time_s,HeadYaw,HeadPitch, seconds from the clip's start
// (strictly increasing) and radians (within +-2 pi). At least one row.
struct JointStateRow {
  double time_s = 0;
  HeadPose pose;
};
std::vector<JointStateRow> read_joint_states(const std::filesystem::path& path);

// A ground truth and one prediction file read together, a frame at a time, so that a set
// of any length takes the same memory (`earshot eval`): every truth frame in the file's
// order, with its predictions. This needs the truth's rows grouped by clip with frames
// increasing, and the predictions in that same order, as `earshot sim` and `earshot
// localize` (given the clips' files in the truth's order) write them. Otherwise, and for a
// prediction of a frame the truth does not have, next() throws NotInTruthOrder: then
// read_ground_truth and read_predictions, which take any order and name the faulty row,
// are the way. Each row is checked as those check it.
struct NotInTruthOrder : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class FrameStream {
 public:
  FrameStream(const std::filesystem::path& truth, const std::filesystem::path& predictions);
  ~FrameStream();
  FrameStream(const FrameStream&) = delete;
  FrameStream& operator=(const FrameStream&) = delete;

  bool next(EvaluatedFrame& frame);  // false after the last truth frame
  std::size_t clips() const;         // of the truth, so far

  // The files' optional columns: the truth's speaker_ids; the predictions' track_id, whose
  // absence require_track_ids() refuses as read_tracked_predictions does.
  bool has_speaker_ids() const;
  void require_track_ids() const;
  // Of the frame the last next() gave: its clip, its speakers' ids (in the order of its
  // azimuths; empty without the column) and its predictions with their track ids (0
  // without the column), in the order of frame.predictions.
  const std::string& clip() const;
  const std::vector<std::uint32_t>& speaker_ids() const;
  const std::vector<TrackedPrediction>& tracked_predictions() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Every frame of the ground truth with its predictions (none where the file has none),
// moved out of `predictions`.
std::vector<EvaluatedFrame> join(const GroundTruth& truth,
                                 std::map<FrameKey, std::vector<ScoredAzimuth>>&& predictions);

}  // namespace earshot::io
