#pragma once
// main() of the benchmark binaries whose cases are registered at run time (one per
// instruction set the CPU runs).

#include <benchmark/benchmark.h>

namespace earshot::bench {

inline int run(int argc, char** argv, void (*register_all)()) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace earshot::bench
