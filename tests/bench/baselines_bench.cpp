// Per-frame cost of each classical baseline (covariance, grid search over 360 azimuths
// x 5 elevations, elevation max). Run: build/host/tests/earshot_baselines_bench
//   --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "earshot/core/baselines.hpp"
#include "earshot/core/doa_coding.hpp"

namespace earshot {
namespace {

std::vector<float> noise(std::size_t samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-0.3f, 0.3f);
  std::vector<float> v(samples);
  for (float& s : v) s = uniform(rng);
  return v;
}

void run_baseline(benchmark::State& state, BaselineMethod method) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  std::optional<std::vector<CovarianceMatrix>> noise_covariance;
  if (method == BaselineMethod::gevd_music) {
    SpatialCovarianceEstimator estimator(CovarianceConfig{}, 4);
    noise_covariance.emplace();
    estimator.estimate_long_term(noise(48000 * 4, 2), *noise_covariance);
  }
  auto localizer = make_baseline(method, pepper, {}, noise_covariance);
  const std::vector<float> frame = noise(localizer->input_size(), 1);
  std::vector<float> scores(kAzimuthBins);
  for (auto _ : state) {
    localizer->localize(frame, scores);
    benchmark::DoNotOptimize(scores.data());
  }
  state.SetLabel(std::string(to_string(method)) + " per frame");
}

BENCHMARK_CAPTURE(run_baseline, srp_phat, BaselineMethod::srp_phat)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_baseline, srp_nonlin, BaselineMethod::srp_nonlin)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_baseline, mvdr_snr, BaselineMethod::mvdr_snr)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_baseline, sevd_music, BaselineMethod::sevd_music)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_baseline, gevd_music, BaselineMethod::gevd_music)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace earshot

BENCHMARK_MAIN();
