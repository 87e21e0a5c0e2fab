#pragma once
// Tensor lookup shared by the float and the int8 networks: a missing tensor, a wrong
// shape or a wrong type is named with what was expected.

#include <string>
#include <vector>

#include "earshot/core/networks.hpp"

namespace earshot::network_detail {

inline constexpr std::size_t kPairs = 6;

std::string shape_text(const std::vector<std::size_t>& shape);

// The tensor `name`, of `type`, whose shape must equal `expected` (0 = any size there).
const Tensor& expect(const TensorMap& tensors, const std::string& name,
                     const std::vector<std::size_t>& expected,
                     TensorType type = TensorType::float32);

float sigmoid(float v);

void check_size(std::size_t got, std::size_t expected, const char* what);

}  // namespace earshot::network_detail
