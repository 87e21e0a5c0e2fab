#pragma once
// Post-training int8 quantization of the networks (docs/QUANTIZATION.md): weights per
// output channel, symmetric, to [-127, 127]; each weight layer's input per tensor, with a
// step calibrated on the float network's activations over a calibration set (the largest
// magnitude seen: 63 steps each side for the signed network input, 127 after a ReLU).
//
// The quantized tensors sit beside the float ones in the model file:
//   <layer>.weight_int8   int8, the float weight's shape
//   <layer>.weight_scale  float32 [out]: weight = weight_int8 * weight_scale
//   <layer>.input_scale   float32 [1]:   input  = (q - zero point) * input_scale

#include <cstddef>
#include <map>
#include <string>

#include "earshot/core/networks.hpp"

namespace earshot {

// Records, per weight layer, the largest input magnitude a float network shows it.
class ActivationRanges {
 public:
  // Starts observing `network` (a float network); stop() or destruction ends it.
  explicit ActivationRanges(Network& network);
  ~ActivationRanges();
  ActivationRanges(const ActivationRanges&) = delete;
  ActivationRanges& operator=(const ActivationRanges&) = delete;

  void stop();
  const std::map<std::string, float>& largest() const { return largest_; }
  std::size_t observations() const { return observations_; }

 private:
  Network* network_;
  std::map<std::string, float> largest_;
  std::size_t observations_ = 0;
};

// The int8 tensors for `tensors` (a float model) from the ranges. Throws
// std::invalid_argument when a layer's weights or range are missing or not finite.
TensorMap quantize_tensors(NetworkArchitecture architecture, const TensorMap& tensors,
                           const std::map<std::string, float>& largest_input);

// True when the tensors include every int8 tensor of the architecture.
bool has_int8_tensors(NetworkArchitecture architecture, const TensorMap& tensors);

// Is `name` one of the tensors quantize_tensors() makes?
bool is_quantization_tensor(const std::string& name);

}  // namespace earshot
