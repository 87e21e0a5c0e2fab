#pragma once
// Register-only loops of the instructions the kernels spend their time in, to measure
// this machine's peak for that instruction mix (docs/PERFORMANCE.md's "% of peak"). Each
// returns the multiply-accumulates it performed; the accumulators are independent, so the
// loop runs at the instruction's throughput, not its latency.

#include <cstddef>
#include <cstdint>

namespace earshot::peak {

// int8: the GEMM's inner operation (u8 x s8 products summed into int32).
std::uint64_t int8_sse41(std::size_t iterations, std::int32_t seed);  // pmaddubsw + pmaddwd + paddd
std::uint64_t int8_avx2(std::size_t iterations, std::int32_t seed);   // the same, 256-bit
std::uint64_t int8_avx512(std::size_t iterations, std::int32_t seed);  // vpdpbusd
// float multiply-accumulate: the features' steered sums and the float networks.
std::uint64_t float_sse41(std::size_t iterations, float seed);   // mulps + addps
std::uint64_t float_avx2(std::size_t iterations, float seed);    // vfmadd 256-bit
std::uint64_t float_avx512(std::size_t iterations, float seed);  // vfmadd 512-bit

}  // namespace earshot::peak
