#pragma once
// The paper's three networks (MLP-GCC, CNN-GCCFB, TSNN-GCCFB): the float forward pass,
// the reference for faster paths. Weights come as named tensors (batch norm already
// folded in by train/export.py; names in docs/MODEL_FORMAT.md); every buffer is sized
// when the network is built, so forward() never allocates.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "earshot/core/feature_config.hpp"
#include "earshot/core/float_kernels.hpp"

namespace earshot {

// Model files hold float32 tensors and, once quantized (`earshot quantize`), int8 ones.
enum class TensorType : std::uint32_t { float32 = 1, int8 = 2 };

struct Tensor {
  std::vector<std::size_t> shape;
  TensorType type = TensorType::float32;
  std::vector<float> values;       // row-major, float32 tensors
  std::vector<std::int8_t> int8s;  // row-major, int8 tensors
};
using TensorMap = std::map<std::string, Tensor>;

enum class NetworkArchitecture { mlp_gcc, cnn_gccfb, tsnn_gccfb };

const char* to_string(NetworkArchitecture architecture);
// "mlp-gcc", "cnn-gccfb", "tsnn-gccfb"; throws std::invalid_argument naming the accepted names.
NetworkArchitecture architecture_from_string(const std::string& name);
FeatureKind input_kind(NetworkArchitecture architecture);

// float = the reference forward pass below; int8 = quantized_networks.hpp.
enum class Precision { float32, int8 };
const char* to_string(Precision precision);  // "float", "int8"
// Throws std::invalid_argument naming the accepted names.
Precision precision_from_string(const std::string& name);

// Calibration (`earshot quantize`): the float networks call it with the input of every
// weight layer (its tensor name without ".weight"), as the layer sees it, each frame.
using LayerInputObserver =
    std::function<void(const std::string& layer, std::span<const float> input)>;

class Network {
 public:
  virtual ~Network() = default;
  virtual NetworkArchitecture architecture() const = 0;
  virtual Precision precision() const = 0;
  // Floats of one frame of features ([6][51] or [6][40][51]).
  virtual std::size_t input_size() const = 0;
  virtual std::size_t parameter_count() const = 0;
  virtual std::size_t multiply_accumulates() const = 0;  // per frame
  // 360 likelihoods in [0, 1], bin i = azimuth i degrees.
  virtual void forward(std::span<const float> features, std::span<float> likelihood) = 0;
  // Float networks only (an int8 network ignores it); an empty function stops observing.
  virtual void observe_layer_inputs(LayerInputObserver observer) { (void)observer; }
};

// The weight layers of an architecture in forward order, by tensor name prefix
// ("fc1", ..., "stage2.out"); the first takes the network's (signed) input.
const std::vector<std::string>& weight_layer_names(NetworkArchitecture architecture);

// Checks every tensor's presence and shape against the architecture and the feature
// layout; throws std::invalid_argument naming the tensor, its shape and the expected one.
std::unique_ptr<Network> make_network(NetworkArchitecture architecture, const TensorMap& tensors,
                                      const FeatureConfig& features = {},
                                      const FloatKernels& kernels = float_kernels(default_isa()));

}  // namespace earshot
