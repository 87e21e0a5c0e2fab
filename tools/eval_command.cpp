#include "eval_command.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "earshot/core/evaluation.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/track_evaluation.hpp"
#include "earshot/io/cli_checks.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "earshot/io/outcome_sorter.hpp"
#include "pr_plot.hpp"
#include "track_plot.hpp"

namespace earshot::tools {

namespace {

struct EvalOptions {
  std::string ground_truth;
  std::vector<std::string> predictions;
  double ea_deg = 5.0;
  double threshold = 0.5;  // earshotd's default localization.threshold
  std::string plot;
  bool tracks = false;  // also the track metrics (tracked CSVs, truth with speaker ids)
  double match_deg = 20.0;
  std::string track_plot;
  std::string track_clip;  // empty: the first clip with the most speakers
};

// One clip per truth clip, in the truth's order: its speakers (id, azimuth) and the
// file's tracks, frame by frame.
std::vector<std::pair<std::string, TrackedClip>> tracked_clips(
    const io::GroundTruth& truth,
    const std::map<io::FrameKey, std::vector<io::TrackedPrediction>>& tracks) {
  std::vector<std::pair<std::string, TrackedClip>> clips;
  for (const auto& [key, azimuths] : truth.frames) {
    if (clips.empty() || clips.back().first != key.first) clips.push_back({key.first, {}});
    TrackedClip& clip = clips.back().second;
    const std::vector<std::uint32_t>& ids = truth.speaker_ids.at(key);
    auto& speakers = clip.truth.emplace_back();
    for (std::size_t k = 0; k < azimuths.size(); ++k) speakers.push_back({ids[k], azimuths[k]});
    auto& predicted = clip.tracks.emplace_back();
    if (const auto it = tracks.find(key); it != tracks.end()) {
      for (const io::TrackedPrediction& p : it->second) {
        predicted.push_back({p.track_id, p.azimuth_deg});
      }
    }
  }
  return clips;
}

// The clip a track plot shows: the one asked for, else the first with the most speakers.
std::string plotted_clip(const EvalOptions& options,
                         const std::vector<std::pair<std::string, TrackedClip>>& clips) {
  if (!options.track_clip.empty()) {
    for (const auto& [name, clip] : clips) {
      if (name == options.track_clip) return name;
    }
    throw std::invalid_argument("--track-clip '" + options.track_clip +
                                "' is not a clip of the ground truth");
  }
  std::string best;
  std::size_t most = 0;
  for (const auto& [name, clip] : clips) {
    std::set<std::uint32_t> ids;
    for (const auto& frame : clip.truth) {
      for (const IdentifiedAzimuth& o : frame) ids.insert(o.id);
    }
    if (best.empty() || ids.size() > most) {
      best = name;
      most = ids.size();
    }
  }
  return best;
}

// Track metrics need the truth's speaker ids: checked before any work.
void require_speaker_ids(const EvalOptions& options, bool has_speaker_ids) {
  if (!has_speaker_ids) {
    throw io::FileError(io::quoted(options.ground_truth) +
                        ": no speaker_ids column; track metrics need the per-frame truth with "
                        "speaker ids (clip,frame,n_sources,azimuths_deg,speaker_ids), as "
                        "`earshot sim` writes it");
  }
}

std::string method_name(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

// One file's track metrics, and the clip its plot shows (with the clip's frames when the
// plot is asked for).
struct ScoredTracks {
  std::string name;
  TrackMetrics metrics;
  std::string plotted;  // the clip asked for, else the first with the most speakers
  TrackedClip plotted_frames;
};

// Read whole: files in any order (the truth is held, and every file's tracks in turn).
std::vector<ScoredTracks> score_tracks_in_memory(const EvalOptions& options) {
  const io::GroundTruth truth = io::read_ground_truth(options.ground_truth);
  std::vector<ScoredTracks> scored;
  for (const std::string& path : options.predictions) {
    auto clips = tracked_clips(truth, io::read_tracked_predictions(path, truth));
    std::vector<TrackedClip> all;
    for (const auto& [name, clip] : clips) all.push_back(clip);
    ScoredTracks s{method_name(path),
                   evaluate_tracks(all, options.match_deg),
                   plotted_clip(options, clips),
                   {}};
    for (const auto& [name, clip] : clips) {
      if (name == s.plotted) s.plotted_frames = clip;
    }
    scored.push_back(std::move(s));
  }
  return scored;
}

// The frame the stream gave last, as speakers and tracks with their ids.
void identified_frame(const io::FrameStream& stream, const EvaluatedFrame& frame,
                      std::vector<IdentifiedAzimuth>& truth,
                      std::vector<IdentifiedAzimuth>& tracks) {
  truth.clear();
  tracks.clear();
  for (std::size_t k = 0; k < frame.true_azimuths_deg.size(); ++k) {
    truth.push_back({stream.speaker_ids()[k], frame.true_azimuths_deg[k]});
  }
  for (const io::TrackedPrediction& p : stream.tracked_predictions()) {
    tracks.push_back({p.track_id, p.azimuth_deg});
  }
}

// One file streamed against the truth: a frame at a time, a clip's records at a time.
ScoredTracks score_tracks_streamed(const EvalOptions& options, const std::string& path) {
  io::FrameStream stream(options.ground_truth, path);
  stream.require_track_ids();
  ScoredTracks s{method_name(path), {}, {}, {}};
  TrackEvaluator evaluator(options.match_deg);
  std::string clip;
  std::set<std::uint32_t> speakers;  // of the current clip
  std::size_t most = 0;
  bool asked_for_found = false;
  const auto end_clip = [&] {
    evaluator.end_clip();
    if (options.track_clip.empty() && (s.plotted.empty() || speakers.size() > most)) {
      s.plotted = clip;
      most = speakers.size();
    }
    speakers.clear();
  };
  EvaluatedFrame frame;
  std::vector<IdentifiedAzimuth> truth, tracks;
  bool started = false;
  while (stream.next(frame)) {
    if (started && stream.clip() != clip) end_clip();
    started = true;
    clip = stream.clip();
    asked_for_found = asked_for_found || clip == options.track_clip;
    identified_frame(stream, frame, truth, tracks);
    for (const IdentifiedAzimuth& o : truth) speakers.insert(o.id);
    evaluator.add_frame(truth, tracks);
  }
  if (started) end_clip();
  s.metrics = evaluator.metrics();
  if (!options.track_clip.empty()) {
    if (!asked_for_found) {
      throw std::invalid_argument("--track-clip '" + options.track_clip +
                                  "' is not a clip of the ground truth");
    }
    s.plotted = options.track_clip;
  }
  return s;
}

// The frames of one clip of a file, for its plot: a second pass over the file.
TrackedClip streamed_clip_frames(const EvalOptions& options, const std::string& path,
                                 const std::string& wanted) {
  io::FrameStream stream(options.ground_truth, path);
  TrackedClip clip;
  EvaluatedFrame frame;
  while (stream.next(frame)) {
    if (stream.clip() != wanted) continue;
    identified_frame(stream, frame, clip.truth.emplace_back(), clip.tracks.emplace_back());
  }
  return clip;
}

std::vector<ScoredTracks> score_tracks(const EvalOptions& options) {
  try {
    std::vector<ScoredTracks> scored;
    for (const std::string& path : options.predictions) {
      scored.push_back(score_tracks_streamed(options, path));
    }
    if (!options.track_plot.empty()) {
      // Every panel shows the first file's clip.
      for (std::size_t k = 0; k < scored.size(); ++k) {
        scored[k].plotted = scored.front().plotted;
        scored[k].plotted_frames =
            streamed_clip_frames(options, options.predictions[k], scored[k].plotted);
      }
    }
    return scored;
  } catch (const io::NotInTruthOrder& e) {
    std::vector<ScoredTracks> scored = score_tracks_in_memory(options);
    std::fprintf(stderr,
                 "earshot eval: the files are not in one order (%s): they were read whole for "
                 "the track metrics, with memory that grows with them\n",
                 e.what());
    return scored;
  }
}

void run_track_eval(const EvalOptions& options) {
  const std::vector<ScoredTracks> scored = score_tracks(options);
  std::printf("\nTracks (a track and a speaker correspond within %g deg; CLEAR-MOT, IDF1)\n",
              options.match_deg);
  std::printf("%-16s  %6s  %6s  %5s  %5s  %5s  %5s  %5s  %6s  %6s  %9s\n", "method", "MOTA", "MOTP",
              "IDF1", "IDP", "IDR", "IDSW", "FM", "tracks", "false", "missed");
  for (const ScoredTracks& s : scored) {
    const TrackMetrics& m = s.metrics;
    std::printf("%-16s  %6.3f  %6.2f  %5.3f  %5.3f  %5.3f  %5zu  %5zu  %6zu  %6zu  %4zu of %zu\n",
                s.name.c_str(), m.mota, m.motp_deg, m.idf1, m.idp, m.idr, m.identity_switches,
                m.fragmentations, m.tracks, m.false_tracks, m.missed_speakers, m.speakers);
  }
  std::printf("%-16s  median identity switches per speaker and clip:", "");
  for (const ScoredTracks& s : scored) std::printf(" %g", s.metrics.median_switches_per_speaker);
  std::printf("\n");
  if (!options.track_plot.empty()) {
    std::vector<NamedClip> panels;
    for (const ScoredTracks& s : scored) panels.push_back({s.name, s.plotted_frames});
    const FeatureConfig framing;
    const std::string& clip = scored.front().plotted;
    write_track_plot_svg(options.track_plot, clip, panels,
                         static_cast<double>(framing.hop) / framing.sample_rate_hz);
    std::printf("track plot (clip %s): %s\n", clip.c_str(), options.track_plot.c_str());
  }
}

struct MethodResult {
  std::string name;
  KnownCountMetrics known;
  PrecisionRecallCurve curve;
  QuietFrameScore quiet_at_threshold;
  QuietFrameScore quiet_at_best_f1;
};

void print_score(const KnownCountScore& s) {
  if (s.frames == 0) {
    std::printf("  %7s %5s", "-", "-");
  } else {
    std::printf("  %7.2f %5.3f", s.mae_deg, s.accuracy);
  }
}

// What the header line says of the ground truth.
struct TruthSummary {
  std::size_t clips = 0;
  std::size_t frames = 0;
  std::size_t by_count[3] = {0, 0, 0};  // N = 0, 1, >= 2
  std::size_t sources = 0;
};

// The curve keeps a point per 0.001 of precision or recall: a plot's worth, in bounded
// memory (AP and best F1 are taken over every distinct score all the same).
constexpr double kCurvePointStep = 1e-3;

// Scores one method from its frames, given one at a time by `next` (false at the end); the
// predictions' outcomes are sorted by score outside memory when they do not fit.
MethodResult score_method(const std::string& name, const EvalOptions& options,
                          const std::function<bool(EvaluatedFrame&)>& next, TruthSummary& summary) {
  summary = {};
  KnownCountAccumulator known(options.ea_deg);
  io::OutcomeSorter sorter;
  std::vector<ScoredOutcome> outcomes;
  QuietFrameScore quiet;
  EvaluatedFrame frame;
  while (next(frame)) {
    const std::size_t n = frame.true_azimuths_deg.size();
    ++summary.frames;
    ++summary.by_count[std::min<std::size_t>(n, 2)];
    summary.sources += n;
    known.add(frame);
    outcomes.clear();
    judge_frame(frame, options.ea_deg, outcomes);
    for (const ScoredOutcome& o : outcomes) sorter.add(o);
    count_quiet_frame(frame, options.threshold, quiet);
  }
  PrecisionRecallBuilder builder(summary.sources, quiet.frames, kCurvePointStep);
  sorter.drain([&builder](const ScoredOutcome& o) { builder.add(o); });
  MethodResult r{name, known.metrics(), builder.finish(), quiet, {}};
  r.quiet_at_best_f1 = r.curve.quiet_at_best_f1;
  return r;
}

// Every file streamed against the truth, a frame at a time.
std::vector<MethodResult> score_streamed(const EvalOptions& options, TruthSummary& summary) {
  std::vector<MethodResult> results;
  for (const std::string& path : options.predictions) {
    io::FrameStream stream(options.ground_truth, path);
    results.push_back(score_method(
        method_name(path), options, [&stream](EvaluatedFrame& f) { return stream.next(f); },
        summary));
    summary.clips = stream.clips();
  }
  return results;
}

// Every file read whole: any order of rows, at the cost of memory that grows with them.
std::vector<MethodResult> score_in_memory(const EvalOptions& options, TruthSummary& summary) {
  const io::GroundTruth truth = io::read_ground_truth(options.ground_truth);
  std::vector<MethodResult> results;
  for (const std::string& path : options.predictions) {
    std::vector<EvaluatedFrame> frames = io::join(truth, io::read_predictions(path, truth));
    std::size_t k = 0;
    results.push_back(score_method(
        method_name(path), options,
        [&](EvaluatedFrame& f) {
          if (k == frames.size()) return false;
          f = std::move(frames[k++]);
          return true;
        },
        summary));
  }
  summary.clips = truth.clips;
  return results;
}

void run_eval(const EvalOptions& options) {
  if (options.tracks) {  // its columns checked before any work
    require_speaker_ids(
        options,
        io::FrameStream(options.ground_truth, options.predictions.front()).has_speaker_ids());
  }
  // Read and score every file before printing anything.
  TruthSummary summary;
  std::vector<MethodResult> results;
  try {
    results = score_streamed(options, summary);
  } catch (const io::NotInTruthOrder& e) {
    results = score_in_memory(options, summary);  // a bad row is reported from here
    std::fprintf(stderr,
                 "earshot eval: the files are not in one order (%s): they were read whole, "
                 "with memory that grows with them\n",
                 e.what());
  }
  if (!options.plot.empty()) {
    std::vector<NamedCurve> curves;
    for (const MethodResult& r : results) curves.push_back({r.name, r.curve});
    write_pr_plot_svg(options.plot, curves,
                      "Precision / recall, unknown number of sources (E_a = " +
                          std::to_string(static_cast<int>(options.ea_deg)) + " deg)");
  }

  std::printf(
      "ground truth %s: %zu clips, %zu frames (N=0: %zu, N=1: %zu, N>=2: %zu), %zu sources\n\n",
      std::filesystem::path(options.ground_truth).filename().c_str(), summary.clips, summary.frames,
      summary.by_count[0], summary.by_count[1], summary.by_count[2], summary.sources);
  std::printf("Known number of sources (frames with N >= 1; E_a = %g deg)\n", options.ea_deg);
  std::printf("%-16s  %-13s  %-13s  %-13s\n", "", "overall", "N = 1", "N = 2");
  std::printf("%-16s  %7s %5s  %7s %5s  %7s %5s\n", "method", "MAE", "ACC", "MAE", "ACC", "MAE",
              "ACC");
  for (const MethodResult& r : results) {
    std::printf("%-16s", r.name.c_str());
    print_score(r.known.overall);
    print_score(r.known.one_source);
    print_score(r.known.two_sources);
    std::printf("\n");
  }
  std::printf("%-16s  %7zu %5s  %7zu %5s  %7zu %5s  (frames)\n", "",
              results.front().known.overall.frames, "", results.front().known.one_source.frames, "",
              results.front().known.two_sources.frames, "");

  std::printf("\nUnknown number of sources (all frames; threshold swept)\n");
  std::printf("%-16s  %6s  %6s  %9s  %9s  %9s  %11s\n", "method", "AP", "bestF1", "precision",
              "recall", "threshold", "predictions");
  for (const MethodResult& r : results) {
    std::printf("%-16s  %6.3f  %6.3f  %9.3f  %9.3f  %9.4f  %11zu\n", r.name.c_str(),
                r.curve.average_precision, r.curve.best_f1.f1, r.curve.best_f1.precision,
                r.curve.best_f1.recall, r.curve.best_f1.threshold, r.curve.predictions);
  }

  // Phantom speakers: a frame without a source that reports one. The networks' scores are
  // likelihoods, so --threshold is earshotd's own; the baselines' scores have their own
  // scale, for which the best-F1 threshold is the fair comparison.
  std::printf("\nFrames without a source (N = 0): share with a detection\n");
  std::printf("%-16s  %11s  %11s\n", "method", "at xi", "at bestF1");
  for (const MethodResult& r : results) {
    std::printf("%-16s  %11.4f  %11.4f\n", r.name.c_str(), r.quiet_at_threshold.rate(),
                r.quiet_at_best_f1.rate());
  }
  std::printf("%-16s  %11zu  %11s  (frames; xi = %g)\n", "",
              results.front().quiet_at_threshold.frames, "", options.threshold);
  if (!options.plot.empty()) std::printf("\nprecision/recall plot: %s\n", options.plot.c_str());
  if (options.tracks) run_track_eval(options);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto options = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Score predictions (earshot localize CSV) against per-frame ground truth");
  cmd->add_option("--gt", options->ground_truth,
                  "Ground truth CSV: clip,frame,n_sources,azimuths_deg")
      ->required();
  cmd->add_option("predictions", options->predictions,
                  "Prediction CSV files, one per method (named by file name)")
      ->required();
  cmd->add_option("--ea", options->ea_deg, "Admissible error E_a in degrees")
      ->check(CLI::Range(0.0, 180.0) & io::kFinite)
      ->capture_default_str();
  cmd->add_option("--threshold", options->threshold,
                  "Detection threshold xi for the share of source-free frames with a detection "
                  "(earshotd's default)")
      ->check(CLI::Range(0.0, 1.0) & io::kFinite)
      ->capture_default_str();
  cmd->add_option("--plot", options->plot, "Write the precision/recall curves as SVG")
      ->check([](const std::string& path) {
        return std::filesystem::path(path).extension() == ".svg"
                   ? std::string()
                   : std::string("the plot is written as SVG: give a path ending in .svg");
      });
  cmd->add_flag("--tracks", options->tracks,
                "Also score the tracks: prediction files from `earshot localize --track`, truth "
                "with speaker ids (`earshot sim`); MOTA, MOTP, IDF1, switches, fragmentations");
  cmd->add_option("--match-deg", options->match_deg,
                  "--tracks: a track and a speaker correspond when at most this far apart")
      ->check(CLI::Range(0.0, 180.0) & io::kFinite)
      ->capture_default_str();
  const auto svg_only = [](const std::string& path) {
    return std::filesystem::path(path).extension() == ".svg"
               ? std::string()
               : std::string("the plot is written as SVG: give a path ending in .svg");
  };
  cmd->add_option("--track-plot", options->track_plot,
                  "--tracks: draw one clip's tracks against its speakers over time as SVG")
      ->check(svg_only);
  cmd->add_option("--track-clip", options->track_clip,
                  "--track-plot: the clip to draw (default: the first with the most speakers)");
  cmd->callback([options] {
    if ((!options->track_plot.empty() || !options->track_clip.empty()) && !options->tracks) {
      throw CLI::ValidationError("--track-plot/--track-clip", "need --tracks");
    }
    run_eval(*options);
  });
}

}  // namespace earshot::tools
