#include "earshot/core/track_evaluation.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "earshot/core/doa_coding.hpp"

namespace earshot {

std::vector<int> min_cost_assignment(const std::vector<double>& cost, std::size_t rows,
                                     std::size_t columns, double forbidden) {
  if (cost.size() != rows * columns) {
    throw std::invalid_argument("assignment: " + std::to_string(cost.size()) + " costs for " +
                                std::to_string(rows) + " x " + std::to_string(columns));
  }
  std::vector<int> result(rows, -1);
  if (rows == 0 || columns == 0) return result;
  // A square problem, padded; a forbidden pair costs more than all allowed pairs together,
  // so the assignment first has as many allowed pairs as possible, then the least cost.
  const std::size_t n = std::max(rows, columns);
  double allowed_total = 0;
  for (double c : cost) {
    if (c < forbidden) allowed_total += std::abs(c);
  }
  const double big = 2 * allowed_total + 1;
  const auto at = [&](std::size_t r, std::size_t c) {  // 1-based, padded
    if (r > rows || c > columns) return big;
    const double v = cost[(r - 1) * columns + (c - 1)];
    return v < forbidden ? v : big;
  };
  // The potentials form of the Hungarian method: u over rows, v over columns, p[j] the
  // row assigned to column j (0: none), way[] the augmenting path.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<std::size_t> p(n + 1, 0), way(n + 1, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[j0] = true;
      const std::size_t i0 = p[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = at(i0, j) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (std::size_t j = 1; j <= n; ++j) {
    const std::size_t r = p[j];
    if (r == 0 || r > rows || j > columns) continue;
    if (cost[(r - 1) * columns + (j - 1)] < forbidden) result[r - 1] = static_cast<int>(j - 1);
  }
  return result;
}

namespace {

struct SpeakerRecord {
  std::size_t present = 0, matched = 0, switches = 0;
  bool ever_matched = false, interrupted = false;
  std::uint32_t last_track = 0;
};

struct TrackRecord {
  std::size_t present = 0, matched = 0;
};

// One frame's correspondences, as the index of each true speaker's track (-1: none):
// the last frame's pairs that still hold (within match_deg), then the least total distance.
std::vector<int> correspond(const std::vector<IdentifiedAzimuth>& truth,
                            const std::vector<IdentifiedAzimuth>& predicted,
                            const std::map<std::uint32_t, std::uint32_t>& previous,
                            double match_deg) {
  std::vector<int> track_of(truth.size(), -1);
  std::vector<bool> track_taken(predicted.size(), false);
  for (std::size_t o = 0; o < truth.size(); ++o) {
    const auto it = previous.find(truth[o].id);
    if (it == previous.end()) continue;
    for (std::size_t h = 0; h < predicted.size(); ++h) {
      if (predicted[h].id == it->second && !track_taken[h] &&
          angular_distance_deg(truth[o].azimuth_deg, predicted[h].azimuth_deg) <= match_deg) {
        track_of[o] = static_cast<int>(h);
        track_taken[h] = true;
        break;
      }
    }
  }
  std::vector<std::size_t> free_o, free_h;
  for (std::size_t o = 0; o < truth.size(); ++o) {
    if (track_of[o] < 0) free_o.push_back(o);
  }
  for (std::size_t h = 0; h < predicted.size(); ++h) {
    if (!track_taken[h]) free_h.push_back(h);
  }
  const double forbidden = std::numeric_limits<double>::infinity();
  std::vector<double> cost(free_o.size() * free_h.size());
  for (std::size_t a = 0; a < free_o.size(); ++a) {
    for (std::size_t b = 0; b < free_h.size(); ++b) {
      const double d =
          angular_distance_deg(truth[free_o[a]].azimuth_deg, predicted[free_h[b]].azimuth_deg);
      cost[a * free_h.size() + b] = d <= match_deg ? d : forbidden;
    }
  }
  const std::vector<int> assigned =
      min_cost_assignment(cost, free_o.size(), free_h.size(), forbidden);
  for (std::size_t a = 0; a < free_o.size(); ++a) {
    if (assigned[a] >= 0) {
      track_of[free_o[a]] = static_cast<int>(free_h[static_cast<std::size_t>(assigned[a])]);
    }
  }
  return track_of;
}

// Frame by frame: the CLEAR-MOT correspondences, switches and fragmentations of one clip.
void match_clip(const TrackedClip& clip, double match_deg, TrackMetrics& m, double& distance_sum,
                std::vector<std::size_t>& switches_per_speaker) {
  std::map<std::uint32_t, SpeakerRecord> speakers;
  std::map<std::uint32_t, TrackRecord> tracks;
  std::map<std::uint32_t, std::uint32_t> previous;  // speaker -> track in the last frame
  for (std::size_t f = 0; f < clip.truth.size(); ++f) {
    const auto& truth = clip.truth[f];
    const auto& predicted = clip.tracks[f];
    m.truth_detections += truth.size();
    m.track_detections += predicted.size();
    const std::vector<int> track_of = correspond(truth, predicted, previous, match_deg);
    previous.clear();
    for (const IdentifiedAzimuth& h : predicted) ++tracks[h.id].present;
    for (std::size_t o = 0; o < truth.size(); ++o) {
      SpeakerRecord& s = speakers[truth[o].id];
      ++s.present;
      if (track_of[o] < 0) {
        if (s.ever_matched) s.interrupted = true;
        continue;
      }
      const IdentifiedAzimuth& h = predicted[static_cast<std::size_t>(track_of[o])];
      ++m.matches;
      ++s.matched;
      ++tracks[h.id].matched;
      distance_sum += angular_distance_deg(truth[o].azimuth_deg, h.azimuth_deg);
      if (s.ever_matched && s.last_track != h.id) {
        ++m.identity_switches;
        ++s.switches;
      }
      if (s.interrupted) ++m.fragmentations;
      s.ever_matched = true;
      s.interrupted = false;
      s.last_track = h.id;
      previous[truth[o].id] = h.id;
    }
  }
  m.speakers += speakers.size();
  m.tracks += tracks.size();
  for (const auto& [id, s] : speakers) {
    if (5 * s.matched < s.present) ++m.missed_speakers;  // matched in < 20 % of its frames
    switches_per_speaker.push_back(s.switches);
  }
  for (const auto& [id, t] : tracks) {
    if (t.matched == 0) ++m.false_tracks;
  }
}

// IDTP of one clip: speakers matched to tracks one to one, maximizing the frames in which
// the two are within match_deg.
std::size_t identity_true_positives(const TrackedClip& clip, double match_deg) {
  std::map<std::uint32_t, std::size_t> speaker_index, track_index;
  for (std::size_t f = 0; f < clip.truth.size(); ++f) {
    for (const auto& o : clip.truth[f]) speaker_index.emplace(o.id, speaker_index.size());
    for (const auto& h : clip.tracks[f]) track_index.emplace(h.id, track_index.size());
  }
  const std::size_t rows = speaker_index.size(), columns = track_index.size();
  if (rows == 0 || columns == 0) return 0;
  std::vector<double> agree(rows * columns, 0.0);
  for (std::size_t f = 0; f < clip.truth.size(); ++f) {
    for (const auto& o : clip.truth[f]) {
      for (const auto& h : clip.tracks[f]) {
        if (angular_distance_deg(o.azimuth_deg, h.azimuth_deg) <= match_deg) {
          agree[speaker_index[o.id] * columns + track_index[h.id]] += 1;
        }
      }
    }
  }
  std::vector<double> cost(agree.size());
  for (std::size_t k = 0; k < agree.size(); ++k) cost[k] = -agree[k];
  const std::vector<int> assigned =
      min_cost_assignment(cost, rows, columns, std::numeric_limits<double>::infinity());
  std::size_t idtp = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    if (assigned[r] >= 0) {
      idtp += static_cast<std::size_t>(agree[r * columns + static_cast<std::size_t>(assigned[r])]);
    }
  }
  return idtp;
}

double ratio(double num, double den) { return den > 0 ? num / den : 0.0; }

}  // namespace

TrackMetrics evaluate_tracks(const std::vector<TrackedClip>& clips, double match_deg) {
  TrackMetrics m;
  double distance_sum = 0;
  std::size_t idtp = 0;
  std::vector<std::size_t> switches_per_speaker;
  for (std::size_t c = 0; c < clips.size(); ++c) {
    if (clips[c].truth.size() != clips[c].tracks.size()) {
      throw std::invalid_argument("track evaluation: clip " + std::to_string(c) + " has " +
                                  std::to_string(clips[c].truth.size()) + " frames of truth and " +
                                  std::to_string(clips[c].tracks.size()) + " of tracks");
    }
    match_clip(clips[c], match_deg, m, distance_sum, switches_per_speaker);
    idtp += identity_true_positives(clips[c], match_deg);
  }
  m.misses = m.truth_detections - m.matches;
  m.false_positives = m.track_detections - m.matches;
  const auto truth = static_cast<double>(m.truth_detections);
  const auto predicted = static_cast<double>(m.track_detections);
  m.mota =
      m.truth_detections > 0
          ? 1.0 - static_cast<double>(m.misses + m.false_positives + m.identity_switches) / truth
          : 0.0;
  m.motp_deg = ratio(distance_sum, static_cast<double>(m.matches));
  m.precision = ratio(static_cast<double>(m.matches), predicted);
  m.recall = ratio(static_cast<double>(m.matches), truth);
  m.idp = ratio(static_cast<double>(idtp), predicted);
  m.idr = ratio(static_cast<double>(idtp), truth);
  m.idf1 = ratio(2.0 * static_cast<double>(idtp), truth + predicted);
  if (!switches_per_speaker.empty()) {
    std::sort(switches_per_speaker.begin(), switches_per_speaker.end());
    const std::size_t n = switches_per_speaker.size();
    m.median_switches_per_speaker =
        n % 2 ? static_cast<double>(switches_per_speaker[n / 2])
              : 0.5 * static_cast<double>(switches_per_speaker[n / 2 - 1] +
                                          switches_per_speaker[n / 2]);
  }
  return m;
}

}  // namespace earshot
