#include "features_command.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/audio_windows.hpp"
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
// over frames is a quick sanity check of where the sound comes from. Counted per delay,
// so that the median needs no list of every frame's peaks.
class PeakDelayMedian {
 public:
  PeakDelayMedian(std::size_t pairs, std::size_t bands, std::size_t delays)
      : pairs_(pairs), bands_(bands), delays_(delays), counts_(pairs * delays), summed_(delays) {}

  void add(std::span<const float> frame) {  // [pairs][bands][delays]
    for (std::size_t p = 0; p < pairs_; ++p) {
      std::fill(summed_.begin(), summed_.end(), 0.0f);
      const float* block = frame.data() + p * bands_ * delays_;
      for (std::size_t b = 0; b < bands_; ++b) {
        for (std::size_t d = 0; d < delays_; ++d) summed_[d] += block[b * delays_ + d];
      }
      const auto peak = std::max_element(summed_.begin(), summed_.end()) - summed_.begin();
      ++counts_[p * delays_ + static_cast<std::size_t>(peak)];
    }
    ++frames_;
  }

  // Per pair, the peak of rank frames / 2 in sorted order (samples; + = reaches j later).
  std::vector<int> medians() const {
    std::vector<int> result;
    for (std::size_t p = 0; p < pairs_; ++p) {
      std::size_t below = 0, d = 0;
      while (d + 1 < delays_ && below + counts_[p * delays_ + d] <= frames_ / 2) {
        below += counts_[p * delays_ + d++];
      }
      result.push_back(static_cast<int>(d) - static_cast<int>(delays_ / 2));
    }
    return result;
  }

 private:
  std::size_t pairs_, bands_, delays_, frames_ = 0;
  std::vector<std::size_t> counts_;
  std::vector<float> summed_;
};

// A frame at a time, from the audio file to the .npy file: the memory is one window and
// one frame's features, whatever the length of the file.
void run_features(const FeaturesOptions& options) {
  const FeatureKind kind = feature_kind_from_string(options.kind);
  const ArrayGeometry array = io::resolve_array(options.array);
  const FeatureConfig config;
  io::AudioRequirements required;
  required.sample_rate_hz = config.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = config.window;
  io::AudioFileReader reader(options.input, required);
  const int sample_rate_hz = reader.sample_rate_hz();
  const std::size_t samples = reader.frames();
  io::AudioWindows windows(std::move(reader), config);

  FeatureExtractor extractor(array, config, kind);
  const std::size_t frames = windows.frames();
  const std::size_t pairs = extractor.pair_count();
  const std::size_t delays = config.delay_count();
  const std::size_t bands = kind == FeatureKind::gccfb ? config.mel_bands : 1;
  std::vector<float> features(extractor.output_size());
  PeakDelayMedian peaks(pairs, bands, delays);
  std::vector<std::size_t> shape{frames};
  for (std::size_t d : extractor.frame_shape()) shape.push_back(d);

  ProgressBar progress("features", frames);
  double seconds = 0;
  io::write_npy_streamed(options.output, shape, [&](const io::NpyAppend& append) {
    for (std::size_t f = 0; f < frames; ++f) {
      const std::span<const float> window = windows.next();
      const auto start = std::chrono::steady_clock::now();
      extractor.compute(window, features);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      peaks.add(features);
      append(features);
      progress.update(f + 1);
    }
  });
  progress.finish();

  std::printf("%s: %zu channels, %d Hz, %.3f s -> %s\n",
              std::filesystem::path(options.input).filename().c_str(), array.size(), sample_rate_hz,
              static_cast<double>(samples) / sample_rate_hz, options.output.c_str());
  std::printf("  %s %s float32 (array '%s', %s kernels, %.3f ms per frame)\n", to_string(kind),
              shape_text(shape).c_str(), array.name().c_str(), extractor.kernels().name,
              1e3 * seconds / static_cast<double>(frames));
  std::printf("  peak delay per pair, median over frames (samples; + = reaches j later):\n   ");
  const std::vector<int> medians = peaks.medians();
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
