#pragma once

#include <CLI/CLI.hpp>

namespace earshot::tools {

// `earshot eval`: the paper's metrics of one or more prediction files against ground truth.
void add_eval_command(CLI::App& app);

}  // namespace earshot::tools
