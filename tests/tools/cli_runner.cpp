#include "tools/cli_runner.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

namespace earshot::testing {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

CliRun run_program(const std::string& binary, const std::string& arguments, const TempDir& scratch,
                   const std::string& environment) {
  std::string command = environment.empty() ? "" : "env " + environment + " ";
  command += EARSHOT_EMULATOR;
  command += std::string(command.empty() || command.back() == ' ' ? "" : " ") + binary + " " +
             arguments + " >" + (scratch / "stdout").string() + " 2>" +
             (scratch / "stderr").string() + " </dev/null";
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = slurp(scratch / "stdout");
  run.err = slurp(scratch / "stderr");
  return run;
}

CliRun run_program_with_stdout(const std::string& binary, const std::string& arguments,
                               const TempDir& scratch, const std::string& stdout_redirection,
                               const std::string& environment) {
  std::string command = environment.empty() ? "" : "env " + environment + " ";
  command += EARSHOT_EMULATOR;
  command += std::string(command.empty() || command.back() == ' ' ? "" : " ") + binary + " " +
             arguments + " " + stdout_redirection + " 2>" + (scratch / "stderr").string() +
             " </dev/null";
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = slurp(scratch / "stderr");
  return run;
}

CliRun run_program_into_closed_pipe(const std::string& binary, const std::string& arguments,
                                    const TempDir& scratch) {
  int ends[2];
  if (::pipe(ends) != 0) return {};
  ::close(ends[0]);  // nobody will ever read
  const std::string command = std::string("exec ") + EARSHOT_EMULATOR + " " + binary + " " +
                              arguments + " 2>" + (scratch / "stderr").string() + " </dev/null";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGPIPE, SIG_DFL);  // as a shell would start it
    ::dup2(ends[1], 1);
    ::close(ends[1]);
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(ends[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = slurp(scratch / "stderr");
  return run;
}

BackgroundProgram::BackgroundProgram(const std::string& binary, const std::string& arguments,
                                     const TempDir& scratch, const std::string& name)
    : out_(scratch / (name + ".out")), err_(scratch / (name + ".err")) {
  // exec: the shell becomes the program, so signals reach it.
  const std::string command = std::string("exec ") + EARSHOT_EMULATOR + " " + binary + " " +
                              arguments + " >" + out_.string() + " 2>" + err_.string() +
                              " </dev/null";
  pid_ = ::fork();
  if (pid_ == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
}

BackgroundProgram::~BackgroundProgram() {
  if (pid_ > 0 && !exited_) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
  }
}

void BackgroundProgram::signal(int number) const {
  if (pid_ > 0 && !exited_) ::kill(pid_, number);
}

bool BackgroundProgram::running() {
  if (pid_ <= 0 || exited_) return false;
  if (::waitpid(pid_, &status_, WNOHANG) == pid_) exited_ = true;
  return !exited_;
}

CliRun BackgroundProgram::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  CliRun run;
  if (running()) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
    exited_ = true;
  } else {
    run.exit_code = WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  run.out = out();
  run.err = err();
  return run;
}

CliRun run_cli(const std::string& arguments, const TempDir& scratch) {
  return run_program(EARSHOT_CLI, arguments, scratch);
}

void expect_version_line(const std::string& output, const std::string& program) {
  std::smatch m;
  const std::string cmake = slurp(std::filesystem::path(EARSHOT_SOURCE_DIR) / "CMakeLists.txt");
  ASSERT_TRUE(std::regex_search(cmake, m, std::regex(R"(project\(earshot\s+VERSION ([0-9.]+))")));
  const std::string version = m[1];
  std::string head;
  const std::string git =
      "git -C '" + std::string(EARSHOT_SOURCE_DIR) + "' rev-parse --short=12 HEAD 2>/dev/null";
  if (FILE* pipe = popen(git.c_str(), "r")) {
    char buffer[64] = {};
    if (std::fgets(buffer, sizeof buffer, pipe) != nullptr) head = buffer;
    if (pclose(pipe) != 0) head.clear();
    if (!head.empty() && head.back() == '\n') head.pop_back();
  }
  const std::string revision = head.empty() ? "unknown" : head + "(-dirty)?";
  EXPECT_TRUE(std::regex_match(
      output, std::regex(program + " " + version + R"( \(git )" + revision + R"(\)\n)")))
      << "'" << output << "', expected version " << version << ", revision " << revision;
}

long peak_rss_kb(const std::string& binary, const std::string& arguments) {
  const pid_t child = ::fork();
  if (child == 0) {
    const std::string command =
        std::string("exec ") + binary + " " + arguments + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(child, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << binary << " " << arguments;
  return usage.ru_maxrss;
}

}  // namespace earshot::testing
