#include "tools/cli_runner.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace earshot::testing {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

CliRun run_program(const std::string& binary, const std::string& arguments,
                   const TempDir& scratch, const std::string& environment) {
  std::string command = environment.empty() ? "" : "env " + environment + " ";
  command += EARSHOT_EMULATOR;
  command += std::string(command.empty() || command.back() == ' ' ? "" : " ") + binary + " " +
             arguments + " >" +
             (scratch / "stdout").string() + " 2>" + (scratch / "stderr").string() + " </dev/null";
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = slurp(scratch / "stdout");
  run.err = slurp(scratch / "stderr");
  return run;
}

CliRun run_cli(const std::string& arguments, const TempDir& scratch) {
  return run_program(EARSHOT_CLI, arguments, scratch);
}

}  // namespace earshot::testing
