#include "localize_command.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/core/isa.hpp"
#include "earshot/core/signal_gate.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/io/localization_methods.hpp"
#include "progress_bar.hpp"

namespace earshot::tools {

namespace {

struct LocalizeOptions {
  std::string method = "srp-phat";
  std::optional<float> threshold;
  std::string array = "pepper";
  std::string noise;
  std::string model;
  std::string precision = "int8";
  std::string isa = "auto";
  SignalGateOptions gate;
  std::vector<std::string> inputs;
};

struct Row {
  std::string clip;
  std::size_t frame;
  Prediction prediction;
};

io::MethodOptions method_options(const LocalizeOptions& options) {
  io::MethodOptions method;
  method.model = options.model;
  method.noise = options.noise;
  method.network.precision = precision_from_string(options.precision);
  method.network.isa = isa_of_setting(options.isa);
  return method;
}

void run_localize(const LocalizeOptions& options) {
  const ArrayGeometry array = io::resolve_array(options.array);
  const FeatureConfig framing;
  std::unique_ptr<Localizer> localizer =
      io::make_localizer(options.method, array, method_options(options));
  DecodeOptions decode;
  // By default list every local maximum (baseline scores are not calibrated
  // likelihoods) and let `earshot eval` sweep the threshold.
  decode.threshold = options.threshold.value_or(0.0f);

  // Read every file first: a bad one fails the run before anything is printed.
  io::AudioRequirements required;
  required.sample_rate_hz = framing.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = framing.window;
  std::vector<io::AudioClip> clips;
  std::vector<std::string> names;
  std::set<std::string> seen;
  std::size_t total_frames = 0;
  for (const std::string& input : options.inputs) {
    const std::string name = std::filesystem::path(input).stem().string();
    if (!seen.insert(name).second) {
      throw std::invalid_argument("clip name '" + name + "' given twice ('" + input +
                                  "'): clips are named by file name without extension");
    }
    clips.push_back(io::read_audio_file(input, required));
    names.push_back(name);
    total_frames += frame_count(clips.back().frames, framing);
  }

  std::vector<Row> rows;
  std::vector<float> scores(kAzimuthBins);
  std::array<Prediction, 10> found{};
  ProgressBar progress(localizer->name(), total_frames);
  std::size_t done = 0, quiet = 0, dead_channel = 0;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const std::size_t frames = frame_count(clips[c].frames, framing);
    for (std::size_t f = 0; f < frames; ++f) {
      const float* window = clips[c].interleaved.data() + frame_start(f, framing) * array.size();
      // As earshotd: frames the signal gate closes on have no prediction.
      const GateVerdict gate =
          gate_frame({window, localizer->input_size()}, array.size(), options.gate).verdict;
      if (gate != GateVerdict::open) {
        ++(gate == GateVerdict::quiet ? quiet : dead_channel);
        progress.update(++done);
        continue;
      }
      localizer->localize({window, localizer->input_size()}, scores);
      const std::size_t n = decode_likelihood(scores, decode, found);
      for (std::size_t k = 0; k < n; ++k) rows.push_back({names[c], f, found[k]});
      progress.update(++done);
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.finish();

  std::printf("clip,frame,azimuth_deg,score\n");
  for (const Row& row : rows) {
    std::printf("%s,%zu,%.1f,%.6f\n", row.clip.c_str(), row.frame, row.prediction.azimuth_deg,
                static_cast<double>(row.prediction.score));
  }
  std::fprintf(stderr, "%s: %zu frames of %zu file(s), %.2f ms per frame",
               localizer->name().c_str(), total_frames, clips.size(),
               total_frames > 0 ? 1e3 * seconds / static_cast<double>(total_frames) : 0.0);
  if (quiet + dead_channel > 0) {
    std::fprintf(stderr, "; the signal gate kept %zu quiet frames and %zu with a dead microphone",
                 quiet, dead_channel);
  }
  std::fprintf(stderr, "\n");
}

}  // namespace

void add_localize_command(CLI::App& app) {
  auto options = std::make_shared<LocalizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "localize", "Detect and localize sources in every frame; CSV clip,frame,azimuth_deg,score");
  cmd->add_option("--method", options->method, "Localization method")
      ->check(CLI::IsMember(io::method_names()))
      ->capture_default_str();
  cmd->add_option("--threshold", options->threshold,
                  "Report peaks scoring above XI (default 0: every local maximum, at most 10 "
                  "per frame)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--array", options->array, "Array geometry: 'pepper' or a TOML geometry file")
      ->capture_default_str();
  cmd->add_option("--noise", options->noise,
                  "Noise-only recording of the array, for gevd-music's noise covariance");
  cmd->add_option("--model", options->model,
                  "Network model file for tsnn, cnn, mlp (default: the shipped model)");
  cmd->add_option("--precision", options->precision,
                  "Network arithmetic: int8 (the quantized model) or float (the reference)")
      ->check(CLI::IsMember({"int8", "float"}))
      ->capture_default_str();
  cmd->add_option("--isa", options->isa,
                  "SIMD kernels: auto (the best here, or $EARSHOT_ISA), scalar, sse41, avx2, "
                  "avx512, neon, neon-dotprod")
      ->capture_default_str();
  cmd->add_option("--min-level-dbfs", options->gate.min_level_dbfs,
                  "Frames quieter than this (RMS over all channels, dBFS) have no prediction")
      ->check(CLI::Range(-200.0, 0.0))
      ->capture_default_str();
  cmd->add_option("--dead-channel-db", options->gate.dead_channel_db,
                  "Frames with a channel this many dB below the loudest have no prediction "
                  "(0: never)")
      ->check(CLI::Range(0.0, 200.0))
      ->capture_default_str();
  cmd->add_option("files", options->inputs, "Audio files (48 kHz, one channel per microphone)")
      ->required();
  cmd->callback([options] { run_localize(*options); });
}

}  // namespace earshot::tools
