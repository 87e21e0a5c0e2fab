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
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "daemon/live_fifo.hpp"
#include "daemon/notify_socket.hpp"
#include "daemon/source_clip.hpp"
#include "earshot/core/array_geometry.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/dds_topics.hpp"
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
// Live, a closed pipe on stdout is not the end of the service: it warns once, stops the
// JSON lines and keeps publishing on DDS (before: SIGPIPE killed it, and DDS with it).
TEST(EarshotdOutputs, ALiveServiceWhosePipeClosesWarnsOnceAndKeepsPublishingOnDds) {
  testing::TempDir dir;
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  constexpr std::size_t kPeriod = 1024, kChunks = 141;  // 3 s: 34 frames
  const std::vector<std::int16_t> raw = testing::to_s16(testing::plane_wave(
      pepper, direction_from_angles(testing::kSourceAzimuth * std::numbers::pi / 180.0, 0.2), 9u,
      kPeriod * kChunks, -1, 0.05f));
  testing::LiveFifo live(dir);
  io::DdsSubscriber listener(io::DdsSettings{});
  int ends[2];
  ASSERT_EQ(::pipe(ends), 0);
  const auto err_path = dir / "err.txt";
  const std::string command =
      std::string("exec ") + EARSHOT_EMULATOR + " " + EARSHOT_CLI + " " +
      with_config(dir, std::string("--capture.device ") + testing::LiveFifo::kDevice +
                           " --capture.format S16_LE") +
      " 2>" + err_path.string() + " </dev/null";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("HOME", dir.path().c_str(), 1);
    ::signal(SIGPIPE, SIG_DFL);  // as a shell would start it
    ::dup2(ends[1], 1);
    ::close(ends[0]);
    ::close(ends[1]);
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(ends[1]);
  std::atomic<bool> fed{false}, feeding{true};
  std::thread feeder([&] {
    fed = live.open_for_writing() && live.feed(raw, pepper.size(), kPeriod);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last window
    feeding = false;
  });
  // The first JSON line, then the reader goes away.
  FILE* json = ::fdopen(ends[0], "r");
  char line[8192] = {};
  const bool got_line = std::fgets(line, sizeof line, json) != nullptr;
  std::fclose(json);
  std::size_t dds_frames = 0;
  while (feeding) {
    listener.wait(DDS_MSECS(100));
    dds_frames += listener.take_detections().size();
  }
  feeder.join();
  ::kill(child, SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  live.close();
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  dds_frames += listener.take_detections().size();
  const std::string err = testing::slurp(err_path);
  ASSERT_TRUE(fed.load()) << err;
  EXPECT_TRUE(got_line) << err;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << err;
  const std::string warning = "warning: standard output: Broken pipe after ";
  ASSERT_THAT(err, HasSubstr(warning));
  EXPECT_EQ(err.find(warning), err.rfind(warning)) << "warned more than once: " << err;
  EXPECT_THAT(err, HasSubstr("JSON lines; no more JSON lines, DDS publishing goes on"));
  // JSON lines stopped after a few; DDS carried on to the end (an emulated worker skips).
  const std::size_t lines = std::stoul(err.substr(err.find(warning) + warning.size()));
  EXPECT_GT(dds_frames, lines + 3) << err;
  EXPECT_GE(dds_frames, emulated() ? 4u : 30u) << err;
}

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

// A replay is read a chunk at a time: 3 s and 90 s of audio take the same memory (read
// whole, the 90 s file alone would add 66 MB of floats). Host only: under qemu the
// emulator's own memory is measured.
TEST(EarshotdOutputs, ReplayMemoryDoesNotGrowWithTheFile) {
  if (emulated()) GTEST_SKIP() << "qemu's memory, not earshotd's";
  testing::TempDir dir;
  const auto short_clip = testing::write_source_clip(dir, 3 * 48000, "short.wav");
  const auto long_clip = testing::write_source_clip(dir, 90 * 48000, "long.wav");
  const long short_kb = testing::peak_rss_kb(
      EARSHOT_CLI,
      with_config(dir, "--replay " + short_clip.string() + " --pace fast --output none"));
  const long long_kb = testing::peak_rss_kb(
      EARSHOT_CLI,
      with_config(dir, "--replay " + long_clip.string() + " --pace fast --output none"));
  EXPECT_LT(long_kb, short_kb + 4 * 1024)
      << short_kb << " kB for 3 s, " << long_kb << " kB for 90 s";
}

}  // namespace
}  // namespace earshot
