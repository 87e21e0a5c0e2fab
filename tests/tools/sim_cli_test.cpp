// `earshot sim` end to end on a tiny spec: the same seed gives the same bytes (on one
// thread or two), another seed differs, the ground truth is consistent, and bad specs
// are refused naming the key.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using ::testing::HasSubstr;

std::string tiny_spec(
    int seed, const std::string& extra_sources = "",
    const std::string& room = "size_min = [3.5, 3.5, 2.6]\nsize_max = [4.5, 4.0, 3.0]\n") {
  return "[dataset]\nname = \"tiny\"\nseed = " + std::to_string(seed) +
         "\nclips = 3\nclip_seconds = [1.5, 2.0]\n"
         "[room]\n" +
         room +
         "rt60 = [0.15, 0.25]\n"
         "[array]\nheight = [1.1, 1.3]\nwall_margin = 0.6\n"
         "[sources]\ncount_weights = [0, 1, 2]\nspeech_dir = \"" +
         std::string(EARSHOT_SOURCE_DIR) +
         "/data/speech\"\nspeech_files = [\"librispeech_1553_140047-0000.flac\", "
         "\"vctk_p287_004.flac\"]\nsynthetic_fraction = 0.5\nvoices = [\"en-us\", \"fr\"]\n"
         "texts = [\"Hello robot, where am I?\", \"Bonjour tout le monde.\"]\n" +
         extra_sources + "[noise]\nsnr_db = [5.0, 15.0]\n";
}

// Generating data is a workstation job, and 70 times slower under qemu (a 3-clip set
// takes 150 s): the end-to-end runs are host-only; the simulator's computation is
// tested under emulation by the core suites (room acoustics, scene, voice activity).
#define SKIP_UNDER_EMULATION() \
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "host tool: too slow emulated"

