// `earshot listen` against a publisher in another process (this test), over a real
// Cyclone DDS participant on loopback: every field of Detections_ arrives intact,
// sequences of 0, 1 and 8 sources included.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <regex>
#include <sstream>
#include <thread>
#include <utility>

#include "earshot/io/dds_topics.hpp"
#include "support/dds_isolation.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using ::testing::HasSubstr;

io::DdsDetections message(std::uint64_t frame_index, std::size_t sources) {
  io::DdsDetections m;
  m.header.sec = 1'765'620'000 + static_cast<std::int32_t>(frame_index);
  m.header.nanosec = 123'456'789u + static_cast<std::uint32_t>(frame_index);
  m.header.frame_id = "test_array_" + std::to_string(frame_index);
  m.frame_index = frame_index;
  for (std::size_t k = 0; k < sources; ++k) {
    // Values that %.9g prints exactly enough to round-trip a float.
    m.sources.push_back({-3.0f + 0.7f * static_cast<float>(k), 0.1f * static_cast<float>(k),
                         1.0f / static_cast<float>(k + 2), static_cast<std::uint32_t>(100 + k),
                         k % 2 ? "coasting" : "active", -0.25f * static_cast<float>(k)});
  }
  return m;
}

// Publishes `messages` on the default topics as `instance` once `listen` has matched,
// waits until they are acknowledged, and keeps the writer until `listen` has exited (at
// most 60 s): a writer gone before the listener printed its samples is, rightly, named
// "a writer gone before it was named" (seen under ASan on a loaded machine).
void publish_to(testing::BackgroundProgram& listen, const std::vector<io::DdsDetections>& messages,
                const std::string& instance = "test-publisher") {
  io::DdsSettings settings;
  settings.instance = instance;
  io::DdsPublisher publisher(settings);
  ASSERT_TRUE(io::dds::wait_for_readers(publisher.detections_writer(), 1, DDS_SECS(60)))
      << listen.err();
  for (const io::DdsDetections& m : messages) publisher.publish(m);
  dds_wait_for_acks(publisher.detections_writer(), DDS_SECS(10));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (listen.running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

TEST(ListenCli, ReceivesDetectionsWithEveryFieldIntact) {
  testing::isolate_dds();
  testing::TempDir dir;
  testing::BackgroundProgram listen(EARSHOT_CLI, "listen --json --count 3 --timeout 60", dir,
                                    "listen");
  const std::vector<io::DdsDetections> sent = {message(7, 0), message(8, 1), message(9, 8)};
  ASSERT_NO_FATAL_FAILURE(publish_to(listen, sent));
  const testing::CliRun run = listen.wait(std::chrono::seconds(60));
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const std::regex frame_re(
      R"re(^\{"frame_index": (\d+), "time": [0-9.]+, "stamp": \{"sec": (-?\d+), "nanosec": (\d+)\}, "frame_id": "([^"]*)", "publisher": "test-publisher", "latency_ms": -?[0-9.]+, "sources": \[(.*)\]\}$)re");
  const std::regex source_re(
      R"re(\{"azimuth": ([-0-9.e]+), "azimuth_deg": [-0-9.]+, "elevation": ([-0-9.e]+), "likelihood": ([-0-9.e]+), "track_id": (\d+), "state": "([a-z]*)", "azimuth_velocity": ([-0-9.e]+)\})re");
  std::istringstream lines(run.out);
  std::string line;
  std::size_t received = 0;
  while (std::getline(lines, line)) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, frame_re)) << line;
    ASSERT_LT(received, sent.size());
    const io::DdsDetections& expected = sent[received++];
    EXPECT_EQ(std::stoull(m[1]), expected.frame_index);
    EXPECT_EQ(std::stol(m[2]), expected.header.sec);
    EXPECT_EQ(std::stoul(m[3]), expected.header.nanosec);
    EXPECT_EQ(m[4], expected.header.frame_id);
    const std::string sources = m[5];
    std::size_t k = 0;
    for (auto it = std::sregex_iterator(sources.begin(), sources.end(), source_re);
         it != std::sregex_iterator(); ++it, ++k) {
      ASSERT_LT(k, expected.sources.size()) << line;
      EXPECT_EQ(std::stof((*it)[1]), expected.sources[k].azimuth);
      EXPECT_EQ(std::stof((*it)[2]), expected.sources[k].elevation);
      EXPECT_EQ(std::stof((*it)[3]), expected.sources[k].likelihood);
      EXPECT_EQ(std::stoul((*it)[4]), expected.sources[k].track_id);
      EXPECT_EQ((*it)[5], expected.sources[k].state);
      EXPECT_EQ(std::stof((*it)[6]), expected.sources[k].azimuth_velocity);
    }
    EXPECT_EQ(k, expected.sources.size()) << line;
  }
  EXPECT_EQ(received, sent.size());
}

