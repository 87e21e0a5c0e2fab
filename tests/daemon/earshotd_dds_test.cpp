// earshotd on DDS, end to end across processes on loopback: `earshot listen` receives
// every frame of a replay with the right azimuth, frame indices and stamps; a
// subscriber that joins late still gets the status (transient local); a subscriber
// that never reads does not slow the worker down.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "daemon/source_clip.hpp"
#include "earshot/core/doa_coding.hpp"
#include "earshot/io/dds_topics.hpp"
#include "support/dds_isolation.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// The daemon machinery under test, with SRP-PHAT pinned: cheap enough for qemu and TSan.
std::string earshotd_arguments(const testing::TempDir& dir, const std::string& arguments) {
  testing::write_text(dir / "srp-phat.toml", testing::kSrpPhatConfig);
  return "--config " + (dir / "srp-phat.toml").string() + " --output none " + arguments;
}

double wall_clock_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

#ifdef EARSHOT_TOOL
TEST(EarshotdDds, ListenReceivesEveryFrameOfAReplay) {
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  testing::BackgroundProgram listen(EARSHOT_TOOL, "listen --json --count 34 --timeout 120", dir,
                                    "listen");
  // The replay starts once the listener has matched, so it misses no frame; a writer
  // history that holds the whole replay keeps a listener slowed by a loaded machine from
  // losing frames the default depth (4) would overwrite before they were acknowledged
  // (seen in a fresh-clone run beside the memory tests).
  const testing::CliRun daemon = testing::run_program(
      EARSHOT_CLI,
      earshotd_arguments(dir, "--replay " + clip.string() +
                                  " --pace fast --wait-for-subscriber 60 --output.qos_depth 64"),
      dir);
  ASSERT_EQ(daemon.exit_code, 0) << daemon.err;
  EXPECT_THAT(daemon.err, Not(HasSubstr("no subscriber")));
  const testing::CliRun run = listen.wait(std::chrono::seconds(60));
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const std::regex frame_re(
      R"re(^\{"frame_index": (\d+), "time": ([0-9.]+), "stamp": .*"frame_id": "([^"]*)", .*"sources": \[(.*)\]\}$)re");
  const std::regex azimuth_re(R"("azimuth": ([-0-9.e]+))");
  std::istringstream lines(run.out);
  std::string line;
  std::uint64_t expected_index = 0;
  std::size_t on_target = 0;
  while (std::getline(lines, line)) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, frame_re)) << line;
    EXPECT_EQ(std::stoull(m[1]), expected_index);  // consecutive, none lost
    // A fast replay stamps the file's time of the frame's last sample.
    const double k = static_cast<double>(expected_index);
    EXPECT_NEAR(std::stod(m[2]), (k * 4096.0 + 8191.0) / 48000.0, 2e-6) << line;
    EXPECT_EQ(m[3], "earshot_array");
    const std::string sources = m[4];
    std::smatch az;
    if (std::regex_search(sources, az, azimuth_re)) {
      const double degrees = std::stod(az[1]) * 180.0 / std::numbers::pi;  // radians on DDS
      if (angular_distance_deg(degrees, testing::kSourceAzimuth) <= 3.0) ++on_target;
      // Tracking is on by default: the first source is the strongest speaker, track 1.
      EXPECT_THAT(sources, HasSubstr("\"track_id\": 1, \"state\": \"active\"")) << line;
    } else {
      EXPECT_LT(expected_index, 1u) << "only the frames before a speaker is confirmed are empty";
    }
    ++expected_index;
  }
  EXPECT_EQ(expected_index, 34u);
  EXPECT_GE(on_target, 31u);
}
#endif

