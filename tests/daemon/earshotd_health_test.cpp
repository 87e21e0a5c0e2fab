// earshotd's channel health, end to end on replays of a reference clip with faults made
// by hand: each fault is logged once when it begins (after the one-second onset, so at
// 1.00 s of audio) and once when it ends, the exit line names what is still wrong, the
// status topic carries it, and a healthy clip logs nothing. The daemon keeps running
// through all of it: every replay exits 0 with every frame processed.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "daemon/exit_line.hpp"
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

constexpr std::size_t kChannels = 4;

std::vector<float> reference_clip() {
  io::AudioRequirements pepper;
  pepper.channels = kChannels;
  return io::read_audio_file(testing::test_data("ref_one_speaker.wav"), pepper).interleaved;
}

// The clip `times` times over, end to end.
std::vector<float> repeated(const std::vector<float>& clip, std::size_t times) {
  std::vector<float> out;
  for (std::size_t t = 0; t < times; ++t) out.insert(out.end(), clip.begin(), clip.end());
  return out;
}

CliRun replay(const testing::TempDir& dir, const std::string& name,
              const std::vector<float>& audio) {
  io::write_wav16(dir / name, audio, kChannels, 48000);
  // The channels' health does not depend on the method: SRP-PHAT, cheap under qemu (the
  // shipped network took 27 s a test on Pepper's emulated build).
  testing::write_text(dir / "srp-phat.toml", testing::kSrpPhatConfig);
  return testing::run_program(EARSHOT_CLI,
                              "--config " + (dir / "srp-phat.toml").string() +
                                  " --output none --replay " + (dir / name).string() +
                                  " --pace fast",
                              dir);
}

std::size_t count_of(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(EarshotdHealth, AHealthyClipLogsNoFault) {
  testing::TempDir dir;
  const CliRun run = replay(dir, "healthy.wav", repeated(reference_clip(), 2));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, Not(HasSubstr("warning: channel")));
  EXPECT_THAT(run.err, Not(HasSubstr("input silent")));
  EXPECT_THAT(run.err, Not(HasSubstr("health at the end")));
}

TEST(EarshotdHealth, AStuckChannelThatRecoversAndAClippingOneAreLoggedAsTheyBeginAndEnd) {
  testing::TempDir dir;
  const std::vector<float> clip = reference_clip();
  std::vector<float> audio = repeated(clip, 3);  // about 9 s
  const std::size_t frames = audio.size() / kChannels;
  for (std::size_t k = 0; k < frames; ++k) {
    if (k < clip.size() / kChannels) audio[k * kChannels + 1] = 0.3f;  // stuck for 3 s
    // Channel 3 with 50 dB too much gain, saturating at the converter's limits.
    float& v = audio[k * kChannels + 3];
    v = std::clamp(v * 316.0f, -1.0f, 32767.0f / 32768.0f);
  }
  const CliRun run = replay(dir, "faults.wav", audio);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("earshotd: warning: channel 1 stuck at 1.00 s of audio (stuck "
                                 "at +0.300, level -inf dBFS)"));
  // It ends two seconds (the release) after the last stuck block, near the clip's end.
  EXPECT_THAT(run.err, HasSubstr("earshotd: channel 1 no longer stuck at 5."));
  EXPECT_THAT(run.err, HasSubstr("earshotd: warning: channel 3 clipping at 1.00 s of audio ("));
  EXPECT_EQ(count_of(run.err, "channel 3 clipping at"), 1u) << run.err;  // not flickering
  EXPECT_THAT(run.err, Not(HasSubstr("channel 0 ")));
  EXPECT_THAT(run.err, Not(HasSubstr("channel 2 ")));
  EXPECT_THAT(run.err, HasSubstr("; health at the end: channel 3 clipping"));
  const testing::ExitLine exit = testing::parse_exit_line(run.err);
  ASSERT_TRUE(exit.found) << run.err;
  EXPECT_GE(exit.frames, 100u);  // every frame of the 9 s was processed
}

