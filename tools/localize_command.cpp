#include "localize_command.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/core/head_pose.hpp"
#include "earshot/core/isa.hpp"
#include "earshot/core/likelihood_average.hpp"
#include "earshot/core/signal_gate.hpp"
#include "earshot/core/speaker_tracker.hpp"
#include "earshot/io/atomic_file.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/audio_windows.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/io/localization_methods.hpp"
#include "progress_bar.hpp"

namespace earshot::tools {

namespace {

struct LocalizeOptions {
  std::string method = "srp-phat";
  std::optional<float> threshold;
  std::string array = "pepper";
  std::string noise;
  std::string model;
  std::string precision = "int8";
  std::string isa = "auto";
  SignalGateOptions gate;
  // Each map averaged with the frames before (earshotd's); none: the model's, else 1.
  std::optional<std::size_t> average_frames;
  std::vector<std::string> inputs;
  std::string out;     // empty: stdout
  bool track = false;  // rows are tracks (with a track_id column), not raw peaks
  // A folder of <clip>.csv joint states (`earshot sim` with [motion]): azimuths in the
  // robot's base frame. Empty: the array's.
  std::string joints;
};

// The head's pose at each frame's middle, from a clip's joint-state file.
class ClipHeadPoses {
 public:
  explicit ClipHeadPoses(const std::filesystem::path& file)
      : file_(file), history_(history_of(io::read_joint_states(file))) {}
  HeadPose at(std::size_t frame, const FeatureConfig& framing) const {
    const double middle_s = frame_middle_s(frame, framing);
    const std::optional<HeadPose> pose = history_.at(middle_s);
    if (!pose) {
      throw io::FileError(io::quoted(file_) + ": no joint state within 0.5 s of frame " +
                          std::to_string(frame) + " (" + std::to_string(middle_s) + " s)");
    }
    return *pose;
  }

 private:
  // Every row kept (read_joint_states checked their order).
  static HeadPoseHistory history_of(const std::vector<io::JointStateRow>& rows) {
    HeadPoseHistory history({.capacity = std::max<std::size_t>(rows.size(), 2), .max_age_s = 0.5});
    for (const io::JointStateRow& row : rows) history.add(row.time_s, row.pose);
    return history;
  }

