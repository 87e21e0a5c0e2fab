#pragma once
// Every localization method by the name users type: the five baselines and the three
// networks (tsnn, cnn, mlp), built the same way for `earshot localize` and earshotd.

#include <memory>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/localizer.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/io/model_file.hpp"

namespace earshot::io {

// Baselines first, then "tsnn", "cnn", "mlp".
const std::vector<std::string>& method_names();
bool is_method_name(const std::string& name);
bool is_network_method(const std::string& name);
// "tsnn" -> tsnn-gccfb, ...; throws std::invalid_argument for a non-network name.
NetworkArchitecture network_of_method(const std::string& name);

// The model file a method loads: `model`, or for a network given none, the shipped one
// (the one place that default is decided); a baseline's is `model` as given.
std::string model_file_of(const std::string& method, const std::string& model);

struct MethodOptions {
  std::string model;       // networks: model file; empty = the shipped one
  std::string noise;       // baselines: noise-only recording (gevd-music needs it)
  NetworkOptions network;  // networks: int8 (default) or float, and the ISA
};

// Throws FileError for a bad model or noise file, std::invalid_argument for a bad
// combination (gevd-music without noise).
std::unique_ptr<Localizer> make_localizer(const std::string& method, const ArrayGeometry& array,
                                          const MethodOptions& options = {});

}  // namespace earshot::io