TEST(EarshotdHealth, DeadUncorrelatedAndSilentInputsAreNamed) {
  testing::TempDir dir;
  const std::vector<float> clip = reference_clip();
  std::vector<float> dead = clip, noisy = clip;
  double power = 0;
  for (std::size_t k = 0; k < clip.size(); k += kChannels) power += clip[k] * clip[k];
  const double rms = std::sqrt(power / static_cast<double>(clip.size() / kChannels));
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, rms);
  for (std::size_t k = 0; k < clip.size(); k += kChannels) {
    dead[k + 2] = 0.0f;
    noisy[k] = static_cast<float>(normal(rng));  // channel 0 hears only its own noise
  }
  const CliRun dead_run = replay(dir, "dead.wav", dead);
  ASSERT_EQ(dead_run.exit_code, 0) << dead_run.err;
  EXPECT_THAT(dead_run.err, HasSubstr("earshotd: warning: channel 2 dead at 1.00 s of audio "
                                      "(level -inf dBFS, the loudest channel -"));
  EXPECT_THAT(dead_run.err, HasSubstr("health at the end: channel 2 dead"));

  const CliRun noisy_run = replay(dir, "noisy.wav", noisy);
  ASSERT_EQ(noisy_run.exit_code, 0) << noisy_run.err;
  EXPECT_THAT(noisy_run.err,
              HasSubstr("earshotd: warning: channel 0 uncorrelated at 1.00 s of audio (its best "
                        "correlation with another channel 0."));
  EXPECT_THAT(noisy_run.err, HasSubstr("health at the end: channel 0 uncorrelated"));

  // Two seconds of digital silence, then the clip: silence begins at 1 s and ends 2 s
  // (the release) after the sound came back.
  std::vector<float> silent(2 * 48000 * kChannels, 0.0f);
  silent.insert(silent.end(), clip.begin(), clip.end());
  const CliRun silent_run = replay(dir, "silent.wav", silent);
  ASSERT_EQ(silent_run.exit_code, 0) << silent_run.err;
  EXPECT_THAT(silent_run.err,
              HasSubstr("earshotd: warning: input silent at 1.00 s of audio (level -inf dBFS)"));
  EXPECT_THAT(silent_run.err,
              HasSubstr("earshotd: input no longer silent at 4.00 s of audio (after 3.00 s)"));
  EXPECT_THAT(silent_run.err, Not(HasSubstr("health at the end")));
}

// The status topic says it too: "ok" before the onset, then the fault, to the last
// ("stopped") sample.
TEST(EarshotdHealth, TheStatusTopicCarriesTheFault) {
  testing::isolate_dds();
  testing::TempDir dir;
  std::vector<float> dead = repeated(reference_clip(), 2);
  for (std::size_t k = 2; k < dead.size(); k += kChannels) dead[k] = 0.0f;
  io::write_wav16(dir / "dead.wav", dead, kChannels, 48000);
  testing::write_text(dir / "defaults.toml", "");
  io::DdsSubscriber listener(io::DdsSettings{});
  testing::BackgroundProgram daemon(EARSHOT_CLI,
                                    "--config " + (dir / "defaults.toml").string() +
                                        " --output none --replay " + (dir / "dead.wav").string() +
                                        " --pace realtime",
                                    dir, "earshotd");
  std::vector<io::DdsStatus> seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         (seen.empty() || seen.back().state != "stopped")) {
    listener.wait(DDS_MSECS(100));
    for (io::DdsStatus& s : listener.take_status()) seen.push_back(std::move(s));
  }
  const CliRun run = daemon.wait(std::chrono::seconds(60));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_FALSE(seen.empty()) << run.err;
  EXPECT_EQ(seen.front().health, "ok");  // "running", published before any block ended
  EXPECT_EQ(seen.back().state, "stopped");
  EXPECT_EQ(seen.back().health, "channel 2 dead");
}

}  // namespace
}  // namespace earshot
