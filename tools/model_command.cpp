#include "model_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/quantization.hpp"
#include "earshot/core/quantized_networks.hpp"
#include "earshot/io/cli_checks.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/io/model_file.hpp"
#include "earshot/io/npy_file.hpp"
#include "progress_bar.hpp"
#include "recording_frames.hpp"

namespace earshot::tools {

namespace {

struct ModelOptions {
  std::string path;
  std::string array = "pepper";
  std::string golden;
  double tolerance = 1e-4;
  std::vector<std::string> compare;  // recordings for --int8-vs-float
  std::size_t max_frames = 0;
  std::optional<double> set_threshold;  // --set-threshold: write the model with it to --out
  std::string chosen_on;
  std::optional<std::size_t> average_frames;  // with --set-threshold: the frames it was chosen for
  std::string out;
};

// " for maps averaged over K frames" when the threshold was chosen for them, else "".
std::string averaged_text(const io::ModelFile& model) {
  if (!model.average_frames || *model.average_frames == 1) return "";
  return ", for maps averaged over " + std::to_string(*model.average_frames) + " frames";
}

// The model with its detection threshold set, written to options.out.
void write_with_threshold(io::ModelFile model, const ModelOptions& options) {
  if (options.out.empty() || options.chosen_on.empty()) {
    throw CLI::ValidationError("--set-threshold",
                               "needs --chosen-on (the validation split) and --out");
  }
  try {
    io::set_detection_threshold(model, *options.set_threshold, options.chosen_on,
                                options.average_frames);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--set-threshold", e.what());
  }
  io::write_model_file(options.out, model);
  std::printf("%s: detection threshold %.4g (chosen on %s%s)\n", options.out.c_str(),
              *model.detection_threshold, model.threshold_chosen_on.c_str(),
              averaged_text(model).c_str());
}

// The largest and mean |int8 - float| likelihood over every frame of the recordings.
void int8_vs_float(const io::ModelFile& model, const ArrayGeometry& array,
                   const ModelOptions& options) {
  if (!has_int8_tensors(model.architecture, model.tensors)) {
    throw io::FileError("'" + options.path + "': the model has no int8 tensors (earshot quantize)");
  }
  const FeatureConfig features;
  const RecordingFrames frames(options.compare, array, features, options.max_frames);
  FeatureExtractor extractor(array, features, model.feature_kind);
  auto reference = make_network(model.architecture, model.tensors, features);
  auto quantized = make_int8_network(model.architecture, model.tensors, features);
  const LikelihoodDifference d =
      int8_float_difference(frames, extractor, *reference, *quantized, "int8 vs float");
  std::printf(
      "int8 vs float: %zu frames of %zu file(s); likelihood difference largest %.4f "
      "(%s, azimuth %zu), mean %.5f\n",
      frames.size(), frames.file_count(), d.largest,
      frames.size() ? frames.describe(d.frame).c_str() : "-", d.azimuth, d.mean);
}

// The largest |C++ - PyTorch| over the golden frames.
double golden_difference(Network& network, const std::string& prefix) {
  const io::NpyArray input = io::read_npy(prefix + "-input.npy");
  const io::NpyArray output = io::read_npy(prefix + "-output.npy");
  const std::size_t frames = input.shape.empty() ? 0 : input.shape[0];
  if (frames == 0 || input.values.size() != frames * network.input_size() ||
      output.values.size() != frames * kAzimuthBins) {
    throw io::FileError("'" + prefix + "-input.npy' / '-output.npy': expected [frames] x " +
                        std::to_string(network.input_size()) +
                        " inputs and [frames][360] "
                        "outputs for this network");
  }
  std::vector<float> y(kAzimuthBins);
  double worst = 0.0;
  for (std::size_t f = 0; f < frames; ++f) {
    network.forward({input.values.data() + f * network.input_size(), network.input_size()}, y);
    for (std::size_t i = 0; i < kAzimuthBins; ++i) {
      worst = std::max(worst,
                       std::abs(static_cast<double>(y[i]) - output.values[f * kAzimuthBins + i]));
    }
  }
  std::printf("golden: %zu frames, largest difference from PyTorch %.3g\n", frames, worst);
  return worst;
}

int run_model(const ModelOptions& options) {
  const io::ModelFile model = io::read_model_file(options.path);
  const ArrayGeometry array = io::resolve_array(options.array);
  io::check_model_matches(model, options.path, array, FeatureConfig{});
  std::unique_ptr<Network> network = make_network(model.architecture, model.tensors);
  std::printf("%s: %s, %s features, array '%s' (%zu microphones)\n", options.path.c_str(),
              to_string(model.architecture), to_string(model.feature_kind),
              model.array_name.c_str(), model.positions.size());
  std::printf("  %zu parameters, %.1f M multiply-accumulates per frame\n",
              network->parameter_count(),
              static_cast<double>(network->multiply_accumulates()) / 1e6);
  std::printf("  int8 tensors: %s\n", has_int8_tensors(model.architecture, model.tensors)
                                          ? "yes (the default precision)"
                                          : "no (float only: `earshot quantize` adds them)");
  if (model.detection_threshold) {
    std::printf(
        "  detection threshold: %.4g (chosen on %s%s)\n", *model.detection_threshold,
        model.threshold_chosen_on.empty() ? "an unnamed split" : model.threshold_chosen_on.c_str(),
        averaged_text(model).c_str());
  } else {
    std::printf("  detection threshold: none (earshotd and localize --track use %.1f)\n",
                kDefaultDetectionThreshold);
  }
  // How it was made: the [training] and [quantization] tables as train/ and `earshot
  // quantize` wrote them ([detection] is the line above).
  std::istringstream lines(model.metadata);
  bool shown = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind('[', 0) == 0) {
      shown = line.rfind("[training", 0) == 0 || line.rfind("[quantization", 0) == 0;
    }
    if (shown) std::printf("  %s\n", line.c_str());
  }
  if (!options.compare.empty()) int8_vs_float(model, array, options);
  if (!options.golden.empty() && golden_difference(*network, options.golden) > options.tolerance) {
    std::fprintf(stderr,
                 "earshot model: the C++ forward pass differs from PyTorch's by more "
                 "than %g\n",
                 options.tolerance);
    return 1;
  }
  // Last, so that a model failing its golden check is never written.
  if (options.set_threshold) write_with_threshold(model, options);
  return 0;
}

}  // namespace

