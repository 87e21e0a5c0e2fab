#pragma once

#include <CLI/CLI.hpp>

namespace earshot::tools {

// `earshot quantize MODEL --calibration SET... --out FILE`: int8 tensors calibrated on
// the float network's activations, written beside the float ones (docs/QUANTIZATION.md).
void add_quantize_command(CLI::App& app);

}  // namespace earshot::tools
