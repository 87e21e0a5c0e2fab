#pragma once
// One row of the ISA dispatch table (kernel_dispatch.cpp): every kernel family's table
// for one instruction set.

#include "earshot/core/isa.hpp"

namespace earshot {

struct FeatureKernels;
struct Int8Kernels;
struct FloatKernels;

struct KernelSet {
  const FeatureKernels* features;
  const Int8Kernels* int8;
  const FloatKernels* floats;
};

// The row of `isa`, or nullptr when its kernels are not compiled into this build.
const KernelSet* kernel_set(Isa isa);

}  // namespace earshot