void add_model_command(CLI::App& app) {
  auto options = std::make_shared<ModelOptions>();
  CLI::App* cmd =
      app.add_subcommand("model",
                         "Describe a model file; with --golden, check the C++ forward pass against "
                         "PyTorch's outputs");
  cmd->add_option("file", options->path, "Model file (.eshm)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--array", options->array, "Array geometry the model must match")
      ->capture_default_str();
  cmd->add_option("--golden", options->golden,
                  "PREFIX of PREFIX-input.npy and PREFIX-output.npy (train/train.py --golden)");
  cmd->add_option("--tolerance", options->tolerance, "Largest allowed difference")
      ->capture_default_str();
  cmd->add_option("--int8-vs-float", options->compare,
                  "Recordings (WAV files or folders): report the largest and mean difference "
                  "between the int8 and float likelihoods over all their frames");
  cmd->add_option("--max-frames", options->max_frames,
                  "With --int8-vs-float: at most this many frames, spread evenly (0: all)")
      ->check(io::kCount)
      ->capture_default_str();
  CLI::Option* set_threshold =
      cmd->add_option("--set-threshold", options->set_threshold,
                      "Write the model, with this detection threshold (xi, between 0 and 1) in its "
                      "metadata, to --out; earshotd and localize --track then use it by default")
          ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--chosen-on", options->chosen_on,
                  "With --set-threshold: the validation split the threshold was chosen on");
  cmd->add_option("--average-frames", options->average_frames,
                  "With --set-threshold: the threshold was chosen for likelihood maps averaged "
                  "over this many frames (localize --average-frames); earshotd and localize then "
                  "average as many by default (omitted: each frame alone)")
      ->needs(set_threshold);  // alone it would be dropped without a word
  cmd->add_option("--out", options->out, "With --set-threshold: the model file to write");
  cmd->callback([options] {
    if (const int code = run_model(*options); code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace earshot::tools