TEST(EarshotdDds, ALateSubscriberGetsTheLatestStatus) {
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  testing::BackgroundProgram daemon(
      EARSHOT_CLI, earshotd_arguments(dir, "--replay " + clip.string()), dir, "earshotd");
  // Join once the daemon has been running for a while (its first status is out).
  const auto started = std::chrono::steady_clock::now();
  while (daemon.err().find("srp-phat on replay") == std::string::npos &&
         std::chrono::steady_clock::now() - started < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double joined = wall_clock_now_s();
  io::DdsSubscriber late(io::DdsSettings{});
  std::vector<io::DdsStatus> status;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (status.empty() && std::chrono::steady_clock::now() < deadline) {
    late.wait(DDS_MSECS(100));
    status = late.take_status();
  }
  ASSERT_FALSE(status.empty()) << daemon.err();
  // The first sample was published before we existed: it came from the writer's
  // transient-local history.
  EXPECT_LT(status.front().header.seconds(), joined);
  EXPECT_EQ(status.front().state, "running");
  EXPECT_EQ(status.front().model, "srp-phat");
  EXPECT_EQ(status.front().header.frame_id, "earshot_array");
  EXPECT_TRUE(std::regex_match(status.front().instance, std::regex(R"(earshotd@[^:]+:\d+)")))
      << status.front().instance;
  const testing::CliRun run = daemon.wait(std::chrono::seconds(60));
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

// The instance a daemon announced on its start-up line ("..., DDS as earshotd@host:pid").
std::string announced_instance(const testing::BackgroundProgram& daemon) {
  std::smatch m;
  const std::string err = daemon.err();
  return std::regex_search(err, m, std::regex(R"(DDS as (earshotd@\S+:\d+))")) ? m[1].str() : "";
}

// Two earshotd on one domain and prefix (before: both published, neither said a word,
// and a listener got their frames interleaved): each warns naming the other, and a
// subscriber can tell their frames apart by publisher.
TEST(EarshotdDds, TwoDaemonsOnOneTopicWarnNamingEachOther) {
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir, 48000 * 20, "long.wav");
  io::DdsSubscriber listener(io::DdsSettings{});
  testing::BackgroundProgram first(
      EARSHOT_CLI, earshotd_arguments(dir, "--replay " + clip.string()), dir, "first");
  testing::BackgroundProgram second(
      EARSHOT_CLI, earshotd_arguments(dir, "--replay " + clip.string()), dir, "second");
  std::set<std::string> publishers;
  const std::string warning = "warning: another publisher on rt/earshot/detections: ";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         (first.err().find(warning) == std::string::npos ||
          second.err().find(warning) == std::string::npos || publishers.size() < 2)) {
    listener.wait(DDS_MSECS(100));
    for (const io::DdsDetections& frame : listener.take_detections()) {
      publishers.insert(frame.publisher);
    }
  }
  const std::string a = announced_instance(first), b = announced_instance(second);
  ASSERT_FALSE(a.empty()) << first.err();
  ASSERT_FALSE(b.empty()) << second.err();
  EXPECT_NE(a, b);
  EXPECT_THAT(first.err(), HasSubstr(warning + b));
  EXPECT_THAT(second.err(), HasSubstr(warning + a));
  EXPECT_EQ(publishers, (std::set<std::string>{a, b}));
  first.signal(SIGTERM);
  second.signal(SIGTERM);
  EXPECT_EQ(first.wait(std::chrono::seconds(30)).exit_code, 0);
  EXPECT_EQ(second.wait(std::chrono::seconds(30)).exit_code, 0);
}

TEST(EarshotdDds, ASubscriberThatNeverReadsDoesNotStallTheWorker) {
  // CI time: 116 frames of the shipped network take over a minute under qemu; the writer's
  // configuration that keeps a stuck reader from stalling anyone is the same on every
  // target, and this test runs on the host, under ThreadSanitizer and under ASan.
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "too slow emulated (CI time)";
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir, 48000 * 10, "long.wav");  // 116 frames
  io::DdsSubscriber stuck(io::DdsSettings{}, 1);  // matched, never takes
  const testing::CliRun run = testing::run_program(
      EARSHOT_CLI,
      earshotd_arguments(dir, "--replay " + clip.string() +
                                  " --pace fast --output.likelihood true --wait-for-subscriber 60"),
      dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("116 frames, 0 hops dropped"));
  dds_subscription_matched_status_t matched{};
  dds_get_subscription_matched_status(stuck.detections_reader(), &matched);
  EXPECT_GE(matched.total_count, 1u);  // it really was a matched subscriber
}

TEST(EarshotdDds, TheLikelihoodMapPeaksAtTheSource) {
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  io::DdsSubscriber subscriber(io::DdsSettings{});
  const testing::CliRun run = testing::run_program(
      EARSHOT_CLI,
      earshotd_arguments(dir, "--replay " + clip.string() +
                                  " --pace fast --output.likelihood true --wait-for-subscriber 60"),
      dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // Best effort, but on loopback with a queue of 256 nothing is lost in practice; the
  // test needs only most of the frames.
  std::vector<io::DdsLikelihoodMap> maps;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (maps.size() < 34 && std::chrono::steady_clock::now() < deadline) {
    subscriber.wait(DDS_MSECS(100));
    for (auto& m : subscriber.take_likelihood()) maps.push_back(std::move(m));
  }
  ASSERT_GE(maps.size(), 20u);
  std::size_t on_target = 0;
  for (const io::DdsLikelihoodMap& map : maps) {
    ASSERT_EQ(map.likelihood.size(), 360u);
    EXPECT_EQ(map.azimuth_min, 0.0f);
    EXPECT_FLOAT_EQ(map.azimuth_increment, static_cast<float>(std::numbers::pi / 180.0));
    EXPECT_EQ(map.header.frame_id, "earshot_array");
    const auto best = std::max_element(map.likelihood.begin(), map.likelihood.end());
    const double degrees = static_cast<double>(best - map.likelihood.begin());
    if (angular_distance_deg(degrees, testing::kSourceAzimuth) <= 3.0) ++on_target;
  }
  EXPECT_GE(on_target, maps.size() * 9 / 10);
}

TEST(EarshotdDds, WithoutASubscriberEveryFrameIsStillProcessed) {
  testing::isolate_dds();
  testing::TempDir dir;
  const auto clip = testing::write_source_clip(dir);
  const testing::CliRun run = testing::run_program(
      EARSHOT_CLI, earshotd_arguments(dir, "--replay " + clip.string() + " --pace fast"), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("34 frames, 0 hops dropped"));
}

}  // namespace
}  // namespace earshot
