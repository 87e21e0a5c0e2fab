#pragma once
// One body for every SIMD int8 kernel, compiled once per instruction set: each
// int8_kernels_<isa>.cpp defines a traits struct T (vector types and a handful of
// operations) and instantiates these templates with it.
//
// The GEMM keeps a block of P panels (P * T::kRows output rows) by C columns in
// registers; per group of 4 depth values it loads P weight vectors, broadcasts 4 bytes of
// each column, and multiply-accumulates. The results are columns of rows: no horizontal
// sums. Required of T:
//   kRows, kPanels, kColumns; Acc zero(); Vec load(const int8_t*);
//   Vec broadcast(const uint8_t*)  (4 bytes to every 32-bit lane);
//   Acc dot(Acc, Vec x, Vec w)     (each 32-bit lane += the 4 products of its bytes);
//   void store(Acc, int32_t* dst, size_t valid_rows);
//   kLanes; F, I vector types; I loadi(const int32_t*); F loadf(const float*); F set1(float);
//   I sub(I, I); F cvt(I); F mul(F, F); F add(F, F); F min(F, F); F max(F, F);
//   I round(F) (to nearest even); void storef(F, float*); void store_u8(I, uint8_t*)
//   (lanes known to be in [0, 127]).

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "earshot/core/int8_kernels.hpp"
#include "int8_scalar_ops.hpp"

