#include "features_command.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/io/npy_file.hpp"
#include "progress_bar.hpp"

namespace earshot::tools {

namespace {

struct FeaturesOptions {
  std::string kind = "gccfb";
  std::string array = "pepper";
  std::string input;
  std::string output;
};

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string text;
  for (std::size_t d : shape) text += "[" + std::to_string(d) + "]";
  return text;
}

// The delay with the largest value summed over bands, per frame and pair; the median
// over frames is a quick sanity check of where the sound comes from.
std::vector<int> median_peak_delay(const std::vector<float>& features, std::size_t frames,
                                   std::size_t pairs, std::size_t bands, std::size_t delays) {
  const int max_delay = static_cast<int>(delays / 2);
  std::vector<int> medians;
  std::vector<int> peaks(frames);
  std::vector<float> summed(delays);
  for (std::size_t p = 0; p < pairs; ++p) {
    for (std::size_t f = 0; f < frames; ++f) {
      std::fill(summed.begin(), summed.end(), 0.0f);
      const float* block = features.data() + (f * pairs + p) * bands * delays;
      for (std::size_t b = 0; b < bands; ++b) {
        for (std::size_t d = 0; d < delays; ++d) summed[d] += block[b * delays + d];
      }
      peaks[f] = static_cast<int>(std::max_element(summed.begin(), summed.end()) - summed.begin()) -
                 max_delay;
    }
    std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(frames / 2),
                     peaks.end());
    medians.push_back(peaks[frames / 2]);
  }
  return medians;
}

void run_features(const FeaturesOptions& options) {
  const FeatureKind kind = feature_kind_from_string(options.kind);
  const ArrayGeometry array = io::resolve_array(options.array);
  const FeatureConfig config;
  io::AudioRequirements required;
  required.sample_rate_hz = config.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = config.window;
  const io::AudioClip clip = io::read_audio_file(options.input, required);

  FeatureExtractor extractor(array, config, kind);
  const std::size_t frames = frame_count(clip.frames, config);
  const std::size_t per_frame = extractor.output_size();
  std::vector<float> features(frames * per_frame);

  ProgressBar progress("features", frames);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t f = 0; f < frames; ++f) {
    const std::size_t first = frame_start(f, config) * array.size();
    extractor.compute({clip.interleaved.data() + first, extractor.input_size()},
                      {features.data() + f * per_frame, per_frame});
    progress.update(f + 1);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.finish();

  std::vector<std::size_t> shape{frames};
  for (std::size_t d : extractor.frame_shape()) shape.push_back(d);
  io::write_npy(options.output, shape, features);

  const std::size_t pairs = extractor.pair_count();
  const std::size_t delays = config.delay_count();
  const std::size_t bands = kind == FeatureKind::gccfb ? config.mel_bands : 1;
  std::printf("%s: %zu channels, %d Hz, %.3f s -> %s\n",
              std::filesystem::path(options.input).filename().c_str(), array.size(),
              clip.sample_rate_hz, static_cast<double>(clip.frames) / clip.sample_rate_hz,
              options.output.c_str());
  std::printf("  %s %s float32 (array '%s', %s kernels, %.3f ms per frame)\n", to_string(kind),
              shape_text(shape).c_str(), array.name().c_str(), extractor.kernels().name,
              1e3 * seconds / static_cast<double>(frames));
  std::printf("  peak delay per pair, median over frames (samples; + = reaches j later):\n   ");
  const std::vector<int> medians = median_peak_delay(features, frames, pairs, bands, delays);
  for (std::size_t p = 0; p < pairs; ++p) {
    std::printf(" (%zu,%zu) %+d", extractor.pairs()[p].i, extractor.pairs()[p].j, medians[p]);
  }
  std::printf("\n");
}

}  // namespace

void add_features_command(CLI::App& app) {
  auto options = std::make_shared<FeaturesOptions>();
  CLI::App* cmd = app.add_subcommand(
      "features", "Compute GCC-PHAT or GCCFB features of every frame of an audio file");
  cmd->add_option("--kind", options->kind, "Feature kind")
      ->check(CLI::IsMember({"gccfb", "gcc"}))
      ->capture_default_str();
  cmd->add_option("--array", options->array, "Array geometry: 'pepper' or a TOML geometry file")
      ->capture_default_str();
  cmd->add_option("input", options->input,
                  "Audio file (WAV or FLAC, 48 kHz, one channel per "
                  "microphone)")
      ->required();
  cmd->add_option("--out,-o", options->output,
                  "Output .npy: float32 [frames][6][40][51] (gccfb) or [frames][6][51] (gcc)")
      ->required();
  cmd->callback([options] { run_features(*options); });
}

}  // namespace earshot::tools
