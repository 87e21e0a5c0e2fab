#pragma once
// Speakers as tracks (docs/DESIGN.md, tracking): each frame's peaks in, the speakers that
// persist across frames out, each with an identity that lasts through pauses in speech.
//
// A track is a constant-velocity Kalman filter on the circle (state: azimuth and angular
// velocity; innovations wrapped to (-180, 180]). Each frame every track is predicted to the
// frame's time, the frame's peaks are assigned to tracks by nearest innovation within a
// gate (confirmed tracks first, so a new track cannot take a known speaker's peak), and:
//   - a peak no track takes starts a tentative track;
//   - a tentative track becomes a confirmed speaker (a new identity) once it is heard in
//     `confirm_hits` of its first `confirm_frames` frames, and is forgotten otherwise;
//   - a confirmed track not heard in a frame coasts on its prediction (its speaker paused)
//     and is deleted after `silence_s` without a peak.
// No I/O, no clocks, no allocation after construction.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "earshot/core/doa_coding.hpp"

namespace earshot {

struct TrackerOptions {
  // How far a peak scatters about its speaker's true azimuth (the measurement noise).
  double measurement_sigma_deg = 4.0;
  // How quickly a speaker's angular velocity changes (the motion model's noise): a person
  // walking at 1.5 m/s one metre away sweeps up to 86 deg/s.
  double acceleration_sigma_deg_s2 = 60.0;
  // A peak farther than this from a track's predicted azimuth is never that track's; nor
  // is one more than 4 standard deviations of the innovation away. 40, not 20: measured on
  // the averaged maps, it wins back part of the identity switches that 2 of 3 costs (TSNN
  // 66 -> 48) at the same F1 (docs/TRAINING.md, "The tracker's settings for averaged peaks").
  double gate_deg = 40.0;
  // A peak within this distance of a confirmed track starts no new track (the peak
  // decoding's own neighbourhood is 8 degrees).
  double min_separation_deg = 10.0;
  // Peaks below this score are not evidence of a speaker.
  float min_score = 0.0f;
  // Birth: heard in this many of the first `confirm_frames` frames the tracker is given
  // from the first peak on (the first included). Counted in frames, not seconds, so that
  // a worker that drops hops (a slow machine) confirms speakers as readily. 2 of 3: the
  // averaged likelihood already smooths over 3 frames; 3 of 4 on top of it confirmed each
  // speaker a frame later and kept out no phantom that 2 of 3 lets in (none for either).
  std::size_t confirm_hits = 2;
  std::size_t confirm_frames = 3;
  // Death: a confirmed track without a peak for this long is deleted; its speaker, when
  // heard again, gets a new identity.
  double silence_s = 3.0;
  // A coasting track's velocity decays with this time constant: people who stop talking
  // mostly stop walking too, and a pause should not carry a track away.
  double coast_velocity_decay_s = 1.0;
  // Whether frames report coasting tracks (speakers in a pause, where they were last
  // predicted) beside the active ones; the tracker itself keeps them either way.
  bool report_coasting = false;
  // No speaker moves faster than this around the array (the velocity is clamped); a new
  // track's velocity is 0 +- a sixth of it.
  double max_speed_deg_s = 180.0;
};

// Why `options` cannot be used (the field and the value), or nullptr.
const char* tracker_options_error(const TrackerOptions& options);

enum class TrackState : std::uint8_t {
  active,    // heard in this frame
  coasting,  // not heard in this frame: a pause in speech, kept for up to silence_s
};
const char* to_string(TrackState state);  // "active", "coasting"
// A source that is a frame's raw peak, not a track: its state's name.
inline constexpr const char* kUntrackedState = "peak";

struct TrackedSource {
  std::uint32_t id = 0;    // 1, 2, ...: a new speaker gets the next one, none is reused
  double azimuth_deg = 0;  // smoothed, in (-180, 180]
  double velocity_deg_s = 0;
  // Active: the score of this frame's peak; coasting: 0.
  float score = 0;
  TrackState state = TrackState::active;
  double first_heard_s = 0;  // when its first peak came (before it was confirmed)
  double last_heard_s = 0;
};

class SpeakerTracker {
 public:
  static constexpr std::size_t kMaxTracks = 16;  // confirmed and tentative together

  // Throws std::invalid_argument with tracker_options_error().
  explicit SpeakerTracker(const TrackerOptions& options = {});

  // One frame at `time_s` (non-decreasing from frame to frame) with its peaks (any order).
  // Returns the confirmed tracks after the frame, by id; valid until the next call.
  std::span<const TrackedSource> update(std::span<const Prediction> peaks, double time_s);

  // The tracks of the last update().
  std::span<const TrackedSource> tracks() const { return {reported_.data(), reported_count_}; }

  // The time of the last update(); 0 before the first.
  double last_time_s() const { return last_time_s_; }

  // Forgets every track; identities start again at 1 (a new recording).
  void reset();
  // Forgets every track but not the identities given: the same stream goes on, with
  // azimuths the old tracks cannot follow (another frame of reference).
  void forget_tracks();

  const TrackerOptions& options() const { return options_; }

 private:
  struct Track {
    bool used = false;
    bool confirmed = false;
    std::uint32_t id = 0;  // confirmed only
    double azimuth_deg = 0, velocity_deg_s = 0;
    double p_aa = 0, p_av = 0, p_vv = 0;  // covariance of (azimuth, velocity)
    std::size_t hits = 0;
    std::size_t frames = 0;  // since the first peak, that one included (candidates)
    double first_heard_s = 0, last_heard_s = 0;
    float score = 0;  // this frame's peak; 0 when not heard
    int peak = -1;    // this frame's peak index, -1: none
  };

  void predict(Track& track, double dt_s) const;
  void correct(Track& track, double measured_deg) const;
  void associate(std::span<const Prediction> peaks, bool confirmed);
  void start_tracks(std::span<const Prediction> peaks, double time_s);
  void retire(double time_s);
  void report();
  // The largest innovation accepted for `track` (degrees).
  double gate_of(const Track& track) const;

  TrackerOptions options_;
  std::array<Track, kMaxTracks> tracks_{};
  std::array<bool, 10> peak_taken_{};  // per peak of the current frame (at most 10)
  std::array<TrackedSource, kMaxTracks> reported_{};
  std::size_t reported_count_ = 0;
  std::uint32_t next_id_ = 1;
  double last_time_s_ = 0;
  bool started_ = false;
};

}  // namespace earshot
