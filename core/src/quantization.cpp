#include "earshot/core/quantization.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "earshot/core/int8_kernels.hpp"

namespace earshot {

ActivationRanges::ActivationRanges(Network& network) : network_(&network) {
  if (network.precision() != Precision::float32) {
    throw std::invalid_argument("calibration needs the float network");
  }
  network.observe_layer_inputs([this](const std::string& layer, std::span<const float> input) {
    float m = 0.0f;
    for (float v : input) m = std::max(m, std::abs(v));
    float& stored = largest_[layer];
    stored = std::max(stored, m);
    ++observations_;
  });
}

ActivationRanges::~ActivationRanges() { stop(); }

void ActivationRanges::stop() {
  if (network_ != nullptr) network_->observe_layer_inputs({});
  network_ = nullptr;
}

TensorMap quantize_tensors(NetworkArchitecture architecture, const TensorMap& tensors,
                           const std::map<std::string, float>& largest_input) {
  TensorMap quantized;
  const std::vector<std::string>& layers = weight_layer_names(architecture);
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const std::string& layer = layers[l];
    const auto range = largest_input.find(layer);
    if (range == largest_input.end() || !std::isfinite(range->second) || range->second < 0.0f) {
      throw std::invalid_argument("calibration: no finite input range for layer '" + layer + "'");
    }
    // A layer that only ever saw zeros (a dead ReLU layer) can take any step: 1 / steps.
    const float largest_in = range->second > 0.0f ? range->second : 1.0f;
    const auto found = tensors.find(layer + ".weight");
    if (found == tensors.end() || found->second.type != TensorType::float32 ||
        found->second.shape.empty() || found->second.values.empty()) {
      throw std::invalid_argument("tensor '" + layer + ".weight' is missing or not float32");
    }
    const Tensor& w = found->second;
    const std::size_t out = w.shape[0];
    const std::size_t in = w.values.size() / out;
    Tensor q{w.shape, TensorType::int8, {}, std::vector<std::int8_t>(w.values.size())};
    Tensor scale{{out}, TensorType::float32, std::vector<float>(out), {}};
    for (std::size_t o = 0; o < out; ++o) {
      const float* row = w.values.data() + o * in;
      float largest = 0.0f;
      for (std::size_t k = 0; k < in; ++k) largest = std::max(largest, std::abs(row[k]));
      if (!std::isfinite(largest)) {
        throw std::invalid_argument("tensor '" + layer + ".weight' has a value that is not finite");
      }
      // An all-zero channel keeps scale 1: its weights quantize to 0 either way.
      const float s = largest > 0.0f ? largest / 127.0f : 1.0f;
      scale.values[o] = s;
      for (std::size_t k = 0; k < in; ++k) {
        const float v = std::nearbyint(row[k] / s);
        q.int8s[o * in + k] = static_cast<std::int8_t>(std::clamp(v, -127.0f, 127.0f));
      }
    }
    // The network input is signed (63 steps each side of the zero point 64); after a
    // ReLU the 127 steps are all positive.
    const int steps = l == 0 ? kActivationMax - kInputZeroPoint : kActivationMax;
    quantized.emplace(layer + ".weight_int8", std::move(q));
    quantized.emplace(layer + ".weight_scale", std::move(scale));
    quantized.emplace(
        layer + ".input_scale",
        Tensor{{1}, TensorType::float32, {largest_in / static_cast<float>(steps)}, {}});
  }
  return quantized;
}

bool has_int8_tensors(NetworkArchitecture architecture, const TensorMap& tensors) {
  for (const std::string& layer : weight_layer_names(architecture)) {
    for (const char* suffix : {".weight_int8", ".weight_scale", ".input_scale"}) {
      if (tensors.find(layer + suffix) == tensors.end()) return false;
    }
  }
  return true;
}

bool is_quantization_tensor(const std::string& name) {
  return name.ends_with(".weight_int8") || name.ends_with(".weight_scale") ||
         name.ends_with(".input_scale");
}

}  // namespace earshot
