// Per-frame cost of the shipped networks: the float reference forward pass, the int8
// forward pass on every instruction set this CPU runs, and the whole frame (features +
// network + peak decoding, through FramePipeline) on a reference clip, with its p50 and
// p99 over single frames. Run (docs/PERFORMANCE.md):
//   build/host/tests/earshot_networks_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <random>
#include <string>
#include <vector>
#include "bench_main.hpp"

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/frame_pipeline.hpp"
#include "earshot/core/int8_kernels.hpp"
#include "earshot/core/isa.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/core/quantized_networks.hpp"
#include "earshot/core/speaker_tracker.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/model_file.hpp"

namespace earshot {
namespace {

constexpr NetworkArchitecture kArchitectures[] = {
    NetworkArchitecture::mlp_gcc, NetworkArchitecture::cnn_gccfb, NetworkArchitecture::tsnn_gccfb};

std::vector<float> uniform(std::size_t n, float low, float high, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(low, high);
  std::vector<float> v(n);
  for (float& s : v) s = dist(rng);
  return v;
}

const io::ModelFile& shipped(NetworkArchitecture architecture) {
  static std::vector<io::ModelFile> models;
  for (const io::ModelFile& m : models) {
    if (m.architecture == architecture) return m;
  }
  models.push_back(io::read_model_file(io::shipped_model_path(architecture)));
  return models.back();
}

void forward(benchmark::State& state, NetworkArchitecture architecture, Precision precision,
             Isa isa) {
  const io::ModelFile& model = shipped(architecture);
  auto network = precision == Precision::int8
                     ? make_int8_network(model.architecture, model.tensors, {}, int8_kernels(isa))
                     : make_network(model.architecture, model.tensors, {}, float_kernels(isa));
  const std::vector<float> features = uniform(network->input_size(), -0.2f, 0.2f, 1);
  std::vector<float> out(kAzimuthBins);
  for (auto _ : state) {
    network->forward(features, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["GMAC/s"] =
      benchmark::Counter(static_cast<double>(network->multiply_accumulates()) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate);
}

// Hops of ref_two_speakers.wav through the pipeline, each completing a frame; every
// frame timed on its own for the percentiles.
void whole_frame(benchmark::State& state, NetworkArchitecture architecture, Precision precision,
                 Isa isa) {
  const ArrayGeometry array = ArrayGeometry::pepper();
  io::NetworkOptions options;
  options.precision = precision;
  options.isa = isa;
  DecodeOptions decode;
  decode.threshold = 0.5f;
  FramePipeline pipeline(
      io::load_network_localizer(io::shipped_model_path(architecture), array, options),
      array.size(), {}, decode);
  io::AudioRequirements required;
  required.sample_rate_hz = 48000;
  required.channels = static_cast<int>(array.size());
  const io::AudioClip clip =
      io::read_audio_file(std::string(EARSHOT_TEST_DATA_DIR) + "/ref_two_speakers.wav", required);
  const std::size_t hop = pipeline.hop_frames() * array.size();
  const std::size_t hops = clip.interleaved.size() / hop;
  FrameResult result;
  std::uint64_t stream = 0;
  (void)pipeline.append({clip.interleaved.data(), hop}, 0);  // the first half window
  std::vector<double> seconds;
  seconds.reserve(1 << 16);
  for (auto _ : state) {
    stream += 4096;
    const std::size_t h = 1 + (stream / 4096 - 1) % (hops - 1);  // never hop 0 twice in a row
    const auto start = std::chrono::steady_clock::now();
    (void)pipeline.append({clip.interleaved.data() + h * hop, hop}, stream);
    pipeline.process(result);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    benchmark::DoNotOptimize(result.count);
  }
  std::sort(seconds.begin(), seconds.end());
  auto percentile = [&](double p) {
    return seconds.empty() ? 0.0
                           : seconds[static_cast<std::size_t>(p * double(seconds.size() - 1))];
  };
  state.counters["p50_ms"] = percentile(0.50) * 1e3;
  state.counters["p99_ms"] = percentile(0.99) * 1e3;
}

// One int8 GEMM of TSNN-GCCFB's forward pass alone (random weights and activations): where
// the frame's time goes, layer by layer.
struct GemmShape {
  const char* name;
  std::size_t rows, depth, ldx, columns;
};
constexpr GemmShape kTsnnGemms[] = {{"stage1.conv", 500, 1530, 306, 36},
                                    {"stage1.fc1", 500, 500, 500, 36},
                                    {"stage1.fc2", 360, 500, 500, 36},
                                    {"stage2.conv", 500, 396, 36, 360},
                                    {"stage2.out", 1, 500, 500, 360}};

void tsnn_gemm(benchmark::State& state, GemmShape shape, Isa isa) {
  const Int8Kernels& kernels = int8_kernels(isa);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> weight(-127, 127), activation(0, 127);
  std::vector<std::int8_t> w(shape.rows * shape.depth);
  for (std::int8_t& v : w) v = static_cast<std::int8_t>(weight(rng));
  std::vector<std::int8_t> packed(packed_weight_bytes(kernels, shape.rows, shape.depth));
  kernels.pack_weights(w.data(), shape.rows, shape.depth, packed.data());
  std::vector<std::uint8_t> x((shape.columns - 1) * shape.ldx + shape.depth + 64);
  for (std::uint8_t& v : x) v = static_cast<std::uint8_t>(activation(rng));
  std::vector<std::int32_t> c(shape.rows * shape.columns);
  for (auto _ : state) {
    kernels.gemm(packed.data(), shape.rows, shape.depth, x.data(), shape.ldx, shape.columns,
                 c.data(), shape.rows);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GMAC/s"] =
      benchmark::Counter(static_cast<double>(shape.rows * shape.depth * shape.columns) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate);
}

// One frame of the speaker tracker with three speakers (one walking), a stray peak in
// every fourth frame, so births, confirmations and coasting all happen: to set beside the
// whole frame's cost (issue 18: tracking < 5 % of it).
void tracker_frame(benchmark::State& state) {
  SpeakerTracker tracker;
  std::mt19937 rng(17);
  std::normal_distribution<double> scatter(0.0, 4.0);
  std::uniform_real_distribution<double> anywhere(-180.0, 180.0);
  std::array<Prediction, 10> peaks{};
  const double hop_s = 4096.0 / 48000.0;
  std::uint64_t frame = 0;
  for (auto _ : state) {
    const double t = static_cast<double>(frame) * hop_s;
    std::size_t n = 0;
    peaks[n++] = {wrap_azimuth_deg(-60.0 + scatter(rng)), 0.9f, 0};
    peaks[n++] = {wrap_azimuth_deg(45.0 + 30.0 * t + scatter(rng)), 0.8f, 0};
    if (frame % 7 != 3) peaks[n++] = {wrap_azimuth_deg(150.0 + scatter(rng)), 0.7f, 0};
    if (frame % 4 == 0) peaks[n++] = {anywhere(rng), 0.6f, 0};
    benchmark::DoNotOptimize(tracker.update({peaks.data(), n}, t).data());
    ++frame;
  }
}

void register_all() {
  benchmark::RegisterBenchmark("tracker/3-speakers", tracker_frame)->Unit(benchmark::kMicrosecond);
  for (Isa isa : usable_isas()) {
    if (isa == Isa::scalar) continue;
    for (const GemmShape& shape : kTsnnGemms) {
      benchmark::RegisterBenchmark(
          ("gemm/tsnn-gccfb/" + std::string(shape.name) + "/" + to_string(isa)).c_str(), tsnn_gemm,
          shape, isa)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (NetworkArchitecture a : kArchitectures) {
    const std::string name = to_string(a);
    for (Isa isa : usable_isas()) {
      benchmark::RegisterBenchmark((name + "/float/" + to_string(isa)).c_str(), forward, a,
                                   Precision::float32, isa)
          ->Unit(benchmark::kMillisecond);
    }
    for (Isa isa : usable_isas()) {
      benchmark::RegisterBenchmark((name + "/int8/" + to_string(isa)).c_str(), forward, a,
                                   Precision::int8, isa)
          ->Unit(benchmark::kMillisecond);
    }
  }
  const NetworkArchitecture tsnn = NetworkArchitecture::tsnn_gccfb;
  benchmark::RegisterBenchmark(
      ("whole-frame/tsnn-gccfb/float/" + std::string(to_string(best_isa()))).c_str(), whole_frame,
      tsnn, Precision::float32, best_isa())
      ->Unit(benchmark::kMillisecond);
  for (Isa isa : usable_isas()) {
    benchmark::RegisterBenchmark(
        ("whole-frame/tsnn-gccfb/int8/" + std::string(to_string(isa))).c_str(), whole_frame, tsnn,
        Precision::int8, isa)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace
}  // namespace earshot

int main(int argc, char** argv) { return earshot::bench::run(argc, argv, earshot::register_all); }
