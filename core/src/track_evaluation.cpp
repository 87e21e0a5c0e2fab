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

double ratio(double num, double den) { return den > 0 ? num / den : 0.0; }

}  // namespace

// One clip's running records: the CLEAR-MOT correspondences of the last frame, each
// speaker's and track's counts, and the frames each (speaker, track) pair agreed in (IDF1).
struct TrackEvaluator::Clip {
  std::map<std::uint32_t, SpeakerRecord> speakers;
  std::map<std::uint32_t, TrackRecord> tracks;
  std::map<std::uint32_t, std::uint32_t> previous;  // speaker -> track in the last frame
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> agree;
};

TrackEvaluator::TrackEvaluator(double match_deg)
    : match_deg_(match_deg), clip_(std::make_unique<Clip>()) {}

TrackEvaluator::~TrackEvaluator() = default;

void TrackEvaluator::add_frame(const std::vector<IdentifiedAzimuth>& truth,
                               const std::vector<IdentifiedAzimuth>& predicted) {
  Clip& c = *clip_;
  TrackMetrics& m = sums_;
  m.truth_detections += truth.size();
  m.track_detections += predicted.size();
  for (const IdentifiedAzimuth& o : truth) {
    for (const IdentifiedAzimuth& h : predicted) {
      if (angular_distance_deg(o.azimuth_deg, h.azimuth_deg) <= match_deg_) ++c.agree[{o.id, h.id}];
    }
  }
  const std::vector<int> track_of = correspond(truth, predicted, c.previous, match_deg_);
  c.previous.clear();
  for (const IdentifiedAzimuth& h : predicted) ++c.tracks[h.id].present;
  for (std::size_t o = 0; o < truth.size(); ++o) {
    SpeakerRecord& s = c.speakers[truth[o].id];
    ++s.present;
    if (track_of[o] < 0) {
      if (s.ever_matched) s.interrupted = true;
      continue;
    }
    const IdentifiedAzimuth& h = predicted[static_cast<std::size_t>(track_of[o])];
    ++m.matches;
    ++s.matched;
    ++c.tracks[h.id].matched;
    distance_sum_ += angular_distance_deg(truth[o].azimuth_deg, h.azimuth_deg);
    if (s.ever_matched && s.last_track != h.id) {
      ++m.identity_switches;
      ++s.switches;
    }
    if (s.interrupted) ++m.fragmentations;
    s.ever_matched = true;
    s.interrupted = false;
    s.last_track = h.id;
    c.previous[truth[o].id] = h.id;
  }
}

void TrackEvaluator::end_clip() {
  Clip& c = *clip_;
  TrackMetrics& m = sums_;
  m.speakers += c.speakers.size();
  m.tracks += c.tracks.size();
  for (const auto& [id, s] : c.speakers) {
    if (5 * s.matched < s.present) ++m.missed_speakers;  // matched in < 20 % of its frames
    switches_per_speaker_.push_back(s.switches);
  }
  for (const auto& [id, t] : c.tracks) {
    if (t.matched == 0) ++m.false_tracks;
  }
  // IDTP: speakers matched to tracks one to one, maximizing the frames they agree in.
  std::map<std::uint32_t, std::size_t> speaker_index, track_index;
  for (const auto& [id, s] : c.speakers) speaker_index.emplace(id, speaker_index.size());
  for (const auto& [id, t] : c.tracks) track_index.emplace(id, track_index.size());
  const std::size_t rows = speaker_index.size(), columns = track_index.size();
  if (rows > 0 && columns > 0) {
    std::vector<double> cost(rows * columns, 0.0);
    for (const auto& [pair, frames] : c.agree) {
      cost[speaker_index.at(pair.first) * columns + track_index.at(pair.second)] =
          -static_cast<double>(frames);
    }
    const std::vector<int> assigned =
        min_cost_assignment(cost, rows, columns, std::numeric_limits<double>::infinity());
    for (std::size_t r = 0; r < rows; ++r) {
      if (assigned[r] >= 0) {
        idtp_ +=
            static_cast<std::size_t>(-cost[r * columns + static_cast<std::size_t>(assigned[r])]);
      }
    }
  }
  *clip_ = Clip{};
}

TrackMetrics TrackEvaluator::metrics() const {
  TrackMetrics m = sums_;
  m.misses = m.truth_detections - m.matches;
  m.false_positives = m.track_detections - m.matches;
  const auto truth = static_cast<double>(m.truth_detections);
  const auto predicted = static_cast<double>(m.track_detections);
  m.mota =
      m.truth_detections > 0
          ? 1.0 - static_cast<double>(m.misses + m.false_positives + m.identity_switches) / truth
          : 0.0;
  m.motp_deg = ratio(distance_sum_, static_cast<double>(m.matches));
  m.precision = ratio(static_cast<double>(m.matches), predicted);
  m.recall = ratio(static_cast<double>(m.matches), truth);
  m.idp = ratio(static_cast<double>(idtp_), predicted);
  m.idr = ratio(static_cast<double>(idtp_), truth);
  m.idf1 = ratio(2.0 * static_cast<double>(idtp_), truth + predicted);
  std::vector<std::size_t> switches = switches_per_speaker_;
  if (!switches.empty()) {
    std::sort(switches.begin(), switches.end());
    const std::size_t n = switches.size();
    m.median_switches_per_speaker =
        n % 2 ? static_cast<double>(switches[n / 2])
              : 0.5 * static_cast<double>(switches[n / 2 - 1] + switches[n / 2]);
  }
  return m;
}

TrackMetrics evaluate_tracks(const std::vector<TrackedClip>& clips, double match_deg) {
  TrackEvaluator evaluator(match_deg);
  for (std::size_t c = 0; c < clips.size(); ++c) {
    if (clips[c].truth.size() != clips[c].tracks.size()) {
      throw std::invalid_argument("track evaluation: clip " + std::to_string(c) + " has " +
                                  std::to_string(clips[c].truth.size()) + " frames of truth and " +
                                  std::to_string(clips[c].tracks.size()) + " of tracks");
    }
    for (std::size_t f = 0; f < clips[c].truth.size(); ++f) {
      evaluator.add_frame(clips[c].truth[f], clips[c].tracks[f]);
    }
    evaluator.end_clip();
  }
  return evaluator.metrics();
}

}  // namespace earshot
