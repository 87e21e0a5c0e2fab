#pragma once
// The paper's three networks (MLP-GCC, CNN-GCCFB, TSNN-GCCFB): the float forward pass,
// the reference for faster paths. Weights come as named tensors (batch norm already
// folded in by train/export.py; names in docs/MODEL_FORMAT.md); every buffer is sized
// when the network is built, so forward() never allocates.

#include <cstddef>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "earshot/core/feature_config.hpp"

namespace earshot {

struct Tensor {
  std::vector<std::size_t> shape;
  std::vector<float> values;  // row-major
};
using TensorMap = std::map<std::string, Tensor>;

enum class NetworkArchitecture { mlp_gcc, cnn_gccfb, tsnn_gccfb };

const char* to_string(NetworkArchitecture architecture);
// "mlp-gcc", "cnn-gccfb", "tsnn-gccfb"; throws std::invalid_argument naming the accepted names.
NetworkArchitecture architecture_from_string(const std::string& name);
FeatureKind input_kind(NetworkArchitecture architecture);

class Network {
 public:
  virtual ~Network() = default;
  virtual NetworkArchitecture architecture() const = 0;
  // Floats of one frame of features ([6][51] or [6][40][51]).
  virtual std::size_t input_size() const = 0;
  virtual std::size_t parameter_count() const = 0;
  virtual std::size_t multiply_accumulates() const = 0;  // per frame
  // 360 likelihoods in [0, 1], bin i = azimuth i degrees.
  virtual void forward(std::span<const float> features, std::span<float> likelihood) = 0;
};

// Checks every tensor's presence and shape against the architecture and the feature
// layout; throws std::invalid_argument naming the tensor, its shape and the expected one.
std::unique_ptr<Network> make_network(NetworkArchitecture architecture,
                                      const TensorMap& tensors,
                                      const FeatureConfig& features = {});

}  // namespace earshot
