// earshotd end to end: fast replay of a clip with one source at a known azimuth, the
// fixed-latency path with a slowed worker, systemd notification over a real socket,
// the unit file, and clean refusals.

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/exit_line.hpp"
#include "daemon/live_fifo.hpp"
#include "daemon/notify_socket.hpp"
#include "daemon/source_clip.hpp"
#include "earshot/core/doa_coding.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "earshot/io/model_file.hpp"
#include "support/dds_isolation.hpp"
#include "support/test_support.hpp"
#include "tools/cli_runner.hpp"

namespace earshot {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::kSourceAzimuth;
using testing::write_source_clip;

struct JsonFrame {
  std::uint64_t index;
  double time;
  std::vector<double> azimuths;
};

std::vector<JsonFrame> parse_jsonl(const std::string& text) {
  // A frame the signal gate closed on ends with why: , "gate": "quiet" (or "dead
  // channel", "channel": k).
  const std::regex line_re(R"re(^\{"frame_index": (\d+), "time": ([0-9.]+), "sources": \[(.*)\])re"
                           R"re((, "gate": "(quiet|dead channel)"(, "channel": \d+)?)?\}$)re");
  const std::regex source_re(R"("azimuth_deg": (-?[0-9.]+), "likelihood": ([0-9.]+))");
  std::vector<JsonFrame> frames;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    EXPECT_TRUE(std::regex_match(line, m, line_re)) << line;
    if (m.empty()) continue;
    JsonFrame frame{std::stoull(m[1]), std::stod(m[2]), {}};
    const std::string sources = m[3];
    for (auto it = std::sregex_iterator(sources.begin(), sources.end(), source_re);
         it != std::sregex_iterator(); ++it) {
      frame.azimuths.push_back(std::stod((*it)[1]));
    }
    frames.push_back(frame);
  }
  return frames;
}

// Every earshotd these tests start publishes on DDS, kept to loopback and this process.
const bool kDdsIsolated = (testing::isolate_dds(), true);

CliRun run_earshotd(const std::string& arguments, const testing::TempDir& dir,
                    const std::string& environment = "") {
  // A config of our own, so /etc/earshot is never read by tests; SRP-PHAT pinned, as
  // these tests are about the daemon and must stay fast under qemu and TSan.
  testing::write_text(dir / "srp-phat.toml", testing::kSrpPhatConfig);
  return testing::run_program(EARSHOT_CLI,
                              "--config " + (dir / "srp-phat.toml").string() + " " + arguments, dir,
                              environment);
}

// The shipped default (no configuration: the TSNN-GCCFB of models/) on a reference
// clip of one speaker: the first detection within 5 degrees of the labelled azimuth
// in at least 80 % of the labelled frames. Host only: the float network over a whole clip
// takes minutes under qemu.
TEST(Earshotd, ShippedDefaultNetworkFindsTheSpeakerOfARealRecording) {
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "float TSNN too slow emulated";
  testing::TempDir dir;
  testing::write_text(dir / "defaults.toml", "");
  const CliRun run =
      testing::run_program(EARSHOT_CLI,
                           "--config " + (dir / "defaults.toml").string() + " --replay " +
                               testing::test_data("ref_one_speaker.wav").string() + " --pace fast",
                           dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("tsnn " + testing::source_tree("models/tsnn-gccfb.eshm").string() +
                                 " (int8) on"));
  const io::GroundTruth truth = io::read_ground_truth(testing::test_data("gt_frames.csv"));
  std::size_t labelled = 0, found = 0;
  for (const JsonFrame& frame : parse_jsonl(run.out)) {
    const auto t = truth.frames.find({"ref_one_speaker", frame.index});
    if (t == truth.frames.end() || t->second.empty()) continue;
    ++labelled;
    if (!frame.azimuths.empty() && angular_distance_deg(frame.azimuths[0], t->second[0]) <= 5.0) {
      ++found;
    }
  }
  ASSERT_GT(labelled, 20u);
  EXPECT_GE(found * 10, labelled * 8) << found << " of " << labelled;
}

