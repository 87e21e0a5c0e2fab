#include "eval_command.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "earshot/core/evaluation.hpp"
#include "earshot/io/cli_checks.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "pr_plot.hpp"

namespace earshot::tools {

namespace {

struct EvalOptions {
  std::string ground_truth;
  std::vector<std::string> predictions;
  double ea_deg = 5.0;
  double threshold = 0.5;  // earshotd's default localization.threshold
  std::string plot;
};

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

void run_eval(const EvalOptions& options) {
  const io::GroundTruth truth = io::read_ground_truth(options.ground_truth);
  // Read and score every file before printing anything.
  std::vector<MethodResult> results;
  for (const std::string& path : options.predictions) {
    const std::vector<EvaluatedFrame> frames = io::join(truth, io::read_predictions(path, truth));
    MethodResult r{std::filesystem::path(path).stem().string(),
                   evaluate_known_count(frames, options.ea_deg),
                   evaluate_unknown_count(frames, options.ea_deg),
                   evaluate_quiet_frames(frames, options.threshold),
                   {}};
    r.quiet_at_best_f1 = evaluate_quiet_frames(frames, r.curve.best_f1.threshold);
    results.push_back(std::move(r));
  }
  if (!options.plot.empty()) {
    std::vector<NamedCurve> curves;
    for (const MethodResult& r : results) curves.push_back({r.name, r.curve});
    write_pr_plot_svg(options.plot, curves,
                      "Precision / recall, unknown number of sources (E_a = " +
                          std::to_string(static_cast<int>(options.ea_deg)) + " deg)");
  }

  std::size_t by_count[3] = {0, 0, 0};
  std::size_t sources = 0;
  for (const auto& [key, azimuths] : truth.frames) {
    by_count[std::min<std::size_t>(azimuths.size(), 2)] += 1;
    sources += azimuths.size();
  }
  std::printf(
      "ground truth %s: %zu clips, %zu frames (N=0: %zu, N=1: %zu, N>=2: %zu), %zu sources\n\n",
      std::filesystem::path(options.ground_truth).filename().c_str(), truth.clips,
      truth.frames.size(), by_count[0], by_count[1], by_count[2], sources);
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
  cmd->callback([options] { run_eval(*options); });
}

}  // namespace earshot::tools