  std::filesystem::path file_;
  HeadPoseHistory history_;
};

io::MethodOptions method_options(const LocalizeOptions& options) {
  io::MethodOptions method;
  method.model = options.model;
  method.noise = options.noise;
  method.network.precision = precision_from_string(options.precision);
  method.network.isa = isa_of_setting(options.isa);
  return method;
}

// What the signal gate kept from the method, for the summary line.
struct GateCounts {
  std::size_t quiet = 0, dead_channel = 0;
};

// One file's rows, written as its frames are computed: neither the audio nor the rows
// are held in memory.
[[noreturn]] void throw_output_failure(const std::string& output, int error) {
  throw io::FileError(output + ": " + (error != 0 ? std::strerror(error) : "a write failed") +
                      "; the output is incomplete");
}

// With --track, `tracker` (reset here: every file starts with no speaker) turns each
// frame's peaks into tracks, and the rows are the tracks heard in the frame.
// With `poses`, every peak is turned into the robot's base frame first, and the maps
// averaged over frames are turned by the head's pose. The average starts again at each
// file and after each frame the signal gate closed on, as in earshotd.
void localize_file(io::AudioWindows& windows, const std::string& clip, Localizer& localizer,
                   const LocalizeOptions& options, SpeakerTracker* tracker,
                   const ClipHeadPoses* poses, std::ostream& out, const std::string& output,
                   ProgressBar& progress, std::size_t& done, GateCounts& gated) {
  DecodeOptions decode;
  // By default list every local maximum (baseline scores are not calibrated
  // likelihoods) and let `earshot eval` sweep the threshold; tracks, as earshotd, start
  // from the peaks above the method's own threshold.
  decode.threshold = options.threshold.value_or(
      tracker == nullptr ? 0.0f
                         : localizer.detection_threshold().value_or(kDefaultDetectionThreshold));
  const FeatureConfig framing;
  std::vector<float> scores(kAzimuthBins);
  std::array<Prediction, 10> found{};
  char row[96];
  const auto write_row = [&](const char* text) {
    out << clip << text;
    if (!out) throw_output_failure(output, errno);
  };
  if (tracker != nullptr) tracker->reset();
  LikelihoodAverage average(
      options.average_frames.value_or(localizer.average_frames().value_or(1)));
  for (std::size_t f = 0; f < windows.frames(); ++f) {
    const std::span<const float> window = windows.next().first(localizer.input_size());
    // As earshotd: frames the signal gate closes on have no prediction.
    const GateVerdict gate = gate_frame(window, windows.channels(), options.gate).verdict;
    std::size_t n = 0;
    std::optional<HeadPose> pose;
    if (poses != nullptr) pose = poses->at(f, framing);
    if (gate != GateVerdict::open) {
      ++(gate == GateVerdict::quiet ? gated.quiet : gated.dead_channel);
      average.clear();
    } else {
      localizer.localize(window, scores);
      average.add(scores, pose);
      n = decode_likelihood(scores, decode, found);
    }
    if (pose) {
      for (std::size_t k = 0; k < n; ++k) {
        found[k].azimuth_deg = head_to_base_azimuth_deg(found[k].azimuth_deg, *pose);
      }
    }
    if (tracker == nullptr) {
      for (std::size_t k = 0; k < n; ++k) {
        std::snprintf(row, sizeof row, ",%zu,%.1f,%.6f\n", f,
                      azimuth_to_tenths(found[k].azimuth_deg), static_cast<double>(found[k].score));
        write_row(row);
      }
    } else {
      // The frame's time is its last sample's, as in earshotd.
      const double time_s = frame_time_s(f, framing);
      for (const TrackedSource& t : tracker->update({found.data(), n}, time_s)) {
        if (t.state != TrackState::active) continue;
        std::snprintf(row, sizeof row, ",%zu,%.1f,%.6f,%u\n", f, azimuth_to_tenths(t.azimuth_deg),
                      static_cast<double>(t.score), t.id);
        write_row(row);
      }
    }
    progress.update(++done);
  }
}

void run_localize(const LocalizeOptions& options) {
  const ArrayGeometry array = io::resolve_array(options.array);
  const FeatureConfig framing;
  std::unique_ptr<Localizer> localizer =
      io::make_localizer(options.method, array, method_options(options));

  // Every file's header is checked first: a missing or mismatched one fails the run before
  // anything is written. The samples are read (and checked) as they are localized.
  io::AudioRequirements required;
  required.sample_rate_hz = framing.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = framing.window;
  std::vector<io::AudioWindows> files;
  std::vector<std::string> names;
  std::vector<ClipHeadPoses> poses;  // with --joints, one per file (all read up front)
  std::set<std::string> seen;
  std::size_t total_frames = 0;
  for (const std::string& input : options.inputs) {
    const std::string name = std::filesystem::path(input).stem().string();
    if (!seen.insert(name).second) {
      throw std::invalid_argument("clip name '" + name + "' given twice ('" + input +
                                  "'): clips are named by file name without extension");
    }
    files.emplace_back(io::AudioFileReader(input, required), framing);
    names.push_back(name);
    if (!options.joints.empty()) {
      poses.emplace_back(std::filesystem::path(options.joints) / (name + ".csv"));
    }
    total_frames += files.back().frames();
  }

  ProgressBar progress(localizer->name(), total_frames);
  std::size_t done = 0;
  GateCounts gated;
  const auto start = std::chrono::steady_clock::now();
  // The first failed write stops the run, naming the output and the reason.
  const std::string output = options.out.empty() ? "standard output" : io::quoted(options.out);
  std::optional<SpeakerTracker> tracker;
  if (options.track) tracker.emplace();
  const auto write_rows = [&](std::ostream& out) {
    out << (options.track ? "clip,frame,azimuth_deg,score,track_id\n"
                          : "clip,frame,azimuth_deg,score\n");
    for (std::size_t c = 0; c < files.size(); ++c) {
      localize_file(files[c], names[c], *localizer, options, tracker ? &*tracker : nullptr,
                    poses.empty() ? nullptr : &poses[c], out, output, progress, done, gated);
    }
  };
  if (options.out.empty()) {
    write_rows(std::cout);
  } else {
    io::write_file_atomically(options.out, write_rows);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.finish();

  std::fprintf(stderr, "%s: %zu frames of %zu file(s), %.2f ms per frame",
               localizer->name().c_str(), total_frames, files.size(),
               total_frames > 0 ? 1e3 * seconds / static_cast<double>(total_frames) : 0.0);
  if (gated.quiet + gated.dead_channel > 0) {
    std::fprintf(stderr, "; the signal gate kept %zu quiet frames and %zu with a dead microphone",
                 gated.quiet, gated.dead_channel);
  }
  if (!options.out.empty()) std::fprintf(stderr, " -> %s", options.out.c_str());
  std::fprintf(stderr, "\n");
}

}  // namespace

void add_localize_command(CLI::App& app) {
  auto options = std::make_shared<LocalizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "localize",
      "Detect and localize sources in every frame; CSV clip,frame,azimuth_deg,score (with "
      "--track: ,track_id)");
  cmd->add_option("--method", options->method, "Localization method")
      ->check(CLI::IsMember(io::method_names()))
      ->capture_default_str();
  cmd->add_option("--threshold", options->threshold,
                  "Report peaks scoring above XI (default 0: every local maximum, at most 10 "
                  "per frame; with --track, the model's threshold as earshotd, else 0.5)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--array", options->array, "Array geometry: 'pepper' or a TOML geometry file")
      ->capture_default_str();
  cmd->add_option("--noise", options->noise,
                  "Noise-only recording of the array, for gevd-music's noise covariance");
  cmd->add_option("--model", options->model,
                  "Network model file for tsnn, cnn, mlp (default: the shipped model)");
  cmd->add_option("--precision", options->precision,
                  "Network arithmetic: int8 (the quantized model) or float (the reference)")
      ->check(CLI::IsMember({"int8", "float"}))
      ->capture_default_str();
  cmd->add_option("--isa", options->isa,
                  "SIMD kernels: auto (the best here, or $EARSHOT_ISA), scalar, sse41, avx2, "
                  "avx512, neon, neon-dotprod")
      ->capture_default_str();
  cmd->add_option("--min-level-dbfs", options->gate.min_level_dbfs,
                  "Frames quieter than this (RMS over all channels, dBFS) have no prediction")
      ->check(CLI::Range(-200.0, 0.0))
      ->capture_default_str();
  cmd->add_option("--dead-channel-db", options->gate.dead_channel_db,
                  "Frames with a channel this many dB below the loudest have no prediction "
                  "(0: never)")
      ->check(CLI::Range(0.0, 200.0))
      ->capture_default_str();
  cmd->add_option("--average-frames", options->average_frames,
                  "Decode each frame's map averaged with the K - 1 frames before it (1: none; "
                  "restarted at each file and after each gated frame; earshotd's "
                  "[localization] average_frames; default: the network model's own, as its "
                  "threshold, else 1)")
      ->check(CLI::Range(std::size_t{1}, kMaxAverageFrames));
  cmd->add_flag("--track", options->track,
                "Rows are speakers tracked across frames (earshotd's [tracking] defaults, "
                "reset at each file), with a fifth column track_id");
  cmd->add_option("--joints", options->joints,
                  "Folder of <clip>.csv head joint states (time_s,HeadYaw,HeadPitch, as `earshot "
                  "sim` writes them): azimuths in the robot's base frame");
  cmd->add_option("--out", options->out,
                  "Write the CSV to this file (whole or not at all) instead of stdout");
  cmd->add_option("files", options->inputs, "Audio files (48 kHz, one channel per microphone)")
      ->required();
  cmd->callback([options] { run_localize(*options); });
}

}  // namespace earshot::tools
