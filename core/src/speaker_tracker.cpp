#include "earshot/core/speaker_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace earshot {

namespace {

// The signed difference a - b on the circle, in (-180, 180].
double wrapped_difference_deg(double a_deg, double b_deg) {
  return wrap_azimuth_deg(a_deg - b_deg);
}

bool finite_positive(double value) { return std::isfinite(value) && value > 0; }

}  // namespace

const char* tracker_options_error(const TrackerOptions& o) {
  if (!finite_positive(o.measurement_sigma_deg)) {
    return "tracking.measurement_sigma_deg must be a finite number > 0";
  }
  if (!finite_positive(o.acceleration_sigma_deg_s2)) {
    return "tracking.acceleration_sigma_deg_s2 must be a finite number > 0";
  }
  if (!finite_positive(o.gate_deg) || o.gate_deg > 180) {
    return "tracking.gate_deg must be in (0, 180]";
  }
  if (!std::isfinite(o.min_separation_deg) || o.min_separation_deg < 0 ||
      o.min_separation_deg > 180) {
    return "tracking.min_separation_deg must be in [0, 180]";
  }
  if (!std::isfinite(o.min_score)) return "tracking.min_score must be a finite number";
  if (o.confirm_hits < 1 || o.confirm_hits > 1000) {
    return "tracking.confirm_hits must be in [1, 1000]";
  }
  if (o.confirm_frames < o.confirm_hits || o.confirm_frames > 1000) {
    return "tracking.confirm_frames must be in [tracking.confirm_hits, 1000]";
  }
  if (!finite_positive(o.silence_s)) return "tracking.silence_s must be a finite number > 0";
  if (!finite_positive(o.coast_velocity_decay_s)) {
    return "tracking.coast_velocity_decay_s must be a finite number > 0";
  }
  if (!finite_positive(o.max_speed_deg_s)) {
    return "tracking.max_speed_deg_s must be a finite number > 0";
  }
  return nullptr;
}

const char* to_string(TrackState state) {
  return state == TrackState::active ? "active" : "coasting";
}

SpeakerTracker::SpeakerTracker(const TrackerOptions& options) : options_(options) {
  if (const char* error = tracker_options_error(options)) throw std::invalid_argument(error);
}

void SpeakerTracker::reset() {
  tracks_ = {};
  reported_count_ = 0;
  next_id_ = 1;
  last_time_s_ = 0;
  started_ = false;
}

void SpeakerTracker::forget_tracks() {
  tracks_ = {};
  reported_count_ = 0;
}

void SpeakerTracker::predict(Track& t, double dt) const {
  if (dt <= 0) return;
  if (t.confirmed && t.last_heard_s < last_time_s_) {
    // Coasting since before this step: the speaker has likely stopped moving.
    t.velocity_deg_s *= std::exp(-dt / options_.coast_velocity_decay_s);
  }
  t.azimuth_deg = wrap_azimuth_deg(t.azimuth_deg + t.velocity_deg_s * dt);
  // P = F P F' + Q, F = [1 dt; 0 1], Q from a white acceleration of sigma_a.
  const double q = options_.acceleration_sigma_deg_s2 * options_.acceleration_sigma_deg_s2;
  const double dt2 = dt * dt;
  const double p_aa = t.p_aa + 2 * dt * t.p_av + dt2 * t.p_vv + q * dt2 * dt2 / 4;
  const double p_av = t.p_av + dt * t.p_vv + q * dt2 * dt / 2;
  const double p_vv = t.p_vv + q * dt2;
  t.p_aa = p_aa;
  t.p_av = p_av;
  t.p_vv = p_vv;
}

void SpeakerTracker::correct(Track& t, double measured_deg) const {
  const double r = options_.measurement_sigma_deg * options_.measurement_sigma_deg;
  const double innovation = wrapped_difference_deg(measured_deg, t.azimuth_deg);
  const double s = t.p_aa + r;
  const double k_a = t.p_aa / s, k_v = t.p_av / s;
  t.azimuth_deg = wrap_azimuth_deg(t.azimuth_deg + k_a * innovation);
  t.velocity_deg_s = std::clamp(t.velocity_deg_s + k_v * innovation, -options_.max_speed_deg_s,
                                options_.max_speed_deg_s);
  // P = (I - K H) P, H = [1 0].
  const double p_aa = (1 - k_a) * t.p_aa;
  const double p_av = (1 - k_a) * t.p_av;
  const double p_vv = t.p_vv - k_v * t.p_av;
  t.p_aa = p_aa;
  t.p_av = p_av;
  t.p_vv = p_vv;
}

double SpeakerTracker::gate_of(const Track& t) const {
  const double r = options_.measurement_sigma_deg * options_.measurement_sigma_deg;
  return std::min(options_.gate_deg, 4 * std::sqrt(t.p_aa + r));
}

