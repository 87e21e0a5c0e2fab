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
#include "earshot/core/framing.hpp"
#include "earshot/core/quantization.hpp"
#include "earshot/core/quantized_networks.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/io/model_file.hpp"
#include "progress_bar.hpp"

namespace earshot::tools {

namespace {

struct QuantizeOptions {
  std::string model;
  std::vector<std::string> calibration;
  std::string out;
  std::string array = "pepper";
  std::size_t max_frames = 4000;
};

// Every .wav under the given files and folders, sorted within each folder.
std::vector<std::filesystem::path> calibration_files(const std::vector<std::string>& inputs) {
  std::vector<std::filesystem::path> files;
  for (const std::string& input : inputs) {
    if (std::filesystem::is_directory(input)) {
      std::vector<std::filesystem::path> found;
      for (const auto& entry : std::filesystem::recursive_directory_iterator(input)) {
        if (entry.is_regular_file() && entry.path().extension() == ".wav") found.push_back(entry.path());
      }
      if (found.empty()) throw io::FileError("'" + input + "': no .wav files in this folder");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::is_regular_file(input)) {
      files.emplace_back(input);
    } else {
      throw io::FileError("'" + input + "': no such file or folder");
    }
  }
  return files;
}

// The metadata without a [quantization] table an earlier run appended.
std::string without_quantization(const std::string& metadata) {
  const std::string::size_type at = metadata.find("\n[quantization]");
  return at == std::string::npos ? metadata : metadata.substr(0, at + 1);
}

struct Frame {
  std::size_t clip;
  std::size_t index;
};

void run_quantize(const QuantizeOptions& options) {
  io::ModelFile model = io::read_model_file(options.model);
  const ArrayGeometry array = io::resolve_array(options.array);
  const FeatureConfig features;
  io::check_model_matches(model, options.model, array, features);
  for (auto it = model.tensors.begin(); it != model.tensors.end();) {
    it = is_quantization_tensor(it->first) ? model.tensors.erase(it) : std::next(it);
  }
  std::unique_ptr<Network> network = make_network(model.architecture, model.tensors, features);

  io::AudioRequirements required;
  required.sample_rate_hz = features.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = features.window;
  std::vector<io::AudioClip> clips;
  std::vector<Frame> frames;
  for (const std::filesystem::path& file : calibration_files(options.calibration)) {
    clips.push_back(io::read_audio_file(file, required));
    for (std::size_t f = 0; f < frame_count(clips.back().frames, features); ++f) {
      frames.push_back({clips.size() - 1, f});
    }
  }
  // At most max_frames, spread evenly over the whole set.
  if (frames.size() > options.max_frames) {
    std::vector<Frame> kept;
    for (std::size_t i = 0; i < options.max_frames; ++i) {
      kept.push_back(frames[i * frames.size() / options.max_frames]);
    }
    frames = std::move(kept);
  }

  FeatureExtractor extractor(array, features, model.feature_kind, scalar_feature_kernels());
  std::vector<float> x(extractor.output_size());
  std::vector<float> y(kAzimuthBins);
  auto features_of = [&](const Frame& frame) {
    const io::AudioClip& clip = clips[frame.clip];
    extractor.compute({clip.interleaved.data() + frame_start(frame.index, features) * array.size(),
                       extractor.input_size()},
                      x);
  };
  ActivationRanges ranges(*network);
  {
    ProgressBar progress("calibrating", frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      features_of(frames[i]);
      network->forward(x, y);
      progress.update(i + 1);
    }
  }
  ranges.stop();
  for (auto& [name, tensor] : quantize_tensors(model.architecture, model.tensors, ranges.largest())) {
    model.tensors.emplace(name, std::move(tensor));
  }

  // How far int8 lands from float on the same frames (every ISA gives the same integers).
  std::unique_ptr<Network> quantized =
      make_int8_network(model.architecture, model.tensors, features);
  std::vector<float> y8(kAzimuthBins);
  double largest = 0.0, total = 0.0;
  {
    ProgressBar progress("checking int8", frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      features_of(frames[i]);
      network->forward(x, y);
      quantized->forward(x, y8);
      for (std::size_t a = 0; a < kAzimuthBins; ++a) {
        const double d = std::abs(static_cast<double>(y8[a]) - y[a]);
        largest = std::max(largest, d);
        total += d;
      }
      progress.update(i + 1);
    }
  }
  const double mean = frames.empty() ? 0.0 : total / static_cast<double>(frames.size() * kAzimuthBins);

  std::string sets;
  for (const std::string& c : options.calibration) {
    sets += (sets.empty() ? "\"" : ", \"") + c + "\"";
  }
  char text[512];
  std::snprintf(text, sizeof text,
                "\n[quantization]\n"
                "scheme = \"int8 weights per output channel, 7-bit activations per tensor, "
                "int32 sums (docs/QUANTIZATION.md)\"\n"
                "calibration = [%s]\n"
                "calibration_frames = %zu\n"
                "statistic = \"largest magnitude\"\n"
                "largest_likelihood_difference = %.6f\n"
                "mean_likelihood_difference = %.6f\n",
                sets.c_str(), frames.size(), largest, mean);
  model.metadata = without_quantization(model.metadata) + text;
  io::write_model_file(options.out, model);
  std::printf("%s: %s quantized on %zu frames of %zu file(s); int8 vs float likelihood: largest "
              "difference %.4f, mean %.5f\n",
              options.out.c_str(), to_string(model.architecture), frames.size(), clips.size(),
              largest, mean);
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
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([options] { run_quantize(*options); });
}

}  // namespace earshot::tools
