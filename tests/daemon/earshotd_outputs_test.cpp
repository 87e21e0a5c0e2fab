// earshotd's outputs and signals when the world around it misbehaves: a full disk or a
// closed pipe on stdout, stdout closed at start, a replay file that turns out corrupt
// half-way, a stop signal during start-up, and memory that must not grow with the file.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

#include "daemon/notify_socket.hpp"
#include "daemon/source_clip.hpp"
#include "earshot/io/audio_file.hpp"
#include "support/dds_isolation.hpp"
#include "support/test_support.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using ::testing::Not;

const bool kDdsIsolated = (testing::isolate_dds(), true);

bool emulated() { return std::string(EARSHOT_EMULATOR).size() > 0; }

// earshotd's arguments with the test's own configuration (SRP-PHAT: fast under qemu).
std::string with_config(const testing::TempDir& dir, const std::string& arguments) {
  testing::write_text(dir / "srp-phat.toml", testing::kSrpPhatConfig);
  return "--config " + (dir / "srp-phat.toml").string() + " " + arguments;
}

std::size_t lines_of(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(EarshotdOutputs, AFullDiskOnStdoutFailsTheReplayNamingIt) {
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  const CliRun run = testing::run_program_with_stdout(
      EARSHOT_CLI, with_config(dir, "--replay " + clip.string() + " --pace fast"), dir,
      ">/dev/full");
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_THAT(run.err, HasSubstr("error: standard output: No space left on device after 0 JSON "
                                 "lines; stopping"));
}

// Before: killed by SIGPIPE, without its statistics. After: the write fails with EPIPE,
// the replay says so and exits 1, with the statistics line.
TEST(EarshotdOutputs, AClosedPipeStopsTheReplayWithAnErrorNotASignal) {
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  const CliRun run = testing::run_program_into_closed_pipe(
      EARSHOT_CLI, with_config(dir, "--replay " + clip.string() + " --pace fast"), dir);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_THAT(run.err, HasSubstr("error: standard output: Broken pipe after 0 JSON lines"));
  EXPECT_THAT(run.err, HasSubstr("hops dropped"));  // the statistics line
}

// Closed at start, stdout would become Cyclone DDS's socket and the JSON lines would go
// into it: it is reopened on /dev/null first, with a warning.
TEST(EarshotdOutputs, AStdoutClosedAtStartIsReopenedOnDevNull) {
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  const CliRun run = testing::run_program_with_stdout(
      EARSHOT_CLI, with_config(dir, "--replay " + clip.string() + " --pace fast"), dir, ">&-");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("warning: standard output was closed at start; it now goes to "
                                 "/dev/null"));
  EXPECT_THAT(run.err, HasSubstr("34 frames, 0 hops dropped"));
}

// The file's header is fine, a sample 100,000 frames in is not: the replay publishes the
// frames before it, then fails naming the file and the frame.
TEST(EarshotdOutputs, AReplayFileCorruptHalfWayFailsNamingTheFrame) {
  testing::TempDir dir;
  const auto good = testing::write_source_clip(dir);
  io::AudioClip clip = io::read_audio_file(good, io::AudioRequirements{});
  clip.interleaved[100000 * 4 + 3] = NAN;
  const auto bad = dir / "nan-at-100000.wav";
  SF_INFO info{};
  info.samplerate = 48000;
  info.channels = 4;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(bad.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(sf_writef_float(f, clip.interleaved.data(), static_cast<sf_count_t>(clip.frames)),
            static_cast<sf_count_t>(clip.frames));
  sf_close(f);
  const CliRun run = testing::run_program(
      EARSHOT_CLI, with_config(dir, "--replay " + bad.string() + " --pace fast"), dir);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_THAT(run.err, HasSubstr("error: input failed: '" + bad.string() +
                                 "': non-finite sample at frame 100000"));
  // Frames ending before the bad sample's chunk (of 1024 frames, 97 * 1024 <= 100000):
  // (99328 - 8192) / 4096 + 1 = 23 whole windows.
  EXPECT_EQ(lines_of(run.out), 23u) << run.out;
}

// SIGTERM while start-up waits for a DDS subscriber: before, the default action killed
// the process at once, without statistics or STOPPING=1. Now the wait ends, earshotd
// stops as from a running state, and exits 0.
TEST(EarshotdOutputs, AStopSignalDuringStartUpStopsCleanlyWithItsStatistics) {
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  const auto socket_path = dir / "notify.sock";
  const int sock = testing::bind_notify_socket(socket_path, 100);
  ASSERT_GE(sock, 0) << socket_path;
  const std::string arguments =
      with_config(dir, "--replay " + clip.string() + " --pace fast --wait-for-subscriber 60");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("NOTIFY_SOCKET", socket_path.c_str(), 1);
    const std::string command = std::string("exec ") + EARSHOT_EMULATOR + " " + EARSHOT_CLI + " " +
                                arguments + " >" + (dir / "out").string() + " 2>" +
                                (dir / "err").string();
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Time to be well inside the wait (the method and DDS are up within a second natively).
  std::this_thread::sleep_for(std::chrono::seconds(emulated() ? 6 : 2));
  ASSERT_EQ(::kill(child, SIGTERM), 0);
  const auto sent = std::chrono::steady_clock::now();
  std::vector<std::string> messages;
  int status = 0;
  bool exited = false;
  while (std::chrono::steady_clock::now() - sent < std::chrono::seconds(30)) {
    char buffer[512];
    const ssize_t n = ::recv(sock, buffer, sizeof buffer - 1, 0);
    if (n > 0) messages.emplace_back(buffer, static_cast<std::size_t>(n));
    if (::waitpid(child, &status, WNOHANG) == child) {
      exited = true;
      break;
    }
  }
  if (!exited) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
  }
  ::close(sock);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  const std::string err = testing::slurp(dir / "err");
  ASSERT_TRUE(exited) << err;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << "\n" << err;
  EXPECT_LT(seconds, 20.0) << "the 60 s wait was not cut short";
  EXPECT_THAT(err, HasSubstr("hops dropped"));  // the statistics line
  EXPECT_THAT(err, Not(HasSubstr("no subscriber")));
  EXPECT_EQ(std::count(messages.begin(), messages.end(), "STOPPING=1"), 1) << err;
}

// Peak resident memory of `earshotd --replay FILE --output none`, in kB, from wait4.
long peak_rss_kb(const std::string& arguments) {
  const pid_t child = ::fork();
  if (child == 0) {
    const std::string command =
        std::string("exec ") + EARSHOT_CLI + " " + arguments + " --output none >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(child, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << arguments;
  return usage.ru_maxrss;
}

// A replay is read a chunk at a time: 3 s and 90 s of audio take the same memory (read
// whole, the 90 s file alone would add 66 MB of floats). Host only: under qemu the
// emulator's own memory is measured.
TEST(EarshotdOutputs, ReplayMemoryDoesNotGrowWithTheFile) {
  if (emulated()) GTEST_SKIP() << "qemu's memory, not earshotd's";
  testing::TempDir dir;
  const auto short_clip = testing::write_source_clip(dir, 3 * 48000, "short.wav");
  const auto long_clip = testing::write_source_clip(dir, 90 * 48000, "long.wav");
  const long short_kb =
      peak_rss_kb(with_config(dir, "--replay " + short_clip.string() + " --pace fast"));
  const long long_kb =
      peak_rss_kb(with_config(dir, "--replay " + long_clip.string() + " --pace fast"));
  EXPECT_LT(long_kb, short_kb + 4 * 1024)
      << short_kb << " kB for 3 s, " << long_kb << " kB for 90 s";
}

}  // namespace
}  // namespace earshot