// Silence and a dead microphone: no phantom speakers, from every method (the shipped
// networks in int8 and SRP-PHAT), whatever the method would make of such input: the
// signal gate keeps those frames from it, the JSON lines say why, the exit line counts
// them. The dead-microphone input is a reference clip with channel 2 at zero.
TEST(Earshotd, SilenceAndADeadMicrophoneGiveNoDetectionFromAnyMethod) {
  testing::TempDir dir;
  const std::vector<float> zeros(4 * 48000 * 2, 0.0f);
  io::write_wav16(dir / "silence.wav", zeros, 4, 48000);
  io::AudioRequirements pepper;
  pepper.channels = 4;
  io::AudioClip real = io::read_audio_file(testing::test_data("ref_one_speaker.wav"), pepper);
  for (std::size_t k = 2; k < real.interleaved.size(); k += 4) real.interleaved[k] = 0.0f;
  io::write_wav16(dir / "dead2.wav", real.interleaved, 4, 48000);
  testing::write_text(dir / "defaults.toml", "");
  const bool emulated = std::string(EARSHOT_EMULATOR).size() > 0;
  for (const std::string method : {"tsnn", "cnn", "mlp", "srp-phat"}) {
    if (emulated && method != "srp-phat" && method != "tsnn") continue;  // time under qemu
    for (const std::string input : {"silence", "dead2"}) {
      const CliRun run = testing::run_program(
          EARSHOT_CLI,
          "--config " + (dir / "defaults.toml").string() + " --localization.method " + method +
              " --replay " + (dir / (input + ".wav")).string() + " --pace fast",
          dir);
      ASSERT_EQ(run.exit_code, 0) << run.err;
      const std::vector<JsonFrame> frames = parse_jsonl(run.out);
      ASSERT_GT(frames.size(), 10u) << method << " " << input;
      for (const JsonFrame& frame : frames) {
        EXPECT_TRUE(frame.azimuths.empty()) << method << " " << input << " frame " << frame.index;
      }
      const std::string why =
          input == "silence" ? "\"gate\": \"quiet\"" : "\"gate\": \"dead channel\", \"channel\": 2";
      EXPECT_THAT(run.out, HasSubstr(why)) << method;
      EXPECT_THAT(run.err,
                  HasSubstr(input == "silence" ? "frames quiet" : "with a dead microphone (2)"))
          << method;
    }
  }
}

// Noise only (the head's fan and the room, no speaker): loud enough that the signal gate
// lets every frame through, so it is the networks themselves that must stay quiet at the
// default threshold.
TEST(Earshotd, ANoiseOnlyRecordingGivesNoDetectionFromAnyNetwork) {
  testing::TempDir dir;
  testing::write_text(dir / "defaults.toml", "");
  const bool emulated = std::string(EARSHOT_EMULATOR).size() > 0;
  for (const std::string method : {"tsnn", "cnn", "mlp"}) {
    if (emulated && method != "tsnn") continue;  // time under qemu
    const CliRun run = testing::run_program(
        EARSHOT_CLI,
        "--config " + (dir / "defaults.toml").string() + " --localization.method " + method +
            " --replay " + testing::test_data("ref_noise_only.wav").string() + " --pace fast",
        dir);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const std::vector<JsonFrame> frames = parse_jsonl(run.out);
    ASSERT_GT(frames.size(), 30u) << method;
    for (const JsonFrame& frame : frames) {
      EXPECT_TRUE(frame.azimuths.empty()) << method << " frame " << frame.index;
    }
    EXPECT_THAT(run.out, Not(HasSubstr("\"gate\""))) << method;
  }
}

