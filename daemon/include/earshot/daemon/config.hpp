#pragma once
// earshotd's configuration: a TOML file (default /etc/earshot/earshotd.toml, shipped
// as systemd/earshotd.toml), every key also settable on the command line as
// --section.key VALUE. Unknown keys, wrong types and out-of-range values are refused
// with a message naming the key (and the file and line). Settings with a fixed set of
// values are parsed into their enums here, once.

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "earshot/core/isa.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/core/speaker_tracker.hpp"
#include "earshot/io/pcm_device.hpp"

namespace earshot::daemon {

struct DaemonConfig {
  // [capture]
  std::string device = "default";                 // ALSA PCM name
  std::optional<io::SampleFormat> sample_format;  // none: auto (S16_LE if offered, else S32_LE)
  int period_frames = 1024;  // frames per read; must divide the 4096-sample hop
  int buffer_periods = 8;    // ALSA buffer, in periods
  int ring_hops = 8;         // capacity of the capture ring, in hops (power of two)
  // [localization]
  std::string array = "pepper";
  std::string method = "tsnn";  // the shipped TSNN-GCCFB (docs/ACCURACY.md)
  std::string model;            // network model file; empty = the shipped one (networks only)
  std::string noise;            // noise-only recording for gevd-music
  Precision precision = Precision::int8;  // networks: int8 (quantized) or float (reference)
  std::optional<Isa> isa;  // SIMD kernels; none: auto (kernels(): the best, or $EARSHOT_ISA)
  // docs/DESIGN.md's xi; none ("model"): the network model's own (chosen on its validation
  // split), else kDefaultDetectionThreshold. SRP-PHAT wants 0.7 (docs/BASELINES.md).
  std::optional<double> threshold;
  // The signal gate (core/signal_gate.hpp): frames quieter than this, or with a microphone
  // this far below the others, are not localized.
  double min_level_dbfs = -85.0;
  double dead_channel_db = 40.0;
  // Each frame's map averaged with this many frames in all (core/likelihood_average.hpp;
  // 1: none); none ("model"): the network model's own (chosen with its threshold), else 1.
  std::optional<int> average_frames;
  // [health]: channel faults (core/channel_health.hpp) begin after onset_s, end after
  // release_s; a channel clips when this fraction of its samples reach full scale.
  double health_onset_s = 1.0;
  double health_release_s = 2.0;
  double health_clip_fraction = 1e-3;
  // [tracking]: speakers as tracks (core/speaker_tracker.hpp); off: the raw peaks.
  bool tracking = true;
  bool tracking_report_coasting = TrackerOptions{}.report_coasting;
  double tracking_silence_s = TrackerOptions{}.silence_s;
  int tracking_confirm_hits = static_cast<int>(TrackerOptions{}.confirm_hits);
  int tracking_confirm_frames = static_cast<int>(TrackerOptions{}.confirm_frames);
  double tracking_gate_deg = TrackerOptions{}.gate_deg;
  double tracking_min_separation_deg = TrackerOptions{}.min_separation_deg;
  double tracking_measurement_sigma_deg = TrackerOptions{}.measurement_sigma_deg;
  double tracking_acceleration_sigma_deg_s2 = TrackerOptions{}.acceleration_sigma_deg_s2;
  // [output]
  std::string frame_id = "earshot_array";  // the array's (head's) frame
  // "head": azimuths in the array's frame; "base": in the robot's base frame, turned by
  // the head's joint states ([joints]), frame id base_frame_id.
  std::string frame = "head";
  std::string base_frame_id = "base_link";
  std::string topic_prefix = "earshot";  // topics rt/<prefix>/detections, ...
  bool dds = true;
  int domain_id = -1;  // -1: Cyclone's default domain
  int qos_depth = 4;
  bool likelihood = false;
  // [joints]: the head's joint states (output.frame = "base"), sensor_msgs/JointState.
  std::string joints_topic = "joint_states";  // ROS name: DDS topic rt/<topic>
  std::string joints_yaw = "HeadYaw";
  std::string joints_pitch = "HeadPitch";  // empty: the head does not pitch
  double joints_max_age_s = 0.5;           // HeadPoseHistoryOptions::max_age_s
  // [realtime]: SCHED_FIFO priorities (0 = normal scheduling) and CPUs (-1 = any)
  int capture_priority = 70;
  int worker_priority = 60;
  bool lock_memory = true;  // mlockall in live capture
  int capture_cpu = -1;
  int worker_cpu = -1;

  // Where each key given was set: "'FILE':LINE" or "--section.key", for the messages of
  // checks that come later (validate(), ignored_settings()); absent: the default.
  std::map<std::string, std::string> given_at;

  // The tracker's settings (the [tracking] keys; the rest TrackerOptions' defaults).
  TrackerOptions tracker_options() const;

  // The kernels to run: `isa`, or the best this CPU runs (or $EARSHOT_ISA) for auto.
  Isa kernels() const { return isa ? *isa : default_isa(); }
};

// Thrown for a configuration that must not start the daemon; the message names the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Every key as "section.key", in file order.
const std::vector<std::string>& config_keys();

// Applies a TOML file over `config`.
void load_config_file(const std::filesystem::path& path, DaemonConfig& config);

// Adds --section.key for every key to a command line; apply() sets those given.
class ConfigOverrides {
 public:
  void add_to(CLI::App& app);
  void apply(DaemonConfig& config) const;

 private:
  std::vector<std::optional<std::string>> values_;  // one per config_keys() entry
};

// Cross-field checks (e.g. period_frames divides the hop); throws ConfigError naming the
// key and where it was set.
void validate(const DaemonConfig& config);

// Keys given that the chosen method does not use (a noise recording for SRP-PHAT, a model
// for a baseline), one warning each, naming where they were set.
std::vector<std::string> ignored_settings(const DaemonConfig& config);

}  // namespace earshot::daemon
