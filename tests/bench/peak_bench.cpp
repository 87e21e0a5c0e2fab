// This machine's peak multiply-accumulate rate for each instruction mix the kernels use
// (register-only loops, tests/bench/peak/): the denominators of docs/PERFORMANCE.md's
// "% of peak". One thread. Run: build/host/tests/earshot_peak_bench

#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include "bench_main.hpp"

#include "earshot/core/isa.hpp"
#include "peak/peak_loops.hpp"

namespace earshot {
namespace {

constexpr std::size_t kIterations = 1 << 16;

template <typename Seed>
void peak(benchmark::State& state, std::uint64_t (*loop)(std::size_t, Seed)) {
  std::uint64_t macs = 0;
  for (auto _ : state) macs += loop(kIterations, static_cast<Seed>(state.iterations() % 7 + 1));
  state.counters["GMAC/s"] =
      benchmark::Counter(static_cast<double>(macs) * 1e-9, benchmark::Counter::kIsRate);
}

void register_all() {
  struct Entry {
    Isa isa;
    const char* name;
    std::uint64_t (*int8)(std::size_t, std::int32_t);
    std::uint64_t (*real)(std::size_t, float);
  };
  const Entry entries[] = {
      {Isa::sse41, "sse41", peak::int8_sse41, peak::float_sse41},
      {Isa::avx2, "avx2", peak::int8_avx2, peak::float_avx2},
      {Isa::avx512, "avx512", peak::int8_avx512, peak::float_avx512},
  };
  for (const Entry& e : entries) {
    if (!isa_runs_here(e.isa)) continue;
    benchmark::RegisterBenchmark((std::string("peak/int8/") + e.name).c_str(), peak<std::int32_t>,
                                 e.int8);
    benchmark::RegisterBenchmark((std::string("peak/float/") + e.name).c_str(), peak<float>,
                                 e.real);
  }
}

}  // namespace
}  // namespace earshot

int main(int argc, char** argv) { return earshot::bench::run(argc, argv, earshot::register_all); }