// Nothing published: a listener that times out waiting has failed, and says on what.
// Two publishers on one topic: the listener warns once the second appears, and every line
// names whose frame it is (JSON "publisher", a [name] at the end of text lines).
TEST(ListenCli, FramesOfTwoPublishersAreToldApart) {
  testing::isolate_dds();
  testing::TempDir dir;
  testing::BackgroundProgram json(EARSHOT_CLI, "listen --json --count 2 --timeout 60", dir, "json");
  testing::BackgroundProgram text(EARSHOT_CLI, "listen --count 2 --timeout 60", dir, "text");
  // Both publishers stay up until the listeners are done, as two daemons would.
  std::vector<std::unique_ptr<io::DdsPublisher>> publishers;
  for (const auto& [instance, frame] :
       {std::pair<std::string, std::uint64_t>{"earshotd@alpha:1", 1}, {"earshotd@beta:2", 2}}) {
    io::DdsSettings settings;
    settings.instance = instance;
    publishers.push_back(std::make_unique<io::DdsPublisher>(settings));
    ASSERT_TRUE(io::dds::wait_for_readers(publishers.back()->detections_writer(), 2, DDS_SECS(60)))
        << json.err();
    publishers.back()->publish(message(frame, 1));
    dds_wait_for_acks(publishers.back()->detections_writer(), DDS_SECS(10));
  }
  const testing::CliRun run = json.wait(std::chrono::seconds(60));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("\"publisher\": \"earshotd@alpha:1\""));
  EXPECT_THAT(run.out, HasSubstr("\"publisher\": \"earshotd@beta:2\""));
  EXPECT_THAT(run.err, HasSubstr("warning: detections from 2 publishers on rt/earshot/detections, "
                                 "now also earshotd@beta:2"));
  const testing::CliRun lines = text.wait(std::chrono::seconds(60));
  ASSERT_EQ(lines.exit_code, 0) << lines.err;
  EXPECT_THAT(lines.out, HasSubstr("  [earshotd@beta:2]\n"));
}

TEST(ListenCli, TimingOutWithoutAFrameIsAnError) {
  testing::isolate_dds();
  testing::TempDir dir;
  const testing::CliRun none =
      testing::run_program(EARSHOT_CLI, "listen --count 5 --timeout 1", dir);
  EXPECT_NE(none.exit_code, 0);
  EXPECT_THAT(none.err, HasSubstr("no frame on rt/earshot/detections within 1 s"));
  const testing::CliRun plain = testing::run_cli("listen --json --timeout 0.5", dir);
  EXPECT_NE(plain.exit_code, 0);
  EXPECT_EQ(plain.out, "");
  EXPECT_THAT(plain.err, HasSubstr("no frame on rt/earshot/detections within 0.5 s"));
}

// Fewer frames than --count before the timeout: an error that counts them.
TEST(ListenCli, FewerFramesThanAskedForIsAnError) {
  testing::isolate_dds();
  testing::TempDir dir;
  testing::BackgroundProgram listen(EARSHOT_CLI, "listen --json --count 3 --timeout 2", dir,
                                    "listen");
  ASSERT_NO_FATAL_FAILURE(publish_to(listen, {message(1, 1)}));
  const testing::CliRun run = listen.wait(std::chrono::seconds(60));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_THAT(run.err, HasSubstr("1 of the 3 frames asked for on rt/earshot/detections"));
  EXPECT_THAT(run.out, HasSubstr("\"frame_index\": 1,"));  // what did arrive is printed
}

TEST(ListenCli, ABadPrefixIsRefusedAsEarshotdRefusesIt) {
  testing::TempDir dir;
  for (const char* prefix : {"bad//x", "/lead", "trail/", "sp ace", ""}) {
    const testing::CliRun run = testing::run_program(
        EARSHOT_CLI, std::string("listen --timeout 1 --prefix '") + prefix + "'", dir);
    EXPECT_NE(run.exit_code, 0) << prefix;
    EXPECT_THAT(run.err, HasSubstr("is not a ROS 2 name")) << prefix;
  }
}

TEST(ListenCli, TextLinesAndBearingStrip) {
  testing::isolate_dds();
  testing::TempDir dir;
  testing::BackgroundProgram listen(EARSHOT_CLI, "listen --bearing --count 1 --timeout 60", dir,
                                    "listen");
  io::DdsDetections m = message(3, 0);
  m.sources.push_back({1.5707964f, 0.0f, 0.91f, 0});  // +90 degrees: the robot's left
  // A track in a pause, behind on the right (-135 degrees).
  m.sources.push_back({-2.3561945f, 0.0f, 0.0f, 7, "coasting", 0.0f});
  ASSERT_NO_FATAL_FAILURE(publish_to(listen, {m}));
  const testing::CliRun run = listen.wait(std::chrono::seconds(60));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("frame      3"));
  EXPECT_THAT(run.out, HasSubstr("|   +90.0° 0.91  #7  -135.0° 0.00 (coasting)\n"));
  // 73 columns from +180 (left end) to -180: +90 is a quarter in, ahead is the middle.
  const auto bar = run.out.find('|');
  ASSERT_NE(bar, std::string::npos);
  const std::string strip = run.out.substr(bar, 73);
  EXPECT_EQ(strip.find('*'), 18u) << strip;
  EXPECT_EQ(strip.find('^'), 36u) << strip;
}

}  // namespace
}  // namespace earshot
