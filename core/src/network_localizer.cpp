#include "earshot/core/network_localizer.hpp"

#include <stdexcept>

namespace earshot {

NetworkLocalizer::NetworkLocalizer(std::unique_ptr<Network> network, const ArrayGeometry& array,
                                   const FeatureConfig& config, const FeatureKernels& kernels)
    : network_(std::move(network)),
      extractor_(array, config, input_kind(network_->architecture()), kernels) {
  features_.resize(extractor_.output_size());
  if (features_.size() != network_->input_size()) {
    throw std::invalid_argument(std::string(to_string(network_->architecture())) + " takes " +
                                std::to_string(network_->input_size()) +
                                " feature values per frame, the array '" + array.name() +
                                "' gives " + std::to_string(features_.size()));
  }
}

void NetworkLocalizer::localize(std::span<const float> interleaved_window,
                                std::span<float> scores) {
  extractor_.compute(interleaved_window, features_);
  network_->forward(features_, scores);
}

}  // namespace earshot
