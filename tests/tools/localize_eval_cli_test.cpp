// `earshot localize` and `earshot eval` end to end on real files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/io/audio_file.hpp"
#include "support/test_support.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using testing::run_cli;

struct Row {
  std::string clip;
  std::size_t frame;
  double azimuth;
  double score;
};

std::vector<Row> parse_rows(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "clip,frame,azimuth_deg,score");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    Row row;
    fields >> row.clip >> row.frame >> row.azimuth >> row.score;
    EXPECT_FALSE(fields.fail()) << line;
    EXPECT_TRUE(row.azimuth > -180.0 && row.azimuth <= 180.0) << line;
    rows.push_back(row);
  }
  return rows;
}

TEST(LocalizeCli, TheSignalGateKeepsSilenceFromEveryMethodUnlessTurnedOff) {
  // Digital silence: no row from a baseline or a network, even at threshold 0 (where
  // every local maximum of the scores would be a row), and the count on stderr; with the
  // gate turned off, the network lists the local maxima it makes of silence.
  testing::TempDir dir;
  const std::vector<float> zeros(4 * 48000, 0.0f);
  io::write_wav16(dir / "silence.wav", zeros, 4, 48000);
  for (const std::string method : {"srp-phat", "tsnn"}) {
    const CliRun run =
        run_cli("localize --method " + method + " " + (dir / "silence.wav").string(), dir);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_TRUE(parse_rows(run.out).empty()) << method;
    EXPECT_THAT(run.err, HasSubstr("the signal gate kept 10 quiet frames and 0 with a dead"));
  }
  const CliRun open = run_cli(
      "localize --method srp-phat --min-level-dbfs -200 " + (dir / "silence.wav").string(), dir);
  ASSERT_EQ(open.exit_code, 0) << open.err;
  EXPECT_FALSE(parse_rows(open.out).empty());
  EXPECT_NE(run_cli("localize --min-level-dbfs 3 " + (dir / "silence.wav").string(), dir).exit_code,
            0);
}

TEST(LocalizeCli, MvdrFindsTheReferenceSpeaker) {
  // CI time: over a minute under qemu. What is platform-dependent here (the baseline's
  // arithmetic) runs emulated in AllFive/Baseline.* and NoAllocation.*; this end-to-end
  // accuracy run is the host's (and ASan's).
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "too slow emulated (CI time)";
  testing::TempDir dir;
  const CliRun run = run_cli(
      "localize --method mvdr-snr " + testing::test_data("ref_one_speaker.wav").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("mvdr-snr: 34 frames of 1 file(s)"));
  const std::vector<Row> rows = parse_rows(run.out);
  // gt_sources.csv: the speaker is at 38.668 deg from 0.43 s, i.e. in frames 3..33.
  // Best predictions come first within a frame: the median error of the best one.
  std::vector<double> errors;
  std::size_t last_frame = 1000;
  for (const Row& row : rows) {
    EXPECT_EQ(row.clip, "ref_one_speaker");
    if (row.frame != last_frame && row.frame >= 3) {
      errors.push_back(angular_distance_deg(row.azimuth, 38.668));
    }
    last_frame = row.frame;
  }
  ASSERT_GE(errors.size(), 25u);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LE(errors[errors.size() / 2], 5.0);
  // Never more than 10 predictions per frame with the default threshold 0.
  for (std::size_t f = 0; f < 34; ++f) {
    EXPECT_LE(std::count_if(rows.begin(), rows.end(), [&](const Row& r) { return r.frame == f; }),
              10);
  }
  // A high threshold keeps fewer.
  const CliRun strict = run_cli("localize --method mvdr-snr --threshold 0.3 " +
                                    testing::test_data("ref_one_speaker.wav").string(),
                                dir);
  ASSERT_EQ(strict.exit_code, 0);
  const std::vector<Row> kept = parse_rows(strict.out);
  EXPECT_LT(kept.size(), rows.size());
  for (const Row& row : kept) EXPECT_GT(row.score, 0.3);
}

