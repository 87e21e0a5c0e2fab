// The one ISA dispatch table: for every instruction set compiled into this build, the
// kernel table of each family (features, int8, float). Every family's lookup, and
// isa_compiled(), read it; a new ISA or family is one row or one column here.

#include <stdexcept>
#include <string>

#include "earshot/core/feature_kernels.hpp"
#include "earshot/core/float_kernels.hpp"
#include "earshot/core/int8_kernels.hpp"
#include "kernel_set.hpp"

namespace earshot {

// Defined in <family>_kernels_<isa>.cpp when that file is part of the build.
#define EARSHOT_DECLARE_KERNELS(isa)             \
  const FeatureKernels& isa##_feature_kernels(); \
  const Int8Kernels& isa##_int8_kernels();       \
  const FloatKernels& isa##_float_kernels();
EARSHOT_DECLARE_KERNELS(sse41)
EARSHOT_DECLARE_KERNELS(avx2)
EARSHOT_DECLARE_KERNELS(avx512)
EARSHOT_DECLARE_KERNELS(neon)
#undef EARSHOT_DECLARE_KERNELS
const Int8Kernels& neon_dotprod_int8_kernels();

const KernelSet* kernel_set(Isa isa) {
  // Function-local statics: built on first use, after every family's own statics.
#define EARSHOT_KERNEL_ROW(features, int8, floats)               \
  {                                                              \
    static const KernelSet set{&features(), &int8(), &floats()}; \
    return &set;                                                 \
  }
  switch (isa) {
    case Isa::scalar:
      EARSHOT_KERNEL_ROW(scalar_feature_kernels, scalar_int8_kernels, scalar_float_kernels)
#ifdef EARSHOT_KERNELS_SSE41
    case Isa::sse41:
      EARSHOT_KERNEL_ROW(sse41_feature_kernels, sse41_int8_kernels, sse41_float_kernels)
#endif
#ifdef EARSHOT_KERNELS_AVX2
    case Isa::avx2: EARSHOT_KERNEL_ROW(avx2_feature_kernels, avx2_int8_kernels, avx2_float_kernels)
#endif
#ifdef EARSHOT_KERNELS_AVX512
    case Isa::avx512:
      EARSHOT_KERNEL_ROW(avx512_feature_kernels, avx512_int8_kernels, avx512_float_kernels)
#endif
#ifdef EARSHOT_KERNELS_NEON
    case Isa::neon: EARSHOT_KERNEL_ROW(neon_feature_kernels, neon_int8_kernels, neon_float_kernels)
    // sdot changes the int8 GEMM only: the other families are neon's.
    case Isa::neon_dotprod:
      EARSHOT_KERNEL_ROW(neon_feature_kernels, neon_dotprod_int8_kernels, neon_float_kernels)
#endif
    default: return nullptr;
  }
#undef EARSHOT_KERNEL_ROW
}

namespace {

const KernelSet& compiled_set(Isa isa, const char* family) {
  if (const KernelSet* set = kernel_set(isa)) return *set;
  throw std::invalid_argument(std::string("no ") + family + " kernels for '" + to_string(isa) +
                              "' in this build");
}

}  // namespace

const FeatureKernels& feature_kernels(Isa isa) { return *compiled_set(isa, "feature").features; }
const Int8Kernels& int8_kernels(Isa isa) { return *compiled_set(isa, "int8").int8; }
const FloatKernels& float_kernels(Isa isa) { return *compiled_set(isa, "float").floats; }

}  // namespace earshot