TEST(Earshotd, FastReplayFindsTheSourceInEveryFrame) {
  testing::TempDir dir;
  const auto clip = write_source_clip(dir);
  const CliRun run = run_earshotd("--replay " + clip.string() + " --pace fast", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<JsonFrame> frames = parse_jsonl(run.out);
  ASSERT_EQ(frames.size(), 34u);
  std::size_t on_target = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].index, k);
    // A frame's time is its last sample's: (k * 4096 + 8191) / 48000 s into the file.
    EXPECT_NEAR(frames[k].time, (static_cast<double>(k) * 4096.0 + 8191.0) / 48000.0, 2e-6);
    if (!frames[k].azimuths.empty() &&
        angular_distance_deg(frames[k].azimuths[0], kSourceAzimuth) <= 3.0) {
      ++on_target;
    }
  }
  EXPECT_GE(on_target, 31u);  // "most frames"; here a clean synthetic source
  EXPECT_THAT(run.err, HasSubstr("34 frames, 0 hops dropped"));
  // Deterministic: the same bytes again.
  EXPECT_EQ(run_earshotd("--replay " + clip.string() + " --pace fast", dir).out, run.out);
}

TEST(Earshotd, AModelGivenToABaselineIsWarnedAboutAndNotNamedAsInUse) {
  testing::TempDir dir;
  const auto clip = write_source_clip(dir);
  const CliRun run = run_earshotd("--replay " + clip.string() +
                                      " --pace fast --localization.method srp-phat"
                                      " --localization.model unused.eshm",
                                  dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("key 'localization.model' is ignored: method 'srp-phat'"));
  // The start line says what runs: SRP-PHAT, with no model (it once named the ignored one).
  EXPECT_THAT(run.err, HasSubstr(": srp-phat on replay of "));
  EXPECT_EQ(run.err.find("unused.eshm"), run.err.rfind("unused.eshm")) << run.err;
}

// A model's own detection threshold (`earshot model --set-threshold`) is earshotd's
// default for it; the configuration's localization.threshold overrides it.
TEST(Earshotd, AModelsThresholdIsTheDefaultAndTheConfigurationOverridesIt) {
  testing::TempDir dir;
  const auto clip = write_source_clip(dir);
  const std::string shipped = testing::source_tree("models/tsnn-gccfb.eshm").string();
  // As `earshot model --set-threshold` writes it (the tool is not built for every target).
  io::ModelFile high = io::read_model_file(shipped);
  io::set_detection_threshold(high, 0.95, "test");
  io::write_model_file(dir / "high.eshm", high);
  const auto run = [&](const std::string& model, const std::string& threshold) {
    testing::write_text(dir / "tsnn.toml", "[localization]\nmethod = \"tsnn\"\nmodel = \"" + model +
                                               "\"\nthreshold = " + threshold + "\n");
    return testing::run_program(EARSHOT_CLI,
                                "--config " + (dir / "tsnn.toml").string() + " --replay " +
                                    clip.string() + " --pace fast --tracking.enabled false",
                                dir);
  };
  const CliRun own = run((dir / "high.eshm").string(), "\"model\"");
  ASSERT_EQ(own.exit_code, 0) << own.err;
  EXPECT_THAT(own.err, HasSubstr(", threshold 0.95 (the model's)"));
  const CliRun given = run(shipped, "0.95");
  ASSERT_EQ(given.exit_code, 0) << given.err;
  EXPECT_THAT(given.err, HasSubstr(", threshold 0.95,"));
  const CliRun lower = run((dir / "high.eshm").string(), "0.0");
  ASSERT_EQ(lower.exit_code, 0) << lower.err;
  EXPECT_THAT(lower.err, HasSubstr(", threshold 0,"));
  // Same network, same threshold: the same peaks; the lower threshold finds more.
  const auto peaks = [](const CliRun& r) {
    std::vector<std::vector<double>> all;
    for (const JsonFrame& f : parse_jsonl(r.out)) all.push_back(f.azimuths);
    return all;
  };
  EXPECT_EQ(peaks(own), peaks(given));
  std::size_t high_count = 0, low_count = 0;
  for (const auto& f : peaks(own)) high_count += f.size();
  for (const auto& f : peaks(lower)) low_count += f.size();
  EXPECT_GT(high_count, 0u);
  EXPECT_GT(low_count, high_count) << "at 0 every local maximum of the likelihood is a peak";
}