// Greedy nearest-neighbour assignment: the closest (track, peak) pair within its gate
// first, until no pair is left. With at most 16 tracks and 10 peaks this is what the
// optimal assignment gives in all but contrived cases, at a fraction of its code.
void SpeakerTracker::associate(std::span<const Prediction> peaks, bool confirmed) {
  for (;;) {
    double best = std::numeric_limits<double>::infinity();
    Track* best_track = nullptr;
    std::size_t best_peak = 0;
    for (Track& t : tracks_) {
      if (!t.used || t.confirmed != confirmed || t.peak >= 0) continue;
      const double gate = gate_of(t);
      for (std::size_t p = 0; p < peaks.size(); ++p) {
        if (peak_taken_[p]) continue;
        const double d = std::abs(wrapped_difference_deg(peaks[p].azimuth_deg, t.azimuth_deg));
        if (d <= gate && d < best) {
          best = d;
          best_track = &t;
          best_peak = p;
        }
      }
    }
    if (best_track == nullptr) return;
    peak_taken_[best_peak] = true;
    best_track->peak = static_cast<int>(best_peak);
  }
}

void SpeakerTracker::start_tracks(std::span<const Prediction> peaks, double time_s) {
  const double r = options_.measurement_sigma_deg * options_.measurement_sigma_deg;
  for (std::size_t p = 0; p < peaks.size(); ++p) {
    if (peak_taken_[p]) continue;
    const bool near_a_speaker = std::any_of(tracks_.begin(), tracks_.end(), [&](const Track& t) {
      return t.used && t.confirmed &&
             std::abs(wrapped_difference_deg(peaks[p].azimuth_deg, t.azimuth_deg)) <
                 options_.min_separation_deg;
    });
    if (near_a_speaker) continue;
    // A free slot, else the weakest tentative track if this peak is stronger.
    Track* slot = nullptr;
    for (Track& t : tracks_) {
      if (!t.used) {
        slot = &t;
        break;
      }
      if (!t.confirmed && t.peak < 0 && peaks[p].score > t.score &&
          (slot == nullptr || t.score < slot->score)) {
        slot = &t;
      }
    }
    if (slot == nullptr) continue;  // every slot holds a speaker or a stronger candidate
    *slot = Track{};
    slot->used = true;
    slot->azimuth_deg = wrap_azimuth_deg(peaks[p].azimuth_deg);
    slot->p_aa = r;
    // Unknown velocity: standing most likely, walking plausible.
    const double sigma_v = options_.max_speed_deg_s / 6;
    slot->p_vv = sigma_v * sigma_v;
    slot->hits = 1;
    slot->frames = 1;
    slot->first_heard_s = slot->last_heard_s = time_s;
    slot->score = peaks[p].score;
    slot->peak = static_cast<int>(p);
    peak_taken_[p] = true;
  }
}

void SpeakerTracker::retire(double time_s) {
  for (Track& t : tracks_) {
    if (!t.used) continue;
    if (t.confirmed) {
      if (time_s - t.last_heard_s > options_.silence_s) t.used = false;
      continue;
    }
    if (t.hits >= options_.confirm_hits) {
      t.confirmed = true;
      t.id = next_id_++;
    } else if (t.frames >= options_.confirm_frames) {
      t.used = false;  // not heard often enough soon enough: no speaker
    }
  }
}

void SpeakerTracker::report() {
  reported_count_ = 0;
  for (const Track& t : tracks_) {
    if (!t.used || !t.confirmed) continue;
    TrackedSource& out = reported_[reported_count_++];
    out.id = t.id;
    out.azimuth_deg = t.azimuth_deg;
    out.velocity_deg_s = t.velocity_deg_s;
    out.score = t.peak >= 0 ? t.score : 0.0f;
    out.state = t.peak >= 0 ? TrackState::active : TrackState::coasting;
    out.first_heard_s = t.first_heard_s;
    out.last_heard_s = t.last_heard_s;
  }
  std::sort(reported_.begin(), reported_.begin() + static_cast<std::ptrdiff_t>(reported_count_),
            [](const TrackedSource& a, const TrackedSource& b) { return a.id < b.id; });
}

std::span<const TrackedSource> SpeakerTracker::update(std::span<const Prediction> peaks,
                                                      double time_s) {
  if (peaks.size() > peak_taken_.size()) {
    throw std::invalid_argument("tracker: " + std::to_string(peaks.size()) +
                                " peaks in one frame, at most " +
                                std::to_string(peak_taken_.size()));
  }
  if (!std::isfinite(time_s) || (started_ && time_s < last_time_s_)) {
    throw std::invalid_argument("tracker: frame time " + std::to_string(time_s) +
                                " s is not after the previous frame's " +
                                std::to_string(last_time_s_) + " s");
  }
  const double dt = started_ ? time_s - last_time_s_ : 0.0;
  for (Track& t : tracks_) {
    if (!t.used) continue;
    predict(t, dt);
    if (!t.confirmed) ++t.frames;
    t.peak = -1;
    t.score = 0;
  }
  last_time_s_ = time_s;
  started_ = true;

  peak_taken_.fill(false);
  for (std::size_t p = 0; p < peaks.size(); ++p) {
    if (!(peaks[p].score >= options_.min_score)) peak_taken_[p] = true;  // not evidence
  }
  associate(peaks, /*confirmed=*/true);
  associate(peaks, /*confirmed=*/false);
  for (Track& t : tracks_) {
    if (!t.used || t.peak < 0) continue;
    const Prediction& peak = peaks[static_cast<std::size_t>(t.peak)];
    correct(t, peak.azimuth_deg);
    t.score = peak.score;
    t.last_heard_s = time_s;
    ++t.hits;
  }
  start_tracks(peaks, time_s);
  retire(time_s);
  report();
  return tracks();
}

}  // namespace earshot