TEST(LocalizeCli, TrackGivesTheSpeakerOneIdentityPerFileAndEvalReadsIt) {
  testing::TempDir dir;
  // The same recording under two names: the tracks restart with each file, so the two
  // files' rows must be the same but for the clip name.
  std::filesystem::copy_file(testing::test_data("ref_one_speaker.wav"), dir / "again.wav");
  const CliRun run = run_cli("localize --method tsnn --threshold 0.5 --track --out " +
                                 (dir / "tracks.csv").string() + " " +
                                 testing::test_data("ref_one_speaker.wav").string() + " " +
                                 (dir / "again.wav").string(),
                             dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::istringstream in(testing::slurp(dir / "tracks.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "clip,frame,azimuth_deg,score,track_id");
  std::vector<std::string> first, second;
  std::vector<double> errors;
  while (std::getline(in, line)) {
    const std::string clip = line.substr(0, line.find(','));
    const std::string rest = line.substr(line.find(','));
    (clip == "ref_one_speaker" ? first : second).push_back(rest);
    ASSERT_TRUE(clip == "ref_one_speaker" || clip == "again") << line;
    std::istringstream fields(rest.substr(1));
    std::string frame, azimuth, score, id;
    std::getline(fields, frame, ',');
    std::getline(fields, azimuth, ',');
    std::getline(fields, score, ',');
    std::getline(fields, id, ',');
    // gt_sources.csv: one speaker at 38.668 deg from frame 3; it is track 1 in both files.
    EXPECT_EQ(id, "1") << line;
    EXPECT_GE(std::stoul(frame), 3u + 1u) << "confirmed on its second frame at the earliest";
    errors.push_back(angular_distance_deg(std::stod(azimuth), 38.668));
  }
  ASSERT_GE(first.size(), 20u);
  EXPECT_EQ(first, second);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LE(errors[errors.size() / 2], 3.0);

  // earshot eval takes the fifth column (and checks it).
  std::filesystem::copy_file(testing::test_data("gt_frames.csv"), dir / "gt.csv");
  const CliRun eval =
      run_cli("eval --gt " + (dir / "gt.csv").string() + " " + (dir / "tracks.csv").string(), dir);
  EXPECT_EQ(eval.exit_code, 1) << "'again' is no clip of the ground truth";
  EXPECT_THAT(eval.err, HasSubstr("clip 'again' is not in the ground truth"));
  testing::write_text(dir / "one.csv",
                      "clip,frame,azimuth_deg,score,track_id\n"
                      "ref_one_speaker,5,39.8,0.99,1\n");
  const CliRun one =
      run_cli("eval --gt " + (dir / "gt.csv").string() + " " + (dir / "one.csv").string(), dir);
  EXPECT_EQ(one.exit_code, 0) << one.err;
  testing::write_text(dir / "bad.csv",
                      "clip,frame,azimuth_deg,score,track_id\n"
                      "ref_one_speaker,5,39.8,0.99,x\n");
  const CliRun bad =
      run_cli("eval --gt " + (dir / "gt.csv").string() + " " + (dir / "bad.csv").string(), dir);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("bad.csv':2: track_id 'x', expected a non-negative integer"));
}

// With --track and no --threshold, the tracks start from the peaks above the model's own
// threshold (earshotd's default); without one in the model, above 0.5.
TEST(LocalizeCli, TrackUsesTheModelsThresholdUnlessGivenOne) {
  testing::TempDir dir;
  const std::string shipped = testing::source_tree("models/tsnn-gccfb.eshm").string();
  const std::string clip = testing::test_data("ref_two_speakers.wav").string();
  CliRun run = run_cli("model " + shipped + " --set-threshold 0.9 --chosen-on test --out " +
                           (dir / "high.eshm").string(),
                       dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("high.eshm: detection threshold 0.9 (chosen on test)"));
  run = run_cli("model " + (dir / "high.eshm").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("detection threshold: 0.9 (chosen on test)"));
  const CliRun own = run_cli(
      "localize --method tsnn --track --model " + (dir / "high.eshm").string() + " " + clip, dir);
  // A threshold set without --average-frames was chosen for single frames: high.eshm
  // averages none, whatever the shipped model it came from does.
  const CliRun given = run_cli(
      "localize --method tsnn --track --threshold 0.9 --average-frames 1 "
      "--model " +
          shipped + " " + clip,
      dir);
  const CliRun half = run_cli(
      "localize --method tsnn --track --threshold 0.5 --average-frames 1 "
      "--model " +
          shipped + " " + clip,
      dir);
  ASSERT_EQ(own.exit_code, 0) << own.err;
  EXPECT_EQ(own.out, given.out);
  EXPECT_NE(own.out, half.out);
  // --set-threshold needs the split it was chosen on and where to write.
  run =
      run_cli("model " + shipped + " --set-threshold 0.4 --out " + (dir / "x.eshm").string(), dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_THAT(run.err, HasSubstr("needs --chosen-on"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.eshm"));
  run = run_cli("model " + shipped + " --set-threshold 1.5 --chosen-on v --out x.eshm", dir);
  EXPECT_NE(run.exit_code, 0);
  // A model that fails its --golden check is not written.
  run = run_cli(
      "model " + shipped + " --golden " + testing::test_data("models/tsnn-gccfb-golden").string() +
          " --tolerance 0 --set-threshold 0.4 --chosen-on v --out " + (dir / "y.eshm").string(),
      dir);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_THAT(run.err, HasSubstr("differs from PyTorch's by more than 0"));
  EXPECT_FALSE(std::filesystem::exists(dir / "y.eshm"));
}

// A model whose threshold was chosen for averaged maps (`model --set-threshold
// --average-frames`) is averaged so by default; --average-frames still decides.
TEST(LocalizeCli, TheModelsAverageFramesAreTheDefault) {
  testing::TempDir dir;
  const std::string shipped = testing::source_tree("models/mlp-gcc.eshm").string();
  const std::string model = (dir / "mlp-k4.eshm").string();
  const std::string clip = testing::test_data("ref_two_speakers.wav").string();
  CliRun run = run_cli("model " + shipped + " --set-threshold 0.35 --chosen-on test " +
                           "--average-frames 4 --out " + model,
                       dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("mlp-k4.eshm: detection threshold 0.35 (chosen on test, for "
                                 "maps averaged over 4 frames)"));
  run = run_cli("model " + model, dir);
  EXPECT_THAT(run.out, HasSubstr("detection threshold: 0.35 (chosen on test, for maps averaged "
                                 "over 4 frames)"));
  const auto localize = [&](const std::string& arguments) {
    const CliRun r = run_cli("localize --method mlp " + arguments + " " + clip, dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  };
  const std::string by_model = localize("--model " + model);
  EXPECT_EQ(by_model, localize("--model " + shipped + " --average-frames 4"));
  EXPECT_NE(by_model, localize("--model " + model + " --average-frames 1"));
  EXPECT_EQ(localize("--model " + model + " --average-frames 1"),
            localize("--model " + shipped + " --average-frames 1"));
  // Tracks too (the model's threshold and its frames, as earshotd).
  EXPECT_EQ(localize("--track --model " + model),
            localize("--track --threshold 0.35 --average-frames 4 --model " + shipped));
  run = run_cli("model " + shipped + " --set-threshold 0.35 --chosen-on test --average-frames 17 " +
                    "--out " + (dir / "x.eshm").string(),
                dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_THAT(run.err, HasSubstr("17 average frames: a whole number from 1 to 16"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.eshm"));
  // Frames belong to a threshold: without one they are refused, not dropped.
  run = run_cli("model " + shipped + " --average-frames 3 --out " + (dir / "x.eshm").string(), dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_THAT(run.err, HasSubstr("--average-frames requires --set-threshold"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.eshm"));
}

// --joints turns every peak into the robot's base frame by the head's pose at the frame's
// middle: a level head held at yaw 30 deg adds 30 deg to every azimuth (the pitched case is
// tests/core/head_pose_test.cpp's, on every target).
TEST(LocalizeCli, JointsTurnThePeaksIntoTheBaseFrame) {
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "too slow emulated (CI time)";
  testing::TempDir dir;
  const std::string clip = testing::test_data("ref_one_speaker.wav").string();
  std::filesystem::create_directories(dir / "joints");
  std::string held = "time_s,HeadYaw,HeadPitch\n";
  for (int k = 0; k <= 400; ++k) held += std::to_string(k * 0.01) + ",0.523598776,0\n";
  testing::write_text(dir / "joints" / "ref_one_speaker.csv", held);
  const CliRun head = run_cli("localize --method srp-phat " + clip, dir);
  const CliRun base =
      run_cli("localize --method srp-phat --joints " + (dir / "joints").string() + " " + clip, dir);
  ASSERT_EQ(head.exit_code, 0) << head.err;
  ASSERT_EQ(base.exit_code, 0) << base.err;
  const std::vector<Row> in_head = parse_rows(head.out), in_base = parse_rows(base.out);
  ASSERT_EQ(in_head.size(), in_base.size());
  ASSERT_GT(in_head.size(), 30u);
  for (std::size_t k = 0; k < in_head.size(); ++k) {
    EXPECT_EQ(in_head[k].frame, in_base[k].frame);
    EXPECT_EQ(in_head[k].score, in_base[k].score);
    EXPECT_NEAR(angular_distance_deg(in_head[k].azimuth + 30.0, in_base[k].azimuth), 0.0, 0.051);
  }
  // Joints that end before the clip does, or no joint file for a clip: refused, named.
  testing::write_text(dir / "joints" / "ref_one_speaker.csv",
                      "time_s,HeadYaw,HeadPitch\n0,0,0\n0.5,0,0\n");
  const CliRun short_joints =
      run_cli("localize --joints " + (dir / "joints").string() + " " + clip, dir);
  EXPECT_EQ(short_joints.exit_code, 1);
  EXPECT_THAT(short_joints.err, HasSubstr("ref_one_speaker.csv': no joint state within 0.5 s of "
                                          "frame"));
  std::filesystem::remove(dir / "joints" / "ref_one_speaker.csv");
  const CliRun missing =
      run_cli("localize --joints " + (dir / "joints").string() + " " + clip, dir);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("ref_one_speaker.csv': no such file"));
  testing::write_text(dir / "joints" / "ref_one_speaker.csv",
                      "time_s,HeadYaw,HeadPitch\n0,0,0\n0,0.1,0\n");
  const CliRun backwards =
      run_cli("localize --joints " + (dir / "joints").string() + " " + clip, dir);
  EXPECT_EQ(backwards.exit_code, 1);
  EXPECT_THAT(backwards.err, HasSubstr(":3: time_s 0 does not follow the previous row's"));
}

std::vector<Row> rows_of(const std::vector<Row>& rows, const std::string& clip, std::size_t frame) {
  std::vector<Row> found;
  for (const Row& row : rows)
    if (row.clip == clip && row.frame == frame) found.push_back(row);
  return found;
}

bool same_rows(const std::vector<Row>& a, const std::vector<Row>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].frame != b[k].frame || a[k].azimuth != b[k].azimuth || a[k].score != b[k].score)
      return false;
  }
  return true;
}

// --average-frames K decodes each frame's map averaged with the K - 1 before it
// (tests/core/likelihood_average_test.cpp has the arithmetic); here, that the average
// starts again with each file and after the frames the signal gate closed on.
TEST(LocalizeCli, AveragedFramesStartAgainAtEachFileAndAfterAGatedFrame) {
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "too slow emulated (CI time)";
  testing::TempDir dir;
  const std::filesystem::path clip = testing::test_data("ref_one_speaker.wav");
  std::filesystem::copy_file(clip, dir / "first.wav");
  std::filesystem::copy_file(clip, dir / "second.wav");
  const std::string both = (dir / "first.wav").string() + " " + (dir / "second.wav").string();
  const CliRun plain = run_cli("localize --method srp-phat " + both, dir);
  const CliRun one = run_cli("localize --method srp-phat --average-frames 1 " + both, dir);
  const CliRun three = run_cli("localize --method srp-phat --average-frames 3 " + both, dir);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(three.exit_code, 0) << three.err;
  EXPECT_EQ(one.out, plain.out);  // 1: no average
  const std::vector<Row> raw = parse_rows(plain.out), averaged = parse_rows(three.out);
  EXPECT_FALSE(same_rows(raw, averaged));
  // Each file from its own first frame: the second file's rows are the first's, and
  // frame 0 is its own map.
  std::vector<Row> first, second;
  for (const Row& row : averaged) (row.clip == "first" ? first : second).push_back(row);
  ASSERT_GT(first.size(), 30u);
  EXPECT_TRUE(same_rows(first, second));
  EXPECT_TRUE(same_rows(rows_of(averaged, "first", 0), rows_of(raw, "first", 0)));
  EXPECT_FALSE(rows_of(raw, "first", 0).empty());

  // The clip, three hops of digital silence (a window and a hop: one frame all silent),
  // the clip again: the first frame after the gated one is its own map again.
  const io::AudioClip audio = io::read_audio_file(clip, {});
  const std::size_t hop = 4096, window = 8192, silent = 3 * hop;
  std::vector<float> spliced = audio.interleaved;
  spliced.resize(spliced.size() + silent * 4, 0.0f);
  spliced.insert(spliced.end(), audio.interleaved.begin(), audio.interleaved.end());
  io::write_wav16(dir / "spliced.wav", spliced, 4, 48000);
  const std::string spliced_path = (dir / "spliced.wav").string();
  const CliRun spliced_raw = run_cli("localize --method srp-phat " + spliced_path, dir);
  const CliRun spliced_averaged =
      run_cli("localize --method srp-phat --average-frames 3 " + spliced_path, dir);
  ASSERT_EQ(spliced_raw.exit_code, 0) << spliced_raw.err;
  ASSERT_EQ(spliced_averaged.exit_code, 0) << spliced_averaged.err;
  EXPECT_THAT(spliced_averaged.err, HasSubstr("the signal gate kept 1 quiet frames"));
  const std::vector<Row> r = parse_rows(spliced_raw.out), a = parse_rows(spliced_averaged.out);
  // The gated frame lies wholly in the silence, the next one ends past it.
  const std::size_t gated = (audio.frames + hop - 1) / hop;
  ASSERT_LE(gated * hop + window, audio.frames + silent);
  ASSERT_GT((gated + 1) * hop + window, audio.frames + silent);
  EXPECT_TRUE(rows_of(r, "spliced", gated).empty());
  EXPECT_FALSE(rows_of(r, "spliced", gated + 1).empty());
  EXPECT_TRUE(same_rows(rows_of(a, "spliced", gated + 1), rows_of(r, "spliced", gated + 1)));
  // Before the silence, the frame that ends in it is still averaged with the clip's.
  EXPECT_FALSE(same_rows(rows_of(a, "spliced", gated - 1), rows_of(r, "spliced", gated - 1)));

  for (const std::string bad : {"0", "17", "two"}) {
    const CliRun refused =
        run_cli("localize --method srp-phat --average-frames " + bad + " " + spliced_path, dir);
    EXPECT_NE(refused.exit_code, 0) << bad;
    EXPECT_THAT(refused.err, HasSubstr("--average-frames")) << bad;
  }
}

TEST(LocalizeCli, BadInputsFailCleanly) {
  testing::TempDir dir;
  const std::string clip = testing::test_data("ref_one_speaker.wav").string();
  std::ofstream{dir / "empty.wav"};
  // Noise recordings with no noise model in them: digital silence (GEVD-MUSIC became
  // SEVD-MUSIC on it without a word) and a dead microphone.
  io::write_wav16(dir / "silent.wav", std::vector<float>(4 * 48000, 0.0f), 4, 48000);
  io::AudioRequirements pepper;
  pepper.channels = 4;
  io::AudioClip dead = io::read_audio_file(testing::test_data("ref_noise_only.wav"), pepper);
  for (std::size_t k = 1; k < dead.interleaved.size(); k += 4) dead.interleaved[k] = 0.0f;
  io::write_wav16(dir / "dead1.wav", dead.interleaved, 4, 48000);
  struct Case {
    std::string arguments;
    std::string message;
  };
  const std::vector<Case> cases = {
      {(dir / "empty.wav").string(), "empty.wav': cannot read as audio"},
      {"--method gevd-music " + clip, "gevd-music needs a noise-only recording"},
      {"--method beamformit " + clip, "beamformit"},
      {"--method srp-phat " + (dir / "missing.wav").string(), "no such file"},
      {"--method srp-phat " + clip + " " + clip, "clip name 'ref_one_speaker' given twice"},
      {"--method gevd-music --noise " + (dir / "none.wav").string() + " " + clip, "no such file"},
      {"--threshold 2 " + clip, "threshold"},
      {"--method gevd-music --noise " + (dir / "silent.wav").string() + " " + clip,
       "silent.wav': a noise recording at -inf dBFS (below -85.0 dBFS): digital silence"},
      {"--method gevd-music --noise " + (dir / "dead1.wav").string() + " " + clip,
       "dead1.wav': channel 1 of the noise recording is dead (40 dB or more below"},
  };
  for (const Case& c : cases) {
    const CliRun run = run_cli("localize " + c.arguments, dir);
    EXPECT_NE(run.exit_code, 0) << c.arguments;
    EXPECT_THAT(run.err, HasSubstr(c.message)) << c.arguments;
    EXPECT_EQ(run.out, "") << c.arguments;
  }
}

TEST(LocalizeCli, GevdWithANoiseRecording) {
  // CI time: over a minute under qemu. What is platform-dependent here (the baseline's
  // arithmetic) runs emulated in AllFive/Baseline.* and NoAllocation.*; this end-to-end
  // accuracy run is the host's (and ASan's).
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "too slow emulated (CI time)";
  testing::TempDir dir;
  const CliRun run = run_cli("localize --method gevd-music --noise " +
                                 testing::test_data("ref_noise_only.wav").string() + " " +
                                 testing::test_data("ref_two_speakers.wav").string(),
                             dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_GT(parse_rows(run.out).size(), 34u);
}

using testing::write_text;

// The hand-made frames of tests/core/evaluation_test.cpp.
void write_hand_made(const testing::TempDir& dir) {
  write_text(dir / "gt.csv", testing::kHandMadeTruthCsv);
  write_text(dir / "method_one.csv", testing::kHandMadePredictionsCsv);
  write_text(dir / "perfect.csv",
             "clip,frame,azimuth_deg,score\na,0,10,0.9\nb,0,-170,0.9\nb,0,50,0.8\nc,0,30,0.7\n"
             "e,0,0,0.9\ne,0,90,0.9\n");
}

// Output that cannot be written is an error naming the output, never a short CSV with
// exit 0: stdout on a full disk; --out is written whole or not at all, so a file-size
// limit that stops it half-way leaves no file (neither the CSV nor its temporary).
TEST(LocalizeCli, OutputThatCannotBeWrittenFailsAndLeavesNoPartialFile) {
  testing::TempDir dir;
  const std::string clip = testing::test_data("ref_one_speaker.wav").string();
  const CliRun full = testing::run_program_with_stdout(
      EARSHOT_CLI, "localize --method tsnn " + clip, dir, ">/dev/full");
  EXPECT_EQ(full.exit_code, 1);
  EXPECT_THAT(
      full.err,
      HasSubstr("error: standard output: No space left on device; the output is incomplete"));

  const CliRun to_stdout = run_cli("localize --method tsnn " + clip, dir);
  ASSERT_EQ(to_stdout.exit_code, 0) << to_stdout.err;
  const auto csv = dir / "rows.csv";
  const CliRun to_file = run_cli("localize --method tsnn --out " + csv.string() + " " + clip, dir);
  ASSERT_EQ(to_file.exit_code, 0) << to_file.err;
  EXPECT_TRUE(to_file.out.empty());
  EXPECT_EQ(testing::slurp(csv), to_stdout.out);
  ASSERT_GT(to_stdout.out.size(), 8192u);  // more than the limit below

  // 8 blocks at most per file (4 KiB in dash, 8 in bash); SIGXFSZ ignored, so the write fails with
  // EFBIG instead.
  const auto limited = dir / "limited.csv";
  const std::string command = "ulimit -f 8; trap '' XFSZ; exec " + std::string(EARSHOT_EMULATOR) +
                              " " + EARSHOT_CLI + " localize --method tsnn --out " +
                              limited.string() + " " + clip + " 2>" + (dir / "err").string();
  const int status = std::system(("sh -c \"" + command + "\"").c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
  EXPECT_THAT(testing::slurp(dir / "err"),
              HasSubstr("'" + limited.string() + "': File too large; the output is incomplete"));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find("limited"), std::string::npos) << entry.path();
  }
}

TEST(EvalCli, PrintsTheHandComputedTableAndPlots) {
  testing::TempDir dir;
  write_hand_made(dir);
  const auto plot = dir / "pr.svg";
  const CliRun run =
      run_cli("eval --gt " + (dir / "gt.csv").string() + " " + (dir / "method_one.csv").string() +
                  " " + (dir / "perfect.csv").string() + " --plot " + plot.string(),
              dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // method_one: overall MAE 470/6 = 78.33, ACC 2/6; N=1 135.00 0.000; N=2 50.00 0.500;
  // AP 37/180 = 0.206, best F1 0.500 at precision 0.5, recall 0.5, threshold 0.6.
  EXPECT_THAT(run.out, HasSubstr("method_one          78.33 0.333   135.00 0.000    50.00 0.500"));
  EXPECT_THAT(run.out,
              HasSubstr("method_one         0.206   0.500      0.500      0.500     0.6000"));
  EXPECT_THAT(run.out, HasSubstr("perfect              0.00 1.000     0.00 1.000     0.00 1.000"));
  EXPECT_THAT(run.out, HasSubstr("perfect            1.000   1.000      1.000      1.000"));
  EXPECT_THAT(run.out, HasSubstr("5 clips, 5 frames (N=0: 1, N=1: 2, N>=2: 2), 6 sources"));
  // The one source-free frame (d): method_one reports 0.99 there, above 0.5 and above its
  // best-F1 threshold 0.6; perfect reports nothing.
  EXPECT_THAT(run.out, HasSubstr("method_one             1.0000       1.0000"));
  EXPECT_THAT(run.out, HasSubstr("perfect                0.0000       0.0000"));
  EXPECT_THAT(run.out, HasSubstr("(frames; xi = 0.5)"));
  const CliRun strict = run_cli("eval --threshold 0.995 --gt " + (dir / "gt.csv").string() + " " +
                                    (dir / "method_one.csv").string(),
                                dir);
  ASSERT_EQ(strict.exit_code, 0) << strict.err;
  EXPECT_THAT(strict.out, HasSubstr("method_one             0.0000       1.0000"));
  const std::string svg = testing::slurp(plot);
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 10, true);
  EXPECT_THAT(svg, HasSubstr("method_one"));
  EXPECT_THAT(svg, HasSubstr("AP 0.206"));
}

// A CSV with its rows (not its header) in the opposite order.
std::string rows_reversed(const std::string& csv) {
  std::istringstream rows(csv);
  std::string header, line;
  std::getline(rows, header);
  std::vector<std::string> lines;
  while (std::getline(rows, line)) lines.push_back(line);
  std::string reversed = header + "\n";
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) reversed += *it + "\n";
  return reversed;
}

// Predictions listed in another order than the truth's (localize given the files in
// another order) cannot be streamed: eval says so, reads them whole, and scores the same.
TEST(EvalCli, PredictionsInAnotherOrderAreReadWholeAndScoreTheSame) {
  testing::TempDir dir;
  write_hand_made(dir);
  std::filesystem::create_directories(dir / "reversed");
  write_text(dir / "reversed" / "method_one.csv", rows_reversed(testing::kHandMadePredictionsCsv));
  const std::string gt = " --gt " + (dir / "gt.csv").string();
  const CliRun in_order = run_cli("eval" + gt + " " + (dir / "method_one.csv").string(), dir);
  const CliRun other =
      run_cli("eval" + gt + " " + (dir / "reversed" / "method_one.csv").string(), dir);
  ASSERT_EQ(in_order.exit_code, 0) << in_order.err;
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_EQ(other.out, in_order.out);
  EXPECT_EQ(in_order.err, "");
  EXPECT_THAT(other.err, HasSubstr("not in one order"));
  EXPECT_THAT(other.err, HasSubstr("they were read whole"));
}

// One long clip of truth and ten predictions a frame, written in the truth's order: the
// source's own azimuth scoring 0.999, nine others below.
void write_long_set(const testing::TempDir& dir, const std::string& name, std::size_t frames) {
  std::ofstream truth(dir / (name + "-gt.csv"));
  std::ofstream predictions(dir / (name + ".csv"));
  truth << "clip,frame,n_sources,azimuths_deg\n";
  predictions << "clip,frame,azimuth_deg,score\n";
  for (std::size_t f = 0; f < frames; ++f) {
    const int source = static_cast<int>((f * 37) % 360) - 179;
    truth << "long," << f << ",1," << source << "\n";
    predictions << "long," << f << "," << source << ",0.999\n";
    for (std::size_t k = 1; k < 10; ++k) {
      const int azimuth = static_cast<int>((f * 7 + k * 36) % 360) - 179;
      predictions << "long," << f << "," << azimuth << ",0." << (f * 13 + k * 101) % 990 << "\n";
    }
  }
  ASSERT_TRUE(truth.flush() && predictions.flush());
}

// Streamed: 1,000 frames and 100,000 (a million predictions, 18 MB of CSV; read whole,
// their outcomes and curve alone took 100 MB) take about the same memory: the sort of the
// outcomes holds 4 MiB and spills the rest. Host only, without sanitizers: under qemu the
// emulator's memory is measured, under ASan its quarantine of freed blocks (a million rows
// parsed: 490 MB).
TEST(EvalCli, MemoryDoesNotGrowWithTheFiles) {
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "qemu's memory, not ours";
  testing::TempDir dir;
  write_long_set(dir, "short", 1000);
  write_long_set(dir, "long", 100000);
  const auto eval = [&dir](const std::string& name) {
    return "eval --gt " + (dir / (name + "-gt.csv")).string() + " " +
           (dir / (name + ".csv")).string() + " --plot " + (dir / (name + ".svg")).string();
  };
#ifndef EARSHOT_SANITIZED  // under ASan only the figures below: they go through the spills
  const long short_kb = testing::peak_rss_kb(EARSHOT_CLI, eval("short"));
  const long long_kb = testing::peak_rss_kb(EARSHOT_CLI, eval("long"));
  EXPECT_LT(long_kb, short_kb + 8 * 1024)
      << short_kb << " kB for 1,000 frames, " << long_kb << " kB for 100,000";
#endif
  // Every frame and prediction counted: the best peak is always the source (MAE 0, ACC 1),
  // and at the threshold 0.999 precision and recall are 1.
  const CliRun run = run_cli(eval("long"), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("1 clips, 100000 frames (N=0: 0, N=1: 100000, N>=2: 0)"));
  EXPECT_THAT(run.out, HasSubstr("long                 0.00 1.000     0.00 1.000        -     -"));
  EXPECT_THAT(
      run.out,
      HasSubstr("long               1.000   1.000      1.000      1.000     0.9990      1000000"));
}

TEST(EvalCli, TracksGiveTheHandCountedMotaIdf1AndAPlot) {
  // Clip b (as tests/core/track_evaluation_test.cpp): speaker 5 at 179 deg for 10 frames;
  // track 4 at -179 (2 deg across the seam) in frames 0-3 and 6-9, a false track 9 at
  // 90 deg in frames 0-2. FN 2, FP 3, IDSW 0: MOTA 1 - 5/10; MOTP 2; IDTP 8 of 10 true and
  // 11 predicted: IDF1 16/21, IDP 8/11, IDR 0.8; one fragmentation, one false track.
  testing::TempDir dir;
  std::string gt = "clip,frame,n_sources,azimuths_deg,speaker_ids\n";
  std::string tracks = "clip,frame,azimuth_deg,score,track_id\n";
  for (int f = 0; f < 10; ++f) {
    gt += "b," + std::to_string(f) + ",1,179,5\n";
    if (f < 4 || f > 5) tracks += "b," + std::to_string(f) + ",-179,0.9,4\n";
    if (f < 3) tracks += "b," + std::to_string(f) + ",90,0.8,9\n";
  }
  write_text(dir / "gt.csv", gt);
  write_text(dir / "tracked.csv", tracks);
  const auto plot = dir / "tracks.svg";
  const CliRun run = run_cli("eval --tracks --gt " + (dir / "gt.csv").string() + " " +
                                 (dir / "tracked.csv").string() + " --track-plot " + plot.string(),
                             dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("tracked            0.500    2.00  0.762  0.727  0.800      0"
                                 "      1       2       1     0 of 1"));
  EXPECT_THAT(run.out, HasSubstr("median identity switches per speaker and clip: 0"));
  EXPECT_THAT(run.out, HasSubstr("track plot (clip b): " + plot.string()));
  const std::string svg = testing::slurp(plot);
  EXPECT_THAT(svg, HasSubstr("Tracks of clip b"));
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 30, true);  // 10 + 11 points at least
  // The same rows backwards cannot be streamed: read whole, they give the same figures
  // and the same plot.
  std::filesystem::create_directories(dir / "reversed");
  write_text(dir / "reversed" / "tracked.csv", rows_reversed(tracks));
  const auto reversed_plot = dir / "reversed" / "tracks.svg";
  const CliRun whole = run_cli("eval --tracks --gt " + (dir / "gt.csv").string() + " " +
                                   (dir / "reversed" / "tracked.csv").string() + " --track-plot " +
                                   reversed_plot.string(),
                               dir);
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_THAT(whole.err, HasSubstr("they were read whole for the track metrics"));
  EXPECT_THAT(whole.out, HasSubstr("tracked            0.500    2.00  0.762  0.727  0.800      0"
                                   "      1       2       1     0 of 1"));
  // The same marks, drawn in another order (a frame's tracks come in the file's order).
  const auto sorted_lines = [](const std::string& text) {
    std::istringstream in(text);
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(sorted_lines(testing::slurp(reversed_plot)), sorted_lines(svg));

  // Truth without speaker ids, predictions without track ids, a plot without --tracks.
  write_text(dir / "plain_gt.csv", "clip,frame,n_sources,azimuths_deg\nb,0,1,179\n");
  CliRun bad = run_cli("eval --tracks --gt " + (dir / "plain_gt.csv").string() + " " +
                           (dir / "tracked.csv").string(),
                       dir);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("plain_gt.csv': no speaker_ids column"));
  write_text(dir / "plain.csv", "clip,frame,azimuth_deg,score\nb,0,179,0.9\n");
  bad = run_cli(
      "eval --tracks --gt " + (dir / "gt.csv").string() + " " + (dir / "plain.csv").string(), dir);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("no track_id column"));
  bad = run_cli("eval --track-plot " + plot.string() + " --gt " + (dir / "gt.csv").string() + " " +
                    (dir / "tracked.csv").string(),
                dir);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("need --tracks"));
}

TEST(EvalCli, BadInputsFailCleanly) {
  testing::TempDir dir;
  write_hand_made(dir);
  write_text(dir / "empty.csv", "");
  write_text(dir / "columns.csv", "clip,frame,azimuth_deg,score\na,0,10\n");
  write_text(dir / "range.csv", "clip,frame,azimuth_deg,score\na,0,-200,0.5\n");
  write_text(dir / "unknown.csv", "clip,frame,azimuth_deg,score\nzz,0,10,0.5\n");
  const std::string gt = " --gt " + (dir / "gt.csv").string() + " ";
  struct Case {
    std::string arguments;
    std::string message;
  };
  const std::vector<Case> cases = {
      {gt + (dir / "empty.csv").string(), "empty.csv': empty file"},
      {gt + (dir / "columns.csv").string(), "columns.csv':2: 3 columns, expected 4"},
      {gt + (dir / "range.csv").string(), "range.csv':2: azimuth -200 out of range"},
      {gt + (dir / "unknown.csv").string(), "unknown.csv':2: clip 'zz' is not in the ground truth"},
      {" --gt " + (dir / "empty.csv").string() + " " + (dir / "perfect.csv").string(),
       "empty.csv': empty file"},
      {gt + (dir / "perfect.csv").string() + " --plot " + (dir / "pr.png").string(), ".svg"},
      {gt + (dir / "perfect.csv").string() + " --threshold nan", "--threshold"},
      {gt + (dir / "perfect.csv").string() + " --threshold 1.5", "--threshold"},
      {gt + (dir / "perfect.csv").string() + " --ea nan", "--ea"},
  };
  for (const Case& c : cases) {
    const CliRun run = run_cli("eval" + c.arguments, dir);
    EXPECT_NE(run.exit_code, 0) << c.arguments;
    EXPECT_THAT(run.err, HasSubstr(c.message)) << c.arguments;
    EXPECT_EQ(run.out, "") << c.arguments;
  }
}

}  // namespace
}  // namespace earshot