TEST(Earshotd, EachSteadyPeakIsOneTrackAndTrackingOffGivesTheRawPeaks) {
  testing::TempDir dir;
  const auto clip = write_source_clip(dir);
  const CliRun tracked = run_earshotd("--replay " + clip.string() + " --pace fast", dir);
  ASSERT_EQ(tracked.exit_code, 0) << tracked.err;
  const CliRun raw =
      run_earshotd("--replay " + clip.string() + " --pace fast --tracking.enabled false", dir);
  ASSERT_EQ(raw.exit_code, 0) << raw.err;
  std::vector<std::string> tracked_lines, raw_lines;
  for (std::istringstream in(tracked.out); std::getline(in, tracked_lines.emplace_back());) {
  }
  for (std::istringstream in(raw.out); std::getline(in, raw_lines.emplace_back());) {
  }
  ASSERT_GE(tracked_lines.size(), 34u);
  ASSERT_GE(raw_lines.size(), 34u);
  // Tracked: the first frame holds candidates, not yet speakers (confirm_hits = 2).
  // From the second on, every frame has as many tracks as the raw frame has peaks (this
  // clip's network output has two weaker, steady side peaks besides the source), and
  // each keeps its identity: no id is ever added; the source, the strongest, is track 1.
  const std::regex track_id("\"track_id\": ([0-9]+), \"state\": \"active\"");
  const std::vector<JsonFrame> tracked_frames = parse_jsonl(tracked.out);
  const std::vector<JsonFrame> raw_frames = parse_jsonl(raw.out);
  ASSERT_EQ(tracked_frames.size(), 34u);
  ASSERT_EQ(raw_frames.size(), 34u);
  std::size_t ids_at_start = 0;
  for (std::size_t k = 0; k < 34; ++k) {
    const std::string& line = tracked_lines[k];
    if (k < 1) {
      EXPECT_THAT(line, HasSubstr("\"sources\": []")) << "frame " << k;
      continue;
    }
    std::vector<unsigned> ids;
    for (std::sregex_iterator m(line.begin(), line.end(), track_id), end; m != end; ++m) {
      ids.push_back(static_cast<unsigned>(std::stoul((*m)[1].str())));
    }
    ASSERT_EQ(ids.size(), raw_frames[k].azimuths.size()) << line;
    if (k == 1) ids_at_start = ids.size();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      EXPECT_EQ(ids[i], i + 1) << "frame " << k << ": identities are stable";
    }
    EXPECT_LE(ids.size(), ids_at_start) << "frame " << k;
    ASSERT_FALSE(tracked_frames[k].azimuths.empty());
    EXPECT_LE(angular_distance_deg(tracked_frames[k].azimuths[0], kSourceAzimuth), 3.0)
        << "frame " << k << ": track 1 is the source";
  }
  // Raw: the peaks, with no track fields, from the first frame on.
  EXPECT_THAT(raw_lines[0], Not(HasSubstr("\"sources\": []")));
  EXPECT_THAT(raw.out, Not(HasSubstr("track_id")));
}