namespace earshot::kernels {
// Internal linkage on purpose: every kernel file compiles this with its own ISA flags, and
// one shared out-of-line copy (say, the AVX-512 one) must never serve the scalar path.
namespace {

template <class T>
void pack_weights(const std::int8_t* w, std::size_t rows, std::size_t depth, std::int8_t* packed) {
  constexpr std::size_t R = T::kRows;
  const std::size_t depth4 = round_up(depth, 4);
  const std::size_t panels = (rows + R - 1) / R;
  for (std::size_t p = 0; p < panels; ++p) {
    std::int8_t* panel = packed + p * R * depth4;
    for (std::size_t k = 0; k < depth4; ++k) {
      for (std::size_t r = 0; r < R; ++r) {
        const std::size_t row = p * R + r;
        panel[(k / 4) * R * 4 + r * 4 + k % 4] = row < rows && k < depth ? w[row * depth + k] : 0;
      }
    }
  }
}

template <class T, int P, int C>
void gemm_block(const std::int8_t* panel, std::size_t panel_bytes, std::size_t depth4,
                const std::uint8_t* x, std::size_t ldx, std::int32_t* c, std::size_t ldc,
                std::size_t rows_left) {
  constexpr std::size_t R = T::kRows;
  typename T::Acc acc[P][C];
  for (int p = 0; p < P; ++p) {
    for (int n = 0; n < C; ++n) acc[p][n] = T::zero();
  }
  for (std::size_t k = 0; k < depth4; k += 4) {
    typename T::Vec w[P];
    for (int p = 0; p < P; ++p)
      w[p] = T::load(panel + static_cast<std::size_t>(p) * panel_bytes + k * R);
    for (int n = 0; n < C; ++n) {
      const typename T::Vec xb = T::broadcast(x + static_cast<std::size_t>(n) * ldx + k);
      for (int p = 0; p < P; ++p) acc[p][n] = T::dot(acc[p][n], xb, w[p]);
    }
  }
  for (int p = 0; p < P; ++p) {
    const std::size_t first = static_cast<std::size_t>(p) * R;
    if (first >= rows_left) break;
    const std::size_t valid = rows_left - first < R ? rows_left - first : R;
    for (int n = 0; n < C; ++n)
      T::store(acc[p][n], c + static_cast<std::size_t>(n) * ldc + first, valid);
  }
}

// The last columns (fewer than kColumns): the block of exactly `left` columns.
template <class T, int P, int C>
void gemm_tail(std::size_t left, const std::int8_t* panel, std::size_t panel_bytes,
               std::size_t depth4, const std::uint8_t* x, std::size_t ldx, std::int32_t* c,
               std::size_t ldc, std::size_t rows_left) {
  if constexpr (C > 0) {
    if (left == static_cast<std::size_t>(C)) {
      gemm_block<T, P, C>(panel, panel_bytes, depth4, x, ldx, c, ldc, rows_left);
    } else {
      gemm_tail<T, P, C - 1>(left, panel, panel_bytes, depth4, x, ldx, c, ldc, rows_left);
    }
  }
}

template <class T, int P>
void gemm_panels(const std::int8_t* panel, std::size_t panel_bytes, std::size_t depth4,
                 const std::uint8_t* x, std::size_t ldx, std::size_t columns, std::int32_t* c,
                 std::size_t ldc, std::size_t rows_left) {
  std::size_t n = 0;
  for (; n + T::kColumns <= columns; n += T::kColumns) {
    gemm_block<T, P, T::kColumns>(panel, panel_bytes, depth4, x + n * ldx, ldx, c + n * ldc, ldc,
                                  rows_left);
  }
  if (n < columns) {
    gemm_tail<T, P, T::kColumns - 1>(columns - n, panel, panel_bytes, depth4, x + n * ldx, ldx,
                                     c + n * ldc, ldc, rows_left);
  }
}

template <class T>
void gemm(const std::int8_t* packed, std::size_t rows, std::size_t depth, const std::uint8_t* x,
          std::size_t ldx, std::size_t columns, std::int32_t* c, std::size_t ldc) {
  constexpr std::size_t R = T::kRows;
  const std::size_t depth4 = round_up(depth, 4);
  const std::size_t panel_bytes = R * depth4;
  const std::size_t panels = (rows + R - 1) / R;
  std::size_t p = 0;
  for (; p + T::kPanels <= panels; p += T::kPanels) {
    gemm_panels<T, T::kPanels>(packed + p * panel_bytes, panel_bytes, depth4, x, ldx, columns,
                               c + p * R, ldc, rows - p * R);
  }
  for (; p < panels; ++p) {
    gemm_panels<T, 1>(packed + p * panel_bytes, panel_bytes, depth4, x, ldx, columns, c + p * R,
                      ldc, rows - p * R);
  }
}

template <class T>
void requantize(const std::int32_t* c, const std::int32_t* offset, const float* scale,
                const float* bias, std::size_t n, float output_inverse_scale, std::uint8_t* q) {
  const typename T::F inv = T::set1(output_inverse_scale);
  const typename T::F lo = T::set1(0.0f);
  const typename T::F hi = T::set1(static_cast<float>(kActivationMax));
  std::size_t i = 0;
  for (; i + T::kLanes <= n; i += T::kLanes) {
    const typename T::F y =
        T::add(T::mul(T::cvt(T::sub(T::loadi(c + i), T::loadi(offset + i))), T::loadf(scale + i)),
               T::loadf(bias + i));
    T::store_u8(T::round(T::min(T::max(T::mul(y, inv), lo), hi)), q + i);
  }
  for (; i < n; ++i)
    q[i] = requantize_one(c[i], offset[i], scale[i], bias[i], output_inverse_scale);
}

template <class T>
void dequantize(const std::int32_t* c, const std::int32_t* offset, const float* scale,
                const float* bias, std::size_t n, float* y) {
  std::size_t i = 0;
  for (; i + T::kLanes <= n; i += T::kLanes) {
    T::storef(
        T::add(T::mul(T::cvt(T::sub(T::loadi(c + i), T::loadi(offset + i))), T::loadf(scale + i)),
               T::loadf(bias + i)),
        y + i);
  }
  for (; i < n; ++i) y[i] = dequantize_one(c[i], offset[i], scale[i], bias[i]);
}

template <class T>
void quantize_input(const float* x, std::size_t n, float inverse_scale, std::uint8_t* q) {
  constexpr float kLimit = static_cast<float>(kActivationMax - kInputZeroPoint);
  const typename T::F inv = T::set1(inverse_scale);
  const typename T::F lo = T::set1(-kLimit);
  const typename T::F hi = T::set1(kLimit);
  const typename T::F zero_point = T::set1(static_cast<float>(kInputZeroPoint));
  std::size_t i = 0;
  for (; i + T::kLanes <= n; i += T::kLanes) {
    // round(clamped) + 64 == round(clamped + 64) is not guaranteed for halves: round first.
    const typename T::I r = T::round(T::min(T::max(T::mul(T::loadf(x + i), inv), lo), hi));
    T::store_u8(T::round(T::add(T::cvt(r), zero_point)), q + i);
  }
  for (; i < n; ++i) q[i] = quantize_input_one(x[i], inverse_scale);
}

template <class T>
constexpr Int8Kernels make_int8_kernels(const char* name) {
  return Int8Kernels{name,          T::kRows,      pack_weights<T>,  gemm<T>,
                     requantize<T>, dequantize<T>, quantize_input<T>};
}

}  // namespace
}  // namespace earshot::kernels
