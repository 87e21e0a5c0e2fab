// earshot: the command line of the earshot speaker localization toolkit.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "earshot/io/standard_streams.hpp"
#include "earshot/version.hpp"
#include "eval_command.hpp"
#include "features_command.hpp"
#include "listen_command.hpp"
#include "localize_command.hpp"
#include "model_command.hpp"
#include "quantize_command.hpp"
#include "sim_command.hpp"

int main(int argc, char** argv) {
  // Before anything opens a file or socket that would take a closed descriptor's place.
  const std::string closed = earshot::io::reopen_closed_standard_streams();
  if (!closed.empty()) {
    std::fprintf(stderr, "earshot: warning: %s was closed at start; it now goes to /dev/null\n",
                 closed.c_str());
  }
  CLI::App app{"earshot: detect and localize simultaneous speakers from a microphone array"};
  app.set_version_flag("--version", earshot::version_line("earshot"));
  app.require_subcommand(1);
  earshot::tools::add_features_command(app);
  earshot::tools::add_localize_command(app);
  earshot::tools::add_eval_command(app);
  earshot::tools::add_listen_command(app);
  earshot::tools::add_sim_command(app);
  earshot::tools::add_model_command(app);
  earshot::tools::add_quantize_command(app);
  try {
    app.parse(argc, argv);
    earshot::io::check_standard_output();  // a result that did not reach stdout is a failure
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    // Errors from our own code already name the file or field at fault.
    std::fprintf(stderr, "earshot: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