#ifdef EARSHOT_TOOL
// localization.average_frames: earshotd's frame pipeline decodes the same averaged maps
// as `earshot localize --average-frames` (its own loop over a file): frame by frame the
// same peaks, and not those of no average.
TEST(Earshotd, AveragedFramesGiveThePeaksOfLocalizeWithTheSameAverage) {
  testing::TempDir dir;
  const std::string clip = testing::test_data("ref_one_speaker.wav").string();
  const auto peaks_of = [&](const std::string& frames) {
    const CliRun run = run_earshotd("--replay " + clip + " --pace fast --tracking.enabled false " +
                                        "--localization.average_frames " + frames,
                                    dir);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    std::vector<std::vector<double>> peaks;
    for (const JsonFrame& frame : parse_jsonl(run.out)) {
      EXPECT_EQ(frame.index, peaks.size());
      peaks.push_back(frame.azimuths);
    }
    return peaks;
  };
  const std::vector<std::vector<double>> averaged = peaks_of("3"), raw = peaks_of("1");
  const CliRun localize = testing::run_program(
      EARSHOT_TOOL, "localize --method srp-phat --threshold 0.7 --average-frames 3 " + clip, dir);
  ASSERT_EQ(localize.exit_code, 0) << localize.err;
  std::vector<std::vector<double>> expected(averaged.size());
  std::istringstream rows(localize.out);
  std::string line;
  std::getline(rows, line);  // the header
  while (std::getline(rows, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::string name;
    std::size_t frame = 0;
    double azimuth = 0;
    fields >> name >> frame >> azimuth;
    ASSERT_LT(frame, expected.size()) << line;
    expected[frame].push_back(azimuth);
  }
  ASSERT_GT(averaged.size(), 30u);
  EXPECT_EQ(averaged, expected);
  EXPECT_NE(averaged, raw);
}
#endif

// localization.average_frames = "model" (the default): a network averages as many frames
// as its model's threshold was chosen for; a baseline, which has no model, none.
TEST(Earshotd, TheModelsAverageFramesAreTheDefault) {
  testing::TempDir dir;
  io::ModelFile model = io::read_model_file(io::shipped_model_path(NetworkArchitecture::mlp_gcc));
  io::set_detection_threshold(model, 0.3, "a test", 3);
  io::write_model_file(dir / "mlp-k3.eshm", model);
  const std::string clip = testing::test_data("ref_one_speaker.wav").string();
  const auto run_with = [&](const std::string& arguments) {
    const CliRun run = run_earshotd(
        "--replay " + clip + " --pace fast --tracking.enabled false " + arguments, dir);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    std::vector<std::vector<double>> peaks;
    for (const JsonFrame& frame : parse_jsonl(run.out)) peaks.push_back(frame.azimuths);
    return std::pair(peaks, run.err);
  };
  const std::string mlp =
      "--localization.method mlp --localization.threshold model --localization.model " +
      (dir / "mlp-k3.eshm").string() + " ";
  const auto [by_model, by_model_log] = run_with(mlp);
  const auto [three, three_log] = run_with(mlp + "--localization.average_frames 3");
  const auto [one, one_log] = run_with(mlp + "--localization.average_frames 1");
  EXPECT_THAT(by_model_log, HasSubstr("threshold 0.3 (the model's), maps averaged over 3 frames "
                                      "(the model's)"));
  EXPECT_THAT(three_log, HasSubstr("maps averaged over 3 frames,"));
  EXPECT_THAT(one_log, Not(HasSubstr("averaged")));
  ASSERT_GT(by_model.size(), 30u);
  EXPECT_EQ(by_model, three);
  EXPECT_NE(by_model, one);
  // SRP-PHAT (the tests' configuration) with "model": each frame alone.
  EXPECT_EQ(run_with("").first, run_with("--localization.average_frames 1").first);
  EXPECT_THAT(run_with("").second, Not(HasSubstr("averaged")));
}

TEST(Earshotd, ASlowWorkerDropsHopsAndKeepsLatencyBounded) {
  testing::TempDir dir;
  const auto clip = write_source_clip(dir);
  // 250 ms per frame against a hop every 85 ms, in real time; a ring of 16 hops.
  const CliRun run = run_earshotd(
      "--replay " + clip.string() + " --capture.ring_hops 16 --test-frame-delay-us 250000", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<JsonFrame> frames = parse_jsonl(run.out);
  ASSERT_GE(frames.size(), 4u);
  EXPECT_LT(frames.size(), 20u);
  for (std::size_t k = 1; k < frames.size(); ++k) EXPECT_GT(frames[k].index, frames[k - 1].index);
  const testing::ExitLine summary = testing::parse_exit_line(run.err);
  ASSERT_TRUE(summary.found) << run.err;
  EXPECT_GT(summary.hops_dropped, 5);
  EXPECT_EQ(summary.chunks_dropped, 0);  // the worker skipped; the ring never overflowed
  EXPECT_EQ(summary.xruns, 0);
  EXPECT_EQ(summary.frames_unpublished, 0);
  // What arrives during the slowest frame is 250 ms ~ 3 hops here, more under an
  // emulator or TSan, so the bound uses the time the daemon measured: below the 16-hop
  // ring a non-skipping worker would fill.
  const double backlog = summary.max_backlog_frames;
  EXPECT_LE(backlog, testing::skipping_backlog_bound_frames(summary.slowest_frame_s)) << run.err;
  EXPECT_LT(backlog, 16 * 4096);
  // The last frame is close to the end of the clip: latency did not accumulate.
  EXPECT_GE(frames.back().index, 26u);
}

TEST(Earshotd, NotifiesSystemdReadyStatusWatchdogStopping) {
  testing::TempDir dir;
  const auto clip = write_source_clip(dir);
  const auto socket_path = dir / "notify.sock";
  const int sock = testing::bind_notify_socket(socket_path, 200);
  ASSERT_GE(sock, 0) << socket_path;
  testing::write_text(dir / "srp-phat.toml", testing::kSrpPhatConfig);

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("NOTIFY_SOCKET", socket_path.c_str(), 1);
    ::setenv("WATCHDOG_USEC", "200000", 1);
    const std::string command = std::string("exec ") + EARSHOT_EMULATOR + " " + EARSHOT_CLI +
                                " --config " + (dir / "srp-phat.toml").string() + " --replay " +
                                clip.string() + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::vector<std::string> messages;
  bool sent_term = false;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(20)) {
    char buffer[512];
    const ssize_t n = ::recv(sock, buffer, sizeof buffer - 1, 0);
    if (n > 0) messages.emplace_back(buffer, static_cast<std::size_t>(n));
    const bool saw_status = std::any_of(messages.begin(), messages.end(), [](const std::string& m) {
      return m.rfind("STATUS=frames", 0) == 0;
    });
    if (!sent_term && saw_status &&
        std::chrono::steady_clock::now() - start > std::chrono::milliseconds(1500)) {
      ::kill(child, SIGTERM);
      sent_term = true;
    }
    int status = 0;
    if (sent_term && ::waitpid(child, &status, WNOHANG) == child) {
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
      break;
    }
  }
  ::close(sock);
  auto count = [&](const std::string& prefix) {
    return std::count_if(messages.begin(), messages.end(),
                         [&](const std::string& m) { return m.rfind(prefix, 0) == 0; });
  };
  EXPECT_TRUE(sent_term);
  EXPECT_EQ(count("READY=1"), 1);
  EXPECT_GE(count("STATUS=frames"), 1);
  EXPECT_GE(count("WATCHDOG=1"), 3);  // every 100 ms for more than a second
  EXPECT_EQ(count("STOPPING=1"), 1);
}

// Live capture through a real ALSA PCM: the test's HOME/.asoundrc makes 'earshot_live'
// ALSA's file plugin reading a FIFO over a null slave, and the test feeds the FIFO one
// period per period of time (one period ahead, so a read never finds half a period).
TEST(Earshotd, LiveCaptureThroughAlsaFindsTheSource) {
  testing::TempDir dir;
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  constexpr std::size_t kPeriod = 1024, kChunks = 141;  // 3 s
  const std::vector<float> clip = testing::plane_wave(
      pepper, direction_from_angles(kSourceAzimuth * std::numbers::pi / 180.0, 0.2), 9u,
      kPeriod * kChunks, -1, 0.05f);
  const std::vector<std::int16_t> raw = testing::to_s16(clip);
  testing::LiveFifo live(dir);
  testing::write_text(dir / "srp-phat.toml", testing::kSrpPhatConfig);
  const auto out_path = dir / "out.jsonl", err_path = dir / "err.txt";
  const double wall_before =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("HOME", dir.path().c_str(), 1);
    const std::string command =
        std::string("exec ") + EARSHOT_EMULATOR + " " + EARSHOT_CLI + " --config " +
        (dir / "srp-phat.toml").string() + " --capture.device " + testing::LiveFifo::kDevice +
        " --capture.format S16_LE >" + out_path.string() + " 2>" + err_path.string();
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_TRUE(live.open_for_writing())
      << "earshotd never opened the device: " << testing::slurp(err_path);
  ASSERT_TRUE(live.feed(raw, pepper.size(), kPeriod));
  // Let the worker finish the last window, stop the daemon, then end the stream.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(child, SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  live.close();
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string err = testing::slurp(err_path);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << err;
  const double wall_after =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();

  EXPECT_THAT(err, HasSubstr("on ALSA 'earshot_live' (S16_LE, period 1024"));
  EXPECT_THAT(err, HasSubstr("0 xruns, 0 frames lost"));
  const std::vector<JsonFrame> frames = parse_jsonl(testing::slurp(out_path));
  // 3 s of audio make 34 frames; an emulated (slow) worker skips some.
  ASSERT_GE(frames.size(), 4u) << err;
  EXPECT_LE(frames.size(), 34u);
  std::size_t on_target = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (k > 0) {
      EXPECT_GT(frames[k].index, frames[k - 1].index);
    }
    // Live frames carry wall-clock time, within the capture.
    EXPECT_GT(frames[k].time, wall_before);
    EXPECT_LT(frames[k].time, wall_after);
    if (!frames[k].azimuths.empty() &&
        angular_distance_deg(frames[k].azimuths[0], kSourceAzimuth) <= 3.0) {
      ++on_target;
    }
  }
  // The tracker publishes the speaker from the second frame it is given (confirm_hits).
  EXPECT_GE(on_target, (frames.size() - 1) * 8 / 10) << err;
}

