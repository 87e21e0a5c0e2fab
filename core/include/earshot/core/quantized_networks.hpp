#pragma once
// The int8 forward pass of the three networks (docs/QUANTIZATION.md): the same layers as
// networks.hpp, on the quantized tensors of quantization.hpp, through the int8 kernels
// of one instruction set. Layouts are chosen so that TSNN needs no im2col copy: stage 1
// reads its columns straight from the quantized input (laid out [band][pair][delay]) and
// stage 2 from the latent likelihoods padded circularly by half the azimuth window.

#include <memory>

#include "earshot/core/feature_config.hpp"
#include "earshot/core/int8_kernels.hpp"
#include "earshot/core/networks.hpp"

namespace earshot {

// Throws std::invalid_argument naming a missing, mis-typed or mis-shaped tensor.
std::unique_ptr<Network> make_int8_network(
    NetworkArchitecture architecture, const TensorMap& tensors, const FeatureConfig& features = {},
    const Int8Kernels& kernels = int8_kernels(default_isa()));

}  // namespace earshot
