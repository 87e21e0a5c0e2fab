#pragma once

#include <CLI/CLI.hpp>

namespace earshot::tools {

// `earshot localize`: per-frame source azimuths of audio files, as CSV on stdout.
void add_localize_command(CLI::App& app);

}  // namespace earshot::tools
