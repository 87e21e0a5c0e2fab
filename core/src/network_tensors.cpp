#include "network_tensors.hpp"

#include <cmath>
#include <stdexcept>

namespace earshot::network_detail {

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    text += (i ? ", " : "") + (shape[i] ? std::to_string(shape[i]) : std::string("any"));
  }
  return text + "]";
}

const Tensor& expect(const TensorMap& tensors, const std::string& name,
                     const std::vector<std::size_t>& expected, TensorType type) {
  const auto found = tensors.find(name);
  if (found == tensors.end()) throw std::invalid_argument("tensor '" + name + "' is missing");
  const Tensor& t = found->second;
  if (t.type != type) {
    throw std::invalid_argument("tensor '" + name + "' is " +
                                (t.type == TensorType::int8 ? "int8" : "float32") + ", expected " +
                                (type == TensorType::int8 ? "int8" : "float32"));
  }
  bool ok = t.shape.size() == expected.size();
  for (std::size_t i = 0; ok && i < expected.size(); ++i) {
    ok = expected[i] == 0 || expected[i] == t.shape[i];
  }
  if (!ok) {
    throw std::invalid_argument("tensor '" + name + "' has shape " + shape_text(t.shape) +
                                ", expected " + shape_text(expected));
  }
  return t;
}

float sigmoid(float v) { return 1.0f / (1.0f + std::exp(-v)); }

void check_size(std::size_t got, std::size_t expected, const char* what) {
  if (got != expected) {
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(got) +
                                " input values, expected " + std::to_string(expected));
  }
}

}  // namespace earshot::network_detail
