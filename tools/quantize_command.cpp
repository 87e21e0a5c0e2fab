#include "quantize_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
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
#include "progress_bar.hpp"
#include "recording_frames.hpp"

namespace earshot::tools {

namespace {

struct QuantizeOptions {
  std::string model;
  std::vector<std::string> calibration;
  std::string out;
  std::string array = "pepper";
  std::size_t max_frames = 4000;
};

// A TOML basic string: paths may hold quotes, backslashes or control characters.
std::string toml_string(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

void run_quantize(const QuantizeOptions& options) {
  io::ModelFile model = io::read_model_file(options.model);
  const ArrayGeometry array = io::resolve_array(options.array);
  const FeatureConfig features;
  io::check_model_matches(model, options.model, array, features);
  for (auto it = model.tensors.begin(); it != model.tensors.end();) {
    it = is_quantization_tensor(it->first) ? model.tensors.erase(it) : std::next(it);
  }
  std::unique_ptr<Network> network = make_network(model.architecture, model.tensors, features);

  const RecordingFrames frames(options.calibration, array, features, options.max_frames);
  FeatureExtractor extractor(array, features, model.feature_kind, scalar_feature_kernels());
  std::vector<float> x(extractor.output_size());
  std::vector<float> y(kAzimuthBins);
  ActivationRanges ranges(*network);
  {
    ProgressBar progress("calibrating", frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      extractor.compute(frames.window(i), x);
      network->forward(x, y);
      progress.update(i + 1);
    }
  }
  ranges.stop();
  for (auto& [name, tensor] :
       quantize_tensors(model.architecture, model.tensors, ranges.largest())) {
    model.tensors.emplace(name, std::move(tensor));
  }

  // How far int8 lands from float on the same frames (every ISA gives the same integers).
  std::unique_ptr<Network> quantized =
      make_int8_network(model.architecture, model.tensors, features);
  const LikelihoodDifference difference =
      int8_float_difference(frames, extractor, *network, *quantized, "checking int8");

  // Which sets, by the last two parts of their paths ("valid/audio"): the metadata holds
  // no path of the machine that quantized the model.
  std::string sets;
  for (const std::string& c : options.calibration) {
    const std::filesystem::path p = std::filesystem::path(c).lexically_normal();
    const std::filesystem::path leaf = p.has_filename() ? p : p.parent_path();
    sets += (sets.empty() ? "" : ", ") +
            toml_string((leaf.parent_path().filename() / leaf.filename()).string());
  }
  char numbers[160];
  std::snprintf(numbers, sizeof numbers,
                "calibration_frames = %zu\nlargest_likelihood_difference = %.6f\n"
                "mean_likelihood_difference = %.6f\n",
                frames.size(), difference.largest, difference.mean);
  // MLP-GCC's plain GCC-PHAT input takes two bytes (int8_kernels.hpp).
  const char* input =
      model.architecture == NetworkArchitecture::mlp_gcc ? ", the input in two bytes" : "";
  const std::string text =
      "\n[quantization]\n"
      "scheme = \"int8 weights per output channel, 7-bit activations per tensor" +
      std::string(input) +
      ", int32 sums "
      "(docs/QUANTIZATION.md)\"\n"
      "statistic = \"largest magnitude, over the frames the signal gate lets through\"\n"
      "calibration = [" +
      sets + "]\n" + numbers;
  // An earlier run's [quantization] table replaced; the tables after it (a [detection]
  // threshold set since) are kept.
  model.metadata = io::metadata_without_table(model.metadata, "[quantization]") + "\n" + text;
  io::write_model_file(options.out, model);
  if (model.detection_threshold) {
    // Kept, but it was chosen on the int8 arithmetic of the tensors just replaced.
    std::fprintf(stderr,
                 "earshot quantize: %s keeps its detection threshold %.4g, chosen with the int8 "
                 "tensors it had before: check it again (scripts/choose_threshold.py)\n",
                 options.out.c_str(), *model.detection_threshold);
  }
  std::printf(
      "%s: %s quantized on %zu frames of %zu file(s) (%zu left out by the signal gate); int8 vs "
      "float likelihood: largest difference %.4f, mean %.5f\n",
      options.out.c_str(), to_string(model.architecture), frames.size(), frames.file_count(),
      frames.gated(), difference.largest, difference.mean);
}

}  // namespace

void add_quantize_command(CLI::App& app) {
  auto options = std::make_shared<QuantizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "quantize", "Add int8 tensors to a model, calibrated on recordings (docs/QUANTIZATION.md)");
  cmd->add_option("model", options->model, "Float model file (.eshm)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration", options->calibration,
                  "Calibration recordings: WAV files or folders of them (e.g. a simulated "
                  "validation split)")
      ->required();
  cmd->add_option("--out", options->out, "Quantized model file to write")->required();
  cmd->add_option("--array", options->array, "Array geometry the model must match")
      ->capture_default_str();
  cmd->add_option("--max-frames", options->max_frames,
                  "Calibrate on at most this many frames, spread evenly over the set")
      ->check(io::kPositiveCount)
      ->capture_default_str();
  cmd->callback([options] { run_quantize(*options); });
}

}  // namespace earshot::tools
