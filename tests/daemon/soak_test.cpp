// Soak: earshotd for an hour of audio, and in real time under a competing CPU load.
//  - An hour (a reference clip replayed 1200 times as one stream, --repeat) at fast pace
//    on the shipped default network, DDS on with `earshot listen` attached: after warm-up
//    its resident memory does not grow, nor its open descriptors or threads, and no frame
//    is lost or left unpublished.
//  - Real time with twice as many busy processes as cores beside it: every hop is either
//    processed or dropped and counted (none lost in between), and the systemd watchdog
//    keeps beating within its interval.
// Host only, without sanitizers: an hour of audio under qemu or ASan takes far too long.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/exit_line.hpp"
#include "daemon/notify_socket.hpp"
#include "support/dds_isolation.hpp"
#include "support/test_support.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using ::testing::HasSubstr;

bool too_slow_here() {
#ifdef EARSHOT_SANITIZED
  return true;
#else
  return std::string(EARSHOT_EMULATOR).size() > 0;
#endif
}

// Frames of `repeats` passes of a 144,000-frame clip: windows of 8192 every 4096.
long frames_of(long repeats) { return (repeats * 144000 - 8192) / 4096 + 1; }

#ifdef EARSHOT_TOOL  // the subscriber is `earshot listen`
// A process's footprint, from /proc.
struct Footprint {
  double t_s = 0;  // since the start of the run
  long rss_kb = -1;
  long peak_rss_kb = -1;  // VmHWM: the largest RSS so far
  long threads = -1;
  long fds = -1;
};

std::optional<Footprint> footprint_of(pid_t pid, double t_s) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  Footprint f;
  f.t_s = t_s;
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") status >> f.rss_kb;
    if (key == "VmHWM:") status >> f.peak_rss_kb;
    if (key == "Threads:") status >> f.threads;
  }
  std::error_code ec;
  long fds = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++fds;
  }
  f.fds = ec ? -1 : fds;
  if (f.rss_kb < 0 || f.threads < 0 || f.fds < 0) return std::nullopt;  // gone, or a zombie
  return f;
}

TEST(EarshotdSoak, AnHourOfAudioGrowsNoMemoryFilesOrThreadsAndLosesNoFrame) {
  if (too_slow_here()) GTEST_SKIP() << "an hour of audio: host build without sanitizers only";
  testing::isolate_dds();
  testing::TempDir dir;
  constexpr long kRepeats = 1200;  // 3 s x 1200 = 1 hour
  const long frames = frames_of(kRepeats);
  testing::write_text(dir / "defaults.toml", "");  // the shipped default: TSNN-GCCFB, int8
  testing::BackgroundProgram listen(
      EARSHOT_TOOL, "listen --json --count " + std::to_string(frames) + " --timeout 900", dir,
      "listen");
  testing::BackgroundProgram daemon(EARSHOT_CLI,
                                    "--config " + (dir / "defaults.toml").string() + " --replay " +
                                        testing::test_data("ref_one_speaker.wav").string() +
                                        " --repeat " + std::to_string(kRepeats) +
                                        " --pace fast --wait-for-subscriber 60",
                                    dir, "earshotd");

  std::vector<Footprint> samples;
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  while (daemon.running() && seconds() < 900) {
    if (auto f = footprint_of(daemon.pid(), seconds())) samples.push_back(*f);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  const testing::CliRun run = daemon.wait(std::chrono::seconds(30));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("x1200"));
  const testing::ExitLine counts = testing::parse_exit_line(run.err);
  ASSERT_TRUE(counts.found) << run.err;
  EXPECT_EQ(counts.frames, frames) << run.err;
  EXPECT_EQ(counts.hops_dropped, 0);
  EXPECT_EQ(counts.frames_lost, 0);
  EXPECT_EQ(counts.frames_unpublished, 0);
  // One JSON line per frame, the last one the stream's last frame.
  std::ifstream out(dir / "earshotd.out");
  std::string line, last;
  long lines = 0;
  while (std::getline(out, line)) {
    ++lines;
    last = line;
  }
  EXPECT_EQ(lines, frames);
  EXPECT_THAT(last, HasSubstr("\"frame_index\": " + std::to_string(frames - 1) + ","));

  // Warm-up is the first fifth of the run; the footprint after it must stay flat: the
  // largest RSS of the last 40 % within 1 MiB of the largest of the second fifth, and
  // threads and descriptors the same in every sample between warm-up and shutdown.
  ASSERT_GE(samples.size(), 40u) << "too few samples: a run of " << seconds() << " s";
  const double end = samples.back().t_s;
  long early_rss = 0, late_rss = 0;
  const Footprint* reference = nullptr;
  for (const Footprint& f : samples) {
    if (f.t_s < 0.2 * end) continue;
    if (f.t_s < 0.4 * end) early_rss = std::max(early_rss, f.rss_kb);
    if (f.t_s >= 0.6 * end) late_rss = std::max(late_rss, f.rss_kb);
    if (f.t_s > 0.95 * end) continue;  // shutdown may already be under way
    if (reference == nullptr) reference = &f;
    EXPECT_EQ(f.threads, reference->threads) << "at " << f.t_s << " s";
    EXPECT_EQ(f.fds, reference->fds) << "at " << f.t_s << " s";
  }
  EXPECT_LE(late_rss - early_rss, 1024)
      << "RSS grew from " << early_rss << " kB to " << late_rss << " kB over an hour of audio";
  // Issue 17's budget for the default daemon (TSNN-GCCFB int8) over an hour: 20 MB at its
  // largest, start-up included (18.5 MB measured on 2026-12-22; 23.4 MB before the model
  // file was streamed and its float weights left unread).
  EXPECT_LE(samples.back().peak_rss_kb, 20 * 1024);
  std::printf(
      "soak: %ld frames in %.1f s; RSS %ld kB after warm-up, %ld kB at the end, peak %ld kB; "
      "%ld threads, %ld descriptors\n",
      frames, end, early_rss, late_rss, samples.back().peak_rss_kb,
      reference ? reference->threads : -1, reference ? reference->fds : -1);

  // The subscriber was attached throughout and got the stream (DDS keeps the last few
  // frames for a slow reader: it may skip some, but it must reach the end).
  const testing::CliRun heard = listen.wait(std::chrono::seconds(30));
  EXPECT_THAT(heard.out, HasSubstr("{\"frame_index\": " + std::to_string(frames - 1) + ","))
      << heard.err;
}
#endif

