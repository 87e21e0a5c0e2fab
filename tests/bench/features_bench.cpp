// Per-frame cost of the feature pipeline and of its kernels (scalar reference), the
// baseline of the SIMD work. Run: build/tests/earshot_features_bench
//   --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "earshot/core/feature_extractor.hpp"

namespace earshot {
namespace {

std::vector<float> noise_frame(std::size_t samples) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uniform(-0.3f, 0.3f);
  std::vector<float> frame(samples);
  for (float& s : frame) s = uniform(rng);
  return frame;
}

void run_extractor(benchmark::State& state, FeatureKind kind) {
  FeatureExtractor extractor(ArrayGeometry::pepper(), {}, kind, scalar_feature_kernels());
  const std::vector<float> frame = noise_frame(extractor.input_size());
  std::vector<float> out(extractor.output_size());
  for (auto _ : state) {
    extractor.compute(frame, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(to_string(kind)) + " per frame, scalar");
}

void BM_GccfbFrame_scalar(benchmark::State& state) { run_extractor(state, FeatureKind::gccfb); }
void BM_GccPhatFrame_scalar(benchmark::State& state) {
  run_extractor(state, FeatureKind::gcc_phat);
}

void BM_Stft4Channels(benchmark::State& state) {
  Stft stft(8192, 4);
  const std::vector<float> frame = noise_frame(8192 * 4);
  for (auto _ : state) {
    stft.transform(frame);
    benchmark::DoNotOptimize(stft.spectrum(0));
  }
}

// The two kernels of one GCCFB frame: 6 pairs of each.
void BM_PhatCrossSpectrum6Pairs_scalar(benchmark::State& state) {
  const FeatureConfig config;
  Stft stft(8192, 4);
  stft.transform(noise_frame(8192 * 4));
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  std::vector<float> re(config.gccfb_bins()), im(config.gccfb_bins());
  for (auto _ : state) {
    for (const MicPair& pair : pepper.pairs()) {
      scalar_feature_kernels().phat_cross_spectrum(stft.spectrum(pair.i), stft.spectrum(pair.j),
                                                   config.gccfb_bins(), re.data(), im.data());
    }
    benchmark::DoNotOptimize(re.data());
  }
}

void BM_GccfbSteeredSums6Pairs_scalar(benchmark::State& state) {
  const FeatureConfig config;
  const MelFilterbank bank(config);
  const SteeringTable steering(config);
  const std::vector<float> re = noise_frame(config.gccfb_bins());
  const std::vector<float> im = noise_frame(config.gccfb_bins());
  std::vector<float> out(40 * 51);
  for (auto _ : state) {
    for (int p = 0; p < 6; ++p) {
      scalar_feature_kernels().gccfb_steered_sums(re.data(), im.data(), bank, steering,
                                                  out.data());
      benchmark::DoNotOptimize(out.data());
    }
  }
}

BENCHMARK(BM_GccfbFrame_scalar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GccPhatFrame_scalar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Stft4Channels)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PhatCrossSpectrum6Pairs_scalar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GccfbSteeredSums6Pairs_scalar)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace earshot

BENCHMARK_MAIN();