std::string slurp_binary(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The index-th comma-separated field of a CSV row (none of ours is quoted).
std::string field(const std::string& row, std::size_t index) {
  std::istringstream in(row);
  std::string value;
  for (std::size_t k = 0; k <= index; ++k) std::getline(in, value, ',');
  return value;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(SimCli, SameSeedSameBytesOnAnyNumberOfThreadsAndAnotherSeedDiffers) {
  SKIP_UNDER_EMULATION();
  testing::TempDir dir;
  testing::write_text(dir / "a.toml", tiny_spec(5));
  testing::write_text(dir / "b.toml", tiny_spec(6));
  const auto one = testing::run_cli(
      "sim --spec " + (dir / "a.toml").string() + " --out " + (dir / "one").string() + " --jobs 1",
      dir);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_THAT(one.out, HasSubstr("tiny: 3 clips"));
  const auto two = testing::run_cli(
      "sim --spec " + (dir / "a.toml").string() + " --out " + (dir / "two").string() + " --jobs 2",
      dir);
  ASSERT_EQ(two.exit_code, 0) << two.err;
  // Far more threads than clips or cores (it used to abort): capped, said, same bytes.
  const auto many = testing::run_cli("sim --spec " + (dir / "a.toml").string() + " --out " +
                                         (dir / "many").string() + " --jobs 100000",
                                     dir);
  ASSERT_EQ(many.exit_code, 0) << many.err;
  EXPECT_THAT(many.err, HasSubstr("--jobs 100000 capped at "));
  EXPECT_EQ(slurp_binary(dir / "many" / "frames.csv"), slurp_binary(dir / "one" / "frames.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "many" / ".scratch"));
  const auto other = testing::run_cli(
      "sim --spec " + (dir / "b.toml").string() + " --out " + (dir / "other").string(), dir);
  ASSERT_EQ(other.exit_code, 0) << other.err;
  for (const std::string f : {"sources.csv", "frames.csv", "clips.csv", "audio/tiny_00000.wav",
                              "audio/tiny_00001.wav", "audio/tiny_00002.wav"}) {
    const std::string a = slurp_binary(dir / "one" / f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, slurp_binary(dir / "two" / f)) << f;
    EXPECT_NE(a, slurp_binary(dir / "other" / f)) << f;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "one" / ".scratch"));
  // --seed and --clips: spec a seeded 6 and cut to 2 clips is spec b's first two clips.
  const auto reseeded = testing::run_cli("sim --spec " + (dir / "a.toml").string() + " --out " +
                                             (dir / "reseeded").string() + " --seed 6 --clips 2",
                                         dir);
  ASSERT_EQ(reseeded.exit_code, 0) << reseeded.err;
  EXPECT_THAT(reseeded.out, HasSubstr("tiny: 2 clips"));
  EXPECT_THAT(reseeded.out, HasSubstr("seed 6,"));
  for (const std::string f : {"audio/tiny_00000.wav", "audio/tiny_00001.wav"}) {
    EXPECT_EQ(slurp_binary(dir / "reseeded" / f), slurp_binary(dir / "other" / f)) << f;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "reseeded" / "audio" / "tiny_00002.wav"));
  for (const std::string f : {"frames.csv", "clips.csv", "sources.csv"}) {
    const std::vector<std::string> cut = lines_of(slurp_binary(dir / "reseeded" / f));
    std::vector<std::string> expected;
    for (const std::string& line : lines_of(slurp_binary(dir / "other" / f))) {
      if (!line.starts_with("tiny_00002")) expected.push_back(line);
    }
    EXPECT_EQ(cut, expected) << f;
  }
  const auto no_clips = testing::run_cli("sim --spec " + (dir / "a.toml").string() + " --out " +
                                             (dir / "none").string() + " --clips 0",
                                         dir);
  EXPECT_NE(no_clips.exit_code, 0);
  EXPECT_THAT(no_clips.err, HasSubstr("--clips"));
  // An existing data set is not overwritten without --force.
  const auto again = testing::run_cli(
      "sim --spec " + (dir / "a.toml").string() + " --out " + (dir / "one").string(), dir);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_THAT(again.err, HasSubstr("already holds a data set"));
}

TEST(SimCli, GroundTruthAgreesWithTheSpecAndTheSources) {
  SKIP_UNDER_EMULATION();
  testing::TempDir dir;
  testing::write_text(dir / "a.toml", tiny_spec(11));
  const auto run = testing::run_cli(
      "sim --spec " + (dir / "a.toml").string() + " --out " + (dir / "set").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto sources = lines_of(testing::slurp(dir / "set" / "sources.csv"));
  ASSERT_GE(sources.size(), 4u);  // header + 1 or 2 sources in each of 3 clips
  EXPECT_EQ(sources[0],
            "clip,source_id,azimuth_deg,elevation_deg,distance_m,start_s,end_s,active_s,signal,"
            "speed,low_shelf_db,high_shelf_db");
  for (std::size_t k = 1; k < sources.size(); ++k) {
    std::istringstream row(sources[k]);
    std::string clip, id, az, el, dist;
    std::getline(row, clip, ',');
    std::getline(row, id, ',');
    std::getline(row, az, ',');
    std::getline(row, el, ',');
    std::getline(row, dist, ',');
    EXPECT_GT(std::stod(az), -180.0);
    EXPECT_LE(std::stod(az), 180.0);
    EXPECT_GE(std::stod(el), -39.0 - 1e-3);
    EXPECT_LE(std::stod(el), 56.0 + 1e-3);
    EXPECT_GE(std::stod(dist), 0.5 - 1e-3);
    EXPECT_LE(std::stod(dist), 2.0 + 1e-3);
  }
  // Every frame's sources are among its clip's sources: each (azimuth, speaker id) pair is
  // a row of sources.csv (same clip, that source_id, that azimuth).
  const auto frames = lines_of(testing::slurp(dir / "set" / "frames.csv"));
  EXPECT_EQ(frames[0], "clip,frame,n_sources,azimuths_deg,speaker_ids");
  std::size_t with_sources = 0;
  for (std::size_t k = 1; k < frames.size(); ++k) {
    std::istringstream row(frames[k]);
    std::string clip, frame, n, azimuths, ids;
    std::getline(row, clip, ',');
    std::getline(row, frame, ',');
    std::getline(row, n, ',');
    std::getline(row, azimuths, ',');
    std::getline(row, ids);
    if (std::stoi(n) > 0) ++with_sources;
    std::istringstream az_list(azimuths), id_list(ids);
    std::size_t listed = 0;
    for (std::string a, id; std::getline(az_list, a, ';');) {
      ASSERT_TRUE(std::getline(id_list, id, ';')) << "no id for azimuth " << a << ": " << frames[k];
      ++listed;
      const bool known = std::any_of(sources.begin() + 1, sources.end(), [&](const std::string& s) {
        std::istringstream fields(s);
        std::string c, i, az;
        std::getline(fields, c, ',');
        std::getline(fields, i, ',');
        std::getline(fields, az, ',');
        return c == clip && i == id && std::abs(std::stod(az) - std::stod(a)) < 0.06;
      });
      EXPECT_TRUE(known) << frames[k];
    }
    EXPECT_EQ(listed, static_cast<std::size_t>(std::stoi(n))) << frames[k];
  }
  EXPECT_GT(with_sources, 0u);
  const auto clips = lines_of(testing::slurp(dir / "set" / "clips.csv"));
  ASSERT_EQ(clips.size(), 4u);
  // --plan sizes the same data set without rendering it.
  const auto plan = testing::run_cli("sim --plan --spec " + (dir / "a.toml").string(), dir);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_THAT(plan.out, HasSubstr("tiny (plan): 3 clips"));
  EXPECT_THAT(plan.out, HasSubstr(", " + std::to_string(frames.size() - 1) + " frames"));
}

// One frames.csv row: its clip, frame and (speaker id -> azimuth).
struct TruthRow {
  std::string clip;
  int frame = 0;
  std::map<std::string, double> azimuth_of;
};
std::vector<TruthRow> truth_rows(const std::filesystem::path& file) {
  std::vector<TruthRow> rows;
  const auto lines = lines_of(testing::slurp(file));
  for (std::size_t k = 1; k < lines.size(); ++k) {
    std::istringstream row(lines[k]);
    TruthRow r;
    std::string frame, n, azimuths, ids;
    std::getline(row, r.clip, ',');
    std::getline(row, frame, ',');
    std::getline(row, n, ',');
    std::getline(row, azimuths, ',');
    std::getline(row, ids);
    r.frame = std::stoi(frame);
    std::istringstream az_list(azimuths), id_list(ids);
    for (std::string a, id; std::getline(az_list, a, ';') && std::getline(id_list, id, ';');) {
      r.azimuth_of[id] = std::stod(a);
      EXPECT_GT(r.azimuth_of[id], -180.0) << lines[k];  // (-180, 180], rounding included
      EXPECT_LE(r.azimuth_of[id], 180.0) << lines[k];
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

// Walking speakers and a turning head: the truth in the head's frame and the base's differ
// by the head's yaw of the joint states written beside each clip, at every frame's middle;
// walkers keep to the spec's speed.
TEST(SimCli, MotionWritesTheTruthInBothFramesAndTheJointStates) {
  SKIP_UNDER_EMULATION();
  testing::TempDir dir;
  testing::write_text(dir / "m.toml", tiny_spec(4) +
                                          "[motion]\nmoving_fraction = 1.0\nspeed = [1.0, 1.5]\n"
                                          "head_turn_fraction = 1.0\nhead_speed = [50.0, 60.0]\n"
                                          "update_s = 0.04\n");
  const auto run = testing::run_cli(
      "sim --spec " + (dir / "m.toml").string() + " --out " + (dir / "set").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto head = truth_rows(dir / "set" / "frames.csv");
  const auto base = truth_rows(dir / "set" / "frames_base.csv");
  ASSERT_EQ(head.size(), base.size());
  std::map<std::string, std::vector<std::pair<double, double>>> joints;  // clip -> (t, yaw deg)
  std::size_t compared = 0;
  double largest_turn_deg = 0;
  for (std::size_t k = 0; k < head.size(); ++k) {
    ASSERT_EQ(head[k].clip, base[k].clip);
    ASSERT_EQ(head[k].frame, base[k].frame);
    auto& samples = joints[head[k].clip];
    if (samples.empty()) {
      const auto lines = lines_of(testing::slurp(dir / "set" / "joints" / (head[k].clip + ".csv")));
      ASSERT_EQ(lines[0], "time_s,HeadYaw,HeadPitch");
      for (std::size_t j = 1; j < lines.size(); ++j) {
        const double t = std::stod(lines[j]);
        const double yaw_deg = std::stod(lines[j].substr(lines[j].find(',') + 1)) * 180 / M_PI;
        EXPECT_NEAR(t, 0.01 * static_cast<double>(j - 1), 1e-9);  // 100 Hz from 0
        if (!samples.empty()) {  // at most 60 deg/s, within +-60 deg
          EXPECT_LE(std::abs(yaw_deg - samples.back().second), 0.6 + 1e-3);
        }
        EXPECT_LE(std::abs(yaw_deg), 60.0 + 1e-3);
        samples.emplace_back(t, yaw_deg);
      }
    }
    // The frame's middle, and the yaw there between the 100 Hz samples.
    const double middle = (head[k].frame * 4096.0 + 4095.5) / 48000.0;
    const std::size_t j = static_cast<std::size_t>(middle * 100.0);
    ASSERT_LT(j + 1, samples.size());
    const double f = middle * 100.0 - static_cast<double>(j);
    const double yaw = samples[j].second * (1 - f) + samples[j + 1].second * f;
    largest_turn_deg = std::max(largest_turn_deg, std::abs(yaw - samples[0].second));
    ASSERT_EQ(head[k].azimuth_of.size(), base[k].azimuth_of.size());
    for (const auto& [id, azimuth] : head[k].azimuth_of) {
      ASSERT_TRUE(base[k].azimuth_of.count(id)) << head[k].clip << " frame " << head[k].frame;
      double d = std::fmod(base[k].azimuth_of.at(id) - azimuth - yaw + 540.0, 360.0) - 180.0;
      EXPECT_LE(std::abs(d), 0.11) << head[k].clip << " frame " << head[k].frame;
      ++compared;
    }
  }
  EXPECT_GT(compared, 20u);
  EXPECT_GT(largest_turn_deg, 10.0) << "the heads must turn";
  // Replaced (--force) by a still data set of fewer clips: nothing of the moving one stays.
  std::string still = tiny_spec(4);
  still.replace(still.find("clips = 3"), 9, "clips = 2");
  testing::write_text(dir / "still.toml", still);
  const std::string motion_text = testing::slurp(dir / "set" / "motion.csv");
  const auto replaced = testing::run_cli(
      "sim --force --spec " + (dir / "still.toml").string() + " --out " + (dir / "set").string(),
      dir);
  ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
  for (const char* gone : {"frames_base.csv", "motion.csv", "joints"}) {
    EXPECT_FALSE(std::filesystem::exists(dir / "set" / gone)) << gone;
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "set" / "audio"),
                          std::filesystem::directory_iterator()),
            2);
  const auto motion = lines_of(motion_text);
  ASSERT_GE(motion.size(), 2u) << "some speaker must walk";
  EXPECT_EQ(motion[0], "clip,source_id,speed_m_s,walk_s,heading_deg");
  for (std::size_t k = 1; k < motion.size(); ++k) {
    std::istringstream row(motion[k]);
    std::string clip, id, speed, walk;
    std::getline(row, clip, ',');
    std::getline(row, id, ',');
    std::getline(row, speed, ',');
    std::getline(row, walk, ',');
    EXPECT_GE(std::stod(speed), 1.0 - 1e-3);
    EXPECT_LE(std::stod(speed), 1.5 + 1e-3);
    EXPECT_GE(std::stod(walk), 1.0 - 1e-3);
  }
}

// Synthetic speakers from espeak-ng's voice variants and from flite, named in sources.csv,
// and the run's summary counts the distinct voices.
TEST(SimCli, SyntheticVoicesComeFromEspeakVariantsAndFlite) {
  SKIP_UNDER_EMULATION();
  testing::TempDir dir;
  std::string spec = tiny_spec(5,
                               "variants = [\"f3\", \"m2\"]\nflite_voices = [\"slt\", \"rms\"]\n"
                               "flite_fraction = 0.5\n");
  spec.replace(spec.find("synthetic_fraction = 0.5"), 24, "synthetic_fraction = 1.0");
  spec.replace(spec.find("count_weights = [0, 1, 2]"), 25, "count_weights = [0, 0, 1]");
  testing::write_text(dir / "voices.toml", spec);
  const auto run = testing::run_cli(
      "sim --spec " + (dir / "voices.toml").string() + " --out " + (dir / "set").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::set<std::string> engines;
  const auto sources = lines_of(testing::slurp(dir / "set" / "sources.csv"));
  ASSERT_EQ(sources.size(), 7u);  // the header and 3 clips of 2 speakers
  for (std::size_t k = 1; k < sources.size(); ++k) {
    const std::string signal = field(sources[k], 8);
    const bool espeak = signal.starts_with("espeak:en-us+f3:") ||
                        signal.starts_with("espeak:en-us+m2:") ||
                        signal.starts_with("espeak:fr+f3:") || signal.starts_with("espeak:fr+m2:");
    const bool flite = signal.starts_with("flite:slt:") || signal.starts_with("flite:rms:");
    EXPECT_TRUE(espeak || flite) << signal;
    engines.insert(signal.substr(0, signal.find(':')));
  }
  EXPECT_EQ(engines, (std::set<std::string>{"espeak", "flite"}));
  EXPECT_THAT(run.out, ::testing::ContainsRegex(
                           "distinct voices \\(0 recorded speakers, [1-6] synthetic\\)"));
}

// sources.speech_speed and speech_shelf_db: every speaker's speed and shelves are drawn in
// their ranges and written to sources.csv; a spec without them writes the identity.
TEST(SimCli, VoiceChangesAreDrawnInTheirRangesAndRecorded) {
  SKIP_UNDER_EMULATION();
  testing::TempDir dir;
  std::string spec = tiny_spec(6, "speech_speed = [0.9, 1.1]\nspeech_shelf_db = [-6.0, 6.0]\n");
  spec.replace(spec.find("clips = 3"), 9, "clips = 6");
  testing::write_text(dir / "varied.toml", spec);
  testing::write_text(dir / "plain.toml", tiny_spec(6));
  for (const char* name : {"varied", "plain"}) {
    const auto run =
        testing::run_cli("sim --spec " + (dir / (std::string(name) + ".toml")).string() +
                             " --out " + (dir / name).string(),
                         dir);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  const auto varied = lines_of(testing::slurp(dir / "varied" / "sources.csv"));
  ASSERT_GE(varied.size(), 7u);  // 6 clips of 1 or 2 speakers
  std::set<std::string> speeds;
  for (std::size_t k = 1; k < varied.size(); ++k) {
    const double speed = std::stod(field(varied[k], 9));
    EXPECT_GE(speed, 0.9);
    EXPECT_LE(speed, 1.1);
    for (std::size_t shelf : {10u, 11u}) {
      EXPECT_GE(std::stod(field(varied[k], shelf)), -6.0) << varied[k];
      EXPECT_LE(std::stod(field(varied[k], shelf)), 6.0) << varied[k];
    }
    speeds.insert(field(varied[k], 9));
  }
  EXPECT_EQ(speeds.size(), varied.size() - 1);  // drawn per speaker
  const auto plain = lines_of(testing::slurp(dir / "plain" / "sources.csv"));
  for (std::size_t k = 1; k < plain.size(); ++k) {
    EXPECT_TRUE(plain[k].ends_with(",1.0000,0.00,0.00")) << plain[k];
  }
}

// The shipped specs need nothing but the repository's data/ folder: copied alone into an
// empty folder (no ../shared beside it), every one of them plans.
TEST(SimCli, TheShippedSpecsPlanFromTheRepositoryAlone) {
  testing::TempDir dir;
  const std::filesystem::path data = std::filesystem::path(EARSHOT_SOURCE_DIR) / "data";
  std::filesystem::create_directories(dir / "clone" / "data");
  for (const char* folder : {"specs", "speech"}) {
    std::filesystem::copy(data / folder, dir / "clone" / "data" / folder,
                          std::filesystem::copy_options::recursive);
  }
  for (const char* split : {"train", "valid", "test", "train-mixed-noise", "valid-mixed-noise",
                            "train-varied-voices", "train-fan-mix"}) {
    const auto spec = dir / "clone" / "data" / "specs" / (std::string(split) + ".toml");
    const auto run = testing::run_cli("sim --plan --spec " + spec.string(), dir);
    EXPECT_EQ(run.exit_code, 0) << split << ": " << run.err;
    EXPECT_THAT(run.out, HasSubstr(std::string(split) + " (plan): ")) << run.err;
  }
}

TEST(SimCli, BadSpecsAreRefusedNamingTheKey) {
  testing::TempDir dir;
  struct Case {
    std::string spec;
    std::string message;
  };
  const std::vector<Case> cases = {
      {tiny_spec(1, "loudness = 3\n"), "key 'sources.loudness': unknown key"},
      {tiny_spec(1, "distance = [2.5, 3.0]\n"), "key 'sources.distance'"},
      {tiny_spec(1, "", "size_min = [3.5, 3.5, 1.0]\nsize_max = [4.5, 4.0, 3.0]\n"),
       "key 'array.height'"},
      // Found by the fuzzer: a size_max below the default size_min, size_min not given.
      {tiny_spec(1, "", "size_max = [4.5, 4.0, 1.5]\n"),
       "key 'room.size_max': smaller than the default room.size_min"},
      {tiny_spec(1, "", "size_min = [3.5, 3.5, 2.6]\nsize_max = [4.5, 3.0, 3.0]\n"),
       "key 'room.size_min': larger than room.size_max (3.500000 > 3.000000 m in dimension 1)"},
      {tiny_spec(1, "elevation = [30.0, 10.0]\n"),
       "key 'sources.elevation': min is larger than max"},
      {tiny_spec(1).replace(tiny_spec(1).find("vctk_p287_004.flac"), 18, "no_such_file.flac"),
       "key 'sources.speech_files': 'no_such_file.flac' is not in"},
      {tiny_spec(1, "distance = [nan, nan]\n"), "key 'sources.distance': expected finite numbers"},
      {tiny_spec(1, "speech_speed = [0.3, 1.0]\n"),
       "key 'sources.speech_speed': outside [0.500000, 2.000000]"},
      {tiny_spec(1, "speech_shelf_db = [6.0, -6.0]\n"),
       "key 'sources.speech_shelf_db': min is larger than max"},
      // Found by the fuzzer: an integer a double cannot hold exactly crashed the reader
      // ("bad optional access"); it is a number, refused by its size.
      {tiny_spec(1, "", "size_min = [5.0, 300000000000000002, 0.6]\n"), "key 'room.size_min'"},
      {tiny_spec(1, "distance = [1, 300000000000000002]\n"), "key 'sources.distance'"},
      {tiny_spec(1) + "fan_distance = [0.03, 0.08]\n",
       "key 'noise.fan_distance': the robot's fan is no longer placed at random"},
      {tiny_spec(1) + "[levels]\nsilence_fraction = 0.7\nnear_silence_fraction = 0.5\n",
       "key 'levels.near_silence_fraction'"},
      {tiny_spec(1) + "recordings = [\"robot_idle.wav\"]\n",
       "key 'noise.recordings': no such recording"},
      {tiny_spec(1) + "[motion]\nspeed = [0.5, 3.0]\n",
       "key 'motion.speed': outside [0.000000, 1.500000]"},
      {tiny_spec(1) + "[motion]\nhead_yaw = [-150.0, 0.0]\n", "key 'motion.head_yaw': outside"},
      {tiny_spec(1) + "[motion]\nmoving_fraction = nan\n",
       "key 'motion.moving_fraction': nan out of range"},
      {tiny_spec(1) + "[motion]\nwalk = true\n", "key 'motion.walk': unknown key"},
  };
  for (const Case& c : cases) {
    testing::write_text(dir / "bad.toml", c.spec);
    const auto run = testing::run_cli(
        "sim --spec " + (dir / "bad.toml").string() + " --out " + (dir / "out").string(), dir);
    EXPECT_EQ(run.exit_code, 1) << c.message;
    EXPECT_THAT(run.err, HasSubstr(c.message));
    EXPECT_THAT(run.err, HasSubstr("bad.toml"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "frames.csv"));
  }
  // A directory as the spec (toml++ read it as an empty file).
  const auto run = testing::run_cli(
      "sim --spec " + dir.path().string() + " --out " + (dir / "out").string(), dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("'" + dir.path().string() +
                                 "': is a directory, expected a dataset spec (TOML)"));
}

}  // namespace
}  // namespace earshot
