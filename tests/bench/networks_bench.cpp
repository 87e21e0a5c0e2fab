// Per-frame cost of the shipped networks' float forward pass (the reference for the
// int8 path), and of the whole network method (features + forward). Run:
//   build/host/tests/earshot_networks_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/io/model_file.hpp"

namespace earshot {
namespace {

std::vector<float> uniform(std::size_t n, float low, float high, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(low, high);
  std::vector<float> v(n);
  for (float& s : v) s = dist(rng);
  return v;
}

void forward(benchmark::State& state, NetworkArchitecture architecture) {
  const io::ModelFile model = io::read_model_file(io::shipped_model_path(architecture));
  auto network = make_network(model.architecture, model.tensors);
  const std::vector<float> features = uniform(network->input_size(), -0.2f, 0.2f, 1);
  std::vector<float> out(kAzimuthBins);
  for (auto _ : state) {
    network->forward(features, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["GMAC/s"] = benchmark::Counter(
      static_cast<double>(network->multiply_accumulates()) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(to_string(architecture)) + " float forward per frame");
}

void whole_method(benchmark::State& state, NetworkArchitecture architecture) {
  auto localizer =
      io::load_network_localizer(io::shipped_model_path(architecture), ArrayGeometry::pepper());
  const std::vector<float> window = uniform(localizer->input_size(), -0.3f, 0.3f, 2);
  std::vector<float> out(kAzimuthBins);
  for (auto _ : state) {
    localizer->localize(window, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(std::string(to_string(architecture)) + " features + float forward per frame");
}

BENCHMARK_CAPTURE(forward, mlp_gcc, NetworkArchitecture::mlp_gcc)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward, cnn_gccfb, NetworkArchitecture::cnn_gccfb)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward, tsnn_gccfb, NetworkArchitecture::tsnn_gccfb)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(whole_method, tsnn_gccfb, NetworkArchitecture::tsnn_gccfb)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace earshot

BENCHMARK_MAIN();
