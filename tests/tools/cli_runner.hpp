#pragma once
// Runs the real `earshot` binary (through the cross emulator when there is one),
// capturing its exit status, stdout and stderr.

#include <sys/types.h>

#include <chrono>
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
CliRun run_program(const std::string& binary, const std::string& arguments, const TempDir& scratch,
                   const std::string& environment = "");
// As run_program, but stdout goes where `stdout_redirection` says (">/dev/full", ">&-"
// to close it); out stays empty.
CliRun run_program_with_stdout(const std::string& binary, const std::string& arguments,
                               const TempDir& scratch, const std::string& stdout_redirection,
                               const std::string& environment = "");
// As run_program, with stdout a pipe whose reading end is closed before the program
// starts: every write to it fails with EPIPE (or kills by SIGPIPE: exit_code -1).
CliRun run_program_into_closed_pipe(const std::string& binary, const std::string& arguments,
                                    const TempDir& scratch);
// The earshot command line.
CliRun run_cli(const std::string& arguments, const TempDir& scratch);

// The largest resident memory (kB) of the program run with `arguments` (its output
// thrown away); a failed run fails the calling test.
long peak_rss_kb(const std::string& binary, const std::string& arguments);

std::string slurp(const std::filesystem::path& path);

// Checks a --version output against the project, independently of the generated
// header: "<program> <project() VERSION of CMakeLists.txt> (git <HEAD, as git
// rev-parse gives it>[-dirty])\n", or "(git unknown)" where the source is no checkout.
void expect_version_line(const std::string& output, const std::string& program);

// A program running in the background (through the emulator when there is one), its
// stdout and stderr going to <scratch>/<name>.out and .err. Killed if still running
// when destroyed.
class BackgroundProgram {
 public:
  BackgroundProgram(const std::string& binary, const std::string& arguments, const TempDir& scratch,
                    const std::string& name);
  ~BackgroundProgram();
  BackgroundProgram(const BackgroundProgram&) = delete;
  BackgroundProgram& operator=(const BackgroundProgram&) = delete;

  void signal(int number) const;
  bool running();
  // The program's process (the shell execs it: the same pid).
  pid_t pid() const { return pid_; }
  // Waits for the exit (killing the program after `timeout`: exit_code -1 then).
  CliRun wait(std::chrono::milliseconds timeout);
  std::string out() const { return slurp(out_); }
  std::string err() const { return slurp(err_); }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
  std::filesystem::path out_, err_;
};

}  // namespace earshot::testing
