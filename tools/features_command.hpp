#pragma once

#include <CLI/CLI.hpp>

namespace earshot::tools {

// `earshot features`: GCC-PHAT or GCCFB of every frame of an audio file, as .npy.
void add_features_command(CLI::App& app);

}  // namespace earshot::tools
