// Per-frame cost of the feature pipeline and of its two kernels, on every instruction
// set this CPU runs (the scalar reference included), all in one run. Run:
//   build/host/tests/earshot_features_bench --benchmark_repetitions=7
//   --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>
#include "bench_main.hpp"

#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/isa.hpp"

namespace earshot {
namespace {

std::vector<float> noise_frame(std::size_t samples) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uniform(-0.3f, 0.3f);
  std::vector<float> frame(samples);
  for (float& s : frame) s = uniform(rng);
  return frame;
}

void extractor_frame(benchmark::State& state, FeatureKind kind, Isa isa) {
  FeatureExtractor extractor(ArrayGeometry::pepper(), {}, kind, feature_kernels(isa));
  const std::vector<float> frame = noise_frame(extractor.input_size());
  std::vector<float> out(extractor.output_size());
  for (auto _ : state) {
    extractor.compute(frame, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

void stft_4_channels(benchmark::State& state) {
  Stft stft(8192, 4);
  const std::vector<float> frame = noise_frame(8192 * 4);
  for (auto _ : state) {
    stft.transform(frame);
    benchmark::DoNotOptimize(stft.spectrum(0));
  }
}

// The two kernels of one GCCFB frame: 6 pairs of each.
void phat_6_pairs(benchmark::State& state, Isa isa) {
  const FeatureKernels& kernels = feature_kernels(isa);
  const FeatureConfig config;
  Stft stft(8192, 4);
  stft.transform(noise_frame(8192 * 4));
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  std::vector<float> re(config.gccfb_bins()), im(config.gccfb_bins());
  for (auto _ : state) {
    for (const MicPair& pair : pepper.pairs()) {
      kernels.phat_cross_spectrum(stft.spectrum(pair.i), stft.spectrum(pair.j), config.gccfb_bins(),
                                  re.data(), im.data());
    }
    benchmark::DoNotOptimize(re.data());
  }
}

void steered_sums_6_pairs(benchmark::State& state, Isa isa) {
  const FeatureKernels& kernels = feature_kernels(isa);
  const FeatureConfig config;
  const MelFilterbank bank(config);
  const SteeringTable steering(config);
  const std::vector<float> re = noise_frame(config.gccfb_bins());
  const std::vector<float> im = noise_frame(config.gccfb_bins());
  std::vector<float> out(40 * 51);
  for (auto _ : state) {
    for (int p = 0; p < 6; ++p) {
      kernels.gccfb_steered_sums(re.data(), im.data(), bank, steering, out.data());
      benchmark::DoNotOptimize(out.data());
    }
  }
}

void register_all() {
  benchmark::RegisterBenchmark("stft/4x8192", stft_4_channels)->Unit(benchmark::kMicrosecond);
  for (Isa isa : usable_isas()) {
    const std::string name = to_string(isa);
    benchmark::RegisterBenchmark(("gccfb-frame/" + name).c_str(), extractor_frame,
                                 FeatureKind::gccfb, isa)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("gcc-phat-frame/" + name).c_str(), extractor_frame,
                                 FeatureKind::gcc_phat, isa)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("phat-cross-spectrum-6-pairs/" + name).c_str(), phat_6_pairs, isa)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("gccfb-steered-sums-6-pairs/" + name).c_str(),
                                 steered_sums_6_pairs, isa)
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace
}  // namespace earshot

int main(int argc, char** argv) { return earshot::bench::run(argc, argv, earshot::register_all); }
