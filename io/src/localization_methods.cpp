#include "earshot/io/localization_methods.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "earshot/core/baselines.hpp"
#include "earshot/io/model_file.hpp"
#include "earshot/io/spatial_noise.hpp"

namespace earshot::io {

namespace {

struct NetworkName {
  const char* method;
  NetworkArchitecture architecture;
};
constexpr NetworkName kNetworks[] = {{"tsnn", NetworkArchitecture::tsnn_gccfb},
                                     {"cnn", NetworkArchitecture::cnn_gccfb},
                                     {"mlp", NetworkArchitecture::mlp_gcc}};

}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all = baseline_names();
    for (const NetworkName& n : kNetworks) all.emplace_back(n.method);
    return all;
  }();
  return names;
}

bool is_method_name(const std::string& name) {
  const auto& names = method_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

bool is_network_method(const std::string& name) {
  return std::any_of(std::begin(kNetworks), std::end(kNetworks),
                     [&](const NetworkName& n) { return name == n.method; });
}

NetworkArchitecture network_of_method(const std::string& name) {
  for (const NetworkName& n : kNetworks) {
    if (name == n.method) return n.architecture;
  }
  throw std::invalid_argument("'" + name + "' is not a network method (tsnn, cnn, mlp)");
}

std::string model_file_of(const std::string& method, const std::string& model) {
  if (!is_network_method(method)) return model;
  return model.empty() ? shipped_model_path(network_of_method(method)).string() : model;
}

std::unique_ptr<Localizer> make_localizer(const std::string& method, const ArrayGeometry& array,
                                          const MethodOptions& options) {
  if (is_network_method(method)) {
    const NetworkArchitecture architecture = network_of_method(method);
    const std::filesystem::path model = model_file_of(method, options.model);
    std::unique_ptr<Localizer> localizer = load_network_localizer(model, array, options.network);
    if (localizer->name() != to_string(architecture)) {
      throw FileError(quoted(model) + ": holds a " + localizer->name() + " network, not " +
                      to_string(architecture) + " (method '" + method + "')");
    }
    return localizer;
  }
  const BaselineMethod baseline = baseline_from_string(method);
  const BaselineOptions baseline_options;
  std::optional<std::vector<CovarianceMatrix>> noise;
  if (!options.noise.empty()) {
    noise = noise_covariance_of_recording(options.noise, array, baseline_options.covariance);
  }
  if (baseline == BaselineMethod::gevd_music && !noise) {
    throw std::invalid_argument(
        "gevd-music needs a noise-only recording of the array: --noise NOISE.wav "
        "(docs/BASELINES.md says how to record one on the robot)");
  }
  return make_baseline(baseline, array, baseline_options, noise);
}

}  // namespace earshot::io
