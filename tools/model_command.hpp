#pragma once

#include <CLI/CLI.hpp>

namespace earshot::tools {

// `earshot model`: what a model file holds, and (--golden) whether the C++ forward pass
// reproduces the outputs train/ exported with it.
void add_model_command(CLI::App& app);

}  // namespace earshot::tools
