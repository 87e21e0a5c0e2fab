#pragma once
// Runs the real `earshot` binary (through the cross emulator when there is one),
// capturing its exit status, stdout and stderr.

#include <string>

#include "support/test_support.hpp"

namespace earshot::testing {

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// `arguments` are appended to the command line as they are (shell words);
// `environment` ("NAME=value ...") is put before it.
CliRun run_program(const std::string& binary, const std::string& arguments,
                   const TempDir& scratch, const std::string& environment = "");
// The earshot command line.
CliRun run_cli(const std::string& arguments, const TempDir& scratch);

std::string slurp(const std::filesystem::path& path);

}  // namespace earshot::testing