// Busy processes: `count` shells spinning until killed.
class CpuLoad {
 public:
  explicit CpuLoad(unsigned count) {
    for (unsigned k = 0; k < count; ++k) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        ::execl("/bin/sh", "sh", "-c", "while :; do :; done", static_cast<char*>(nullptr));
        ::_exit(127);
      }
      if (pid > 0) pids_.push_back(pid);
    }
  }
  ~CpuLoad() {
    for (pid_t pid : pids_) ::kill(pid, SIGKILL);
    for (pid_t pid : pids_) ::waitpid(pid, nullptr, 0);
  }
  std::size_t size() const { return pids_.size(); }

 private:
  std::vector<pid_t> pids_;
};

TEST(EarshotdSoak, UnderCompetingLoadEveryHopIsCountedAndTheWatchdogBeats) {
  if (too_slow_here()) GTEST_SKIP() << "timing under load: host build without sanitizers only";
  testing::TempDir dir;
  const auto socket_path = dir / "notify.sock";
  const int sock = testing::bind_notify_socket(socket_path, 100);
  ASSERT_GE(sock, 0) << socket_path;
  testing::write_text(dir / "defaults.toml", "[output]\ndds = false\n");
  constexpr long kRepeats = 4;  // 12 s in real time
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  CpuLoad load(2 * cores);
  ASSERT_EQ(load.size(), 2 * cores);

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("NOTIFY_SOCKET", socket_path.c_str(), 1);
    ::setenv("WATCHDOG_USEC", "1000000", 1);  // earshotd beats every half interval
    const std::string command = std::string("exec ") + EARSHOT_CLI + " --config " +
                                (dir / "defaults.toml").string() + " --replay " +
                                testing::test_data("ref_one_speaker.wav").string() + " --repeat " +
                                std::to_string(kRepeats) + " >" + (dir / "out.jsonl").string() +
                                " 2>" + (dir / "err.txt").string();
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::vector<double> beats;  // seconds since start of each WATCHDOG=1
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  bool exited = false;
  while (!exited && std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    char buffer[512];
    const ssize_t n = ::recv(sock, buffer, sizeof buffer - 1, 0);
    if (n > 0 && std::string(buffer, static_cast<std::size_t>(n)).rfind("WATCHDOG=1", 0) == 0) {
      beats.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    exited = ::waitpid(child, &status, WNOHANG) == child;
  }
  ::close(sock);
  if (!exited) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
  }
  const std::string err = testing::slurp(dir / "err.txt");
  ASSERT_TRUE(exited && WIFEXITED(status) && WEXITSTATUS(status) == 0) << err;
  const testing::ExitLine counts = testing::parse_exit_line(err);
  ASSERT_TRUE(counts.found) << err;
  // Every hop of the stream is accounted for: processed, or dropped and counted.
  EXPECT_EQ(counts.frames + counts.hops_dropped, frames_of(kRepeats)) << err;
  EXPECT_EQ(counts.frames_lost, 0) << err;
  EXPECT_EQ(counts.frames_unpublished, 0) << err;
  // Latency did not grow: the backlog stayed within what a skipping worker leaves (as in
  // the slow-worker test), and the last frame published is the stream's last.
  EXPECT_LE(counts.max_backlog_frames,
            testing::skipping_backlog_bound_frames(counts.slowest_frame_s))
      << err;
  const std::string out = testing::slurp(dir / "out.jsonl");
  const auto last_line = out.rfind("{\"frame_index\": ");
  ASSERT_NE(last_line, std::string::npos);
  EXPECT_EQ(std::stol(out.substr(last_line + 16)), frames_of(kRepeats) - 1) << err;
  // The watchdog kept beating: never a gap of a whole interval, over the whole run.
  ASSERT_GE(beats.size(), 12u) << err;
  double widest = 0;
  for (std::size_t k = 1; k < beats.size(); ++k) widest = std::max(widest, beats[k] - beats[k - 1]);
  EXPECT_LT(widest, 1.0) << beats.size() << " beats; " << err;
  std::printf(
      "under load (%zu busy processes): %ld frames, %ld hops dropped, %zu watchdog beats, "
      "widest gap %.3f s\n",
      load.size(), counts.frames, counts.hops_dropped, beats.size(), widest);
}

}  // namespace
}  // namespace earshot