TEST(Earshotd, SystemdAcceptsTheUnit) {
  if (std::string(EARSHOT_EMULATOR).size() > 0) GTEST_SKIP() << "host tool";
  testing::TempDir dir;
  const CliRun run =
      testing::run_program("systemd-analyze", "verify " + std::string(EARSHOTD_UNIT), dir);
  EXPECT_EQ(run.exit_code, 0);
  // systemd-analyze exits 0 on some parse errors: any output is a failure.
  EXPECT_EQ(run.out + run.err, "");
}

TEST(Earshotd, VersionNamesTheProjectVersionAndGitRevision) {
  testing::TempDir dir;
  const CliRun run = testing::run_program(EARSHOT_CLI, "--version", dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  testing::expect_version_line(run.out, "earshotd");
}

TEST(Earshotd, RefusesBadConfigurationCleanly) {
  testing::TempDir dir;
  const auto clip = write_source_clip(dir);
  testing::write_text(dir / "bad.toml", "[capture]\nperiod = 1024\n");
  struct Case {
    std::string arguments;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--config " + (dir / "bad.toml").string() + " --replay " + clip.string(),
       "bad.toml':2: key 'capture.period': unknown key"},
      {"--config " + (dir / "nowhere.toml").string(), "nowhere.toml': no such configuration file"},
      {"--replay " + clip.string() + " --capture.period_frames 1000", "capture.period_frames"},
      {"--replay " + clip.string() + " --localization.method gevd-music", "localization.noise"},
      {"--replay " + (dir / "missing.wav").string(), "missing.wav': no such file"},
      {"--capture.device hw:9,9", "ALSA capture device 'hw:9,9': cannot open it"},
      {"--config " + dir.path().string() + " --replay " + clip.string(),
       "': is a directory, expected a TOML configuration file"},
      {"--replay " + clip.string() + " --wait-for-subscriber nan", "not a finite number"},
      {"--repeat 3", "--repeat requires --replay"},
      {"--replay " + clip.string() + " --repeat 0", "'0' is not a whole number of at least 1"},
      {"--replay " + clip.string() + " --repeat 2.5", "'2.5' is not a whole number of at least 1"},
      {"--replay " + clip.string() + " --repeat 99999999999999999999",
       "'99999999999999999999' is out of range (at most 18446744073709551615)"},
  };
  for (const Case& c : cases) {
    const CliRun run = testing::run_program(EARSHOT_CLI, c.arguments, dir);
    EXPECT_NE(run.exit_code, 0) << c.arguments;
    EXPECT_THAT(run.err, HasSubstr(c.message)) << c.arguments;
    EXPECT_EQ(run.out, "") << c.arguments;
  }
}

}  // namespace
}  // namespace earshot
