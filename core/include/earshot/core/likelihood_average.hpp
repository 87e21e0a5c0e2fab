#pragma once
// Each frame's likelihood map averaged with the maps of the frames just before it: a
// speaker who goes on talking adds up over the frames, a peak that one frame's noise
// made fades (docs/TRAINING.md, "Averaging the likelihood over past frames": three frames
// gained every network 0.11-0.12 ACC on the test split). Causal: no frame waits for a
// later one, so the latency does not grow. With the head's pose at every frame, the
// earlier maps are first turned into the head's frame of now, so that the average follows
// the room and not the head. No allocation after construction.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "earshot/core/head_pose.hpp"

namespace earshot {

// Frames an average may span: 16 hops are 1.4 s at 48 kHz, longer than a speaker stays put.
inline constexpr std::size_t kMaxAverageFrames = 16;

// Why `frames` cannot be an average's length (1..kMaxAverageFrames), or nullptr.
const char* average_frames_error(std::size_t frames);

class LikelihoodAverage {
 public:
  // `frames` = 1: no average, add() leaves every map as it is. Throws
  // std::invalid_argument outside 1..kMaxAverageFrames.
  explicit LikelihoodAverage(std::size_t frames = 1);

  std::size_t frames() const { return frames_; }
  // Maps held for the next add(): at most frames() - 1.
  std::size_t size() const { return count_; }

  // Takes this frame's map (kAzimuthBins scores, in the array's frame, heard with the head
  // at `pose`, or none known) and replaces it with the mean of it and the maps added since
  // clear(), at most frames() - 1 of them, each turned from the head's pose then to its
  // pose now (linear between bins). A map whose pose is known and one whose pose is not
  // cannot be related: a change either way clears first. Throws std::invalid_argument for
  // a map of another size.
  void add(std::span<float> likelihood, const std::optional<HeadPose>& pose);

  // Forgets every map: what came before a gap (a dropped hop, a frame the signal gate
  // closed on, another file) is not averaged with what comes after it.
  void clear() { count_ = 0; }

 private:
  std::size_t frames_;
  std::vector<float> maps_;          // (frames_ - 1) maps of kAzimuthBins, a ring
  std::vector<HeadPose> poses_;      // the pose each map was heard at
  std::vector<double> sum_;          // kAzimuthBins, the scratch of add()
  std::vector<double> base_of_bin_;  // kAzimuthBins: where each bin looks now, in the base
  std::size_t next_ = 0;             // the ring slot the next map goes to
  std::size_t count_ = 0;            // maps held
  bool posed_ = false;               // whether the held maps came with poses
};

}  // namespace earshot
