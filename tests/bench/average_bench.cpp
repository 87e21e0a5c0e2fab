// Per-frame cost of averaging the likelihood over the last K frames
// (core/likelihood_average.hpp), beside the method's own (earshot_baselines_bench,
// earshot_networks_bench): a still head (the maps are added), a level head turning
// (each earlier map shifted), a pitched head turning (each bin turned through
// head_pose.hpp). Run: build/host/tests/earshot_average_bench
//   --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/likelihood_average.hpp"

namespace earshot {
namespace {

enum class Head { still, level_turning, pitched_turning };

void average_frames(benchmark::State& state, Head head) {
  const auto frames = static_cast<std::size_t>(state.range(0));
  LikelihoodAverage average(frames);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  std::vector<float> heard(kAzimuthBins), map(kAzimuthBins);
  for (float& v : heard) v = uniform(rng);
  double yaw = 0.0;
  for (auto _ : state) {
    map = heard;
    std::optional<HeadPose> pose;
    if (head != Head::still) {
      yaw += 0.01;  // 0.6 degrees a frame: 7 degrees/s at 11.7 frames/s
      pose = HeadPose{yaw, head == Head::pitched_turning ? 0.2 : 0.0};
    }
    average.add(map, pose);
    benchmark::DoNotOptimize(map.data());
  }
  const char* names[] = {"still head", "level head turning", "pitched head turning"};
  state.SetLabel(std::string(names[static_cast<int>(head)]) + ", per frame");
}

BENCHMARK_CAPTURE(average_frames, still, Head::still)->Arg(3)->Arg(5);
BENCHMARK_CAPTURE(average_frames, level_turning, Head::level_turning)->Arg(3)->Arg(5);
BENCHMARK_CAPTURE(average_frames, pitched_turning, Head::pitched_turning)->Arg(3)->Arg(5);

}  // namespace
}  // namespace earshot

BENCHMARK_MAIN();
