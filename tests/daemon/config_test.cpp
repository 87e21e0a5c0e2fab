#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "earshot/daemon/config.hpp"
#include "support/test_support.hpp"

namespace earshot::daemon {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& toml_text) {
  testing::TempDir dir;
  testing::write_text(dir / "d.toml", toml_text);
  DaemonConfig config;
  try {
    load_config_file(dir / "d.toml", config);
    validate(config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// `--KEY VALUE` on the command line, applied over `config`: the ConfigError's message, or
// "(no error)".
std::string override_error(DaemonConfig& config, const std::string& key, const std::string& value) {
  CLI::App app;
  ConfigOverrides overrides;
  overrides.add_to(app);
  app.parse(std::vector<std::string>{value, "--" + key});  // CLI11 takes them reversed
  try {
    overrides.apply(config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DaemonConfig, ShippedFileHoldsTheDefaults) {
  DaemonConfig config;
  config.device = "changed";
  config.threshold = 0.9;
  load_config_file(testing::source_tree("systemd/earshotd.toml"), config);
  const DaemonConfig defaults;
  EXPECT_EQ(config.device, defaults.device);
  EXPECT_EQ(config.sample_format, defaults.sample_format);
  EXPECT_EQ(config.period_frames, defaults.period_frames);
  EXPECT_EQ(config.buffer_periods, defaults.buffer_periods);
  EXPECT_EQ(config.ring_hops, defaults.ring_hops);
  EXPECT_EQ(config.array, defaults.array);
  EXPECT_EQ(config.method, defaults.method);
  EXPECT_EQ(config.threshold, defaults.threshold);
  EXPECT_EQ(config.frame_id, defaults.frame_id);
  EXPECT_EQ(config.dds, defaults.dds);
  EXPECT_EQ(config.domain_id, defaults.domain_id);
  EXPECT_EQ(config.qos_depth, defaults.qos_depth);
  EXPECT_EQ(config.likelihood, defaults.likelihood);
  EXPECT_EQ(config.capture_priority, defaults.capture_priority);
  EXPECT_EQ(config.worker_cpu, defaults.worker_cpu);
  EXPECT_EQ(config.lock_memory, defaults.lock_memory);
  EXPECT_EQ(config.precision, defaults.precision);
  EXPECT_EQ(config.isa, defaults.isa);
  EXPECT_EQ(config.min_level_dbfs, defaults.min_level_dbfs);
  EXPECT_EQ(config.dead_channel_db, defaults.dead_channel_db);
  EXPECT_EQ(config.average_frames, defaults.average_frames);
  EXPECT_EQ(config.health_onset_s, defaults.health_onset_s);
  EXPECT_EQ(config.health_release_s, defaults.health_release_s);
  EXPECT_EQ(config.health_clip_fraction, defaults.health_clip_fraction);
  EXPECT_EQ(config.tracking, defaults.tracking);
  EXPECT_EQ(config.tracking_report_coasting, defaults.tracking_report_coasting);
  EXPECT_EQ(config.tracking_silence_s, defaults.tracking_silence_s);
  EXPECT_EQ(config.tracking_confirm_hits, defaults.tracking_confirm_hits);
  EXPECT_EQ(config.tracking_confirm_frames, defaults.tracking_confirm_frames);
  EXPECT_EQ(config.tracking_gate_deg, defaults.tracking_gate_deg);
  EXPECT_EQ(config.tracking_min_separation_deg, defaults.tracking_min_separation_deg);
  EXPECT_EQ(config.tracking_measurement_sigma_deg, defaults.tracking_measurement_sigma_deg);
  EXPECT_EQ(config.tracking_acceleration_sigma_deg_s2, defaults.tracking_acceleration_sigma_deg_s2);
  EXPECT_EQ(config.frame, defaults.frame);
  EXPECT_EQ(config.base_frame_id, defaults.base_frame_id);
  EXPECT_EQ(config.joints_topic, defaults.joints_topic);
  EXPECT_EQ(config.joints_yaw, defaults.joints_yaw);
  EXPECT_EQ(config.joints_pitch, defaults.joints_pitch);
  EXPECT_EQ(config.joints_max_age_s, defaults.joints_max_age_s);
  EXPECT_EQ(config_keys().size(), 44u);
}

TEST(DaemonConfig, TheBaseFrameNeedsDdsAndAUsableJointTopic) {
  EXPECT_THAT(error_of("[output]\nframe = 'robot'\n"),
              HasSubstr(":2: key 'output.frame': frame 'robot', expected head or base"));
  EXPECT_EQ(error_of("[output]\nframe = 'base'\n"), "(no error)");
  const std::string no_dds = error_of("[output]\nframe = 'base'\ndds = false\n");
  EXPECT_THAT(no_dds, HasSubstr(":2: key 'output.frame': the base frame needs the head's joint "
                                "states, which come over DDS"));
  EXPECT_THAT(no_dds, HasSubstr(":3: key 'output.dds' is false"));
  EXPECT_THAT(error_of("[output]\nframe = 'base'\n[joints]\ntopic = '/joint_states'\n"),
              HasSubstr(":4: key 'joints.topic': '/joint_states' is not a ROS 2 name"));
  EXPECT_THAT(error_of("[output]\nframe = 'base'\n[joints]\nyaw = ''\n"),
              HasSubstr(":4: key 'joints.yaw': empty"));
  EXPECT_THAT(error_of("[joints]\nmax_age_s = 0.0\n"),
              HasSubstr("key 'joints.max_age_s': 0.000000 out of range [0.010000, 10.000000]"));
}

TEST(DaemonConfig, JointSettingsAreWarnedAboutInTheHeadFrame) {
  testing::TempDir dir;
  testing::write_text(dir / "d.toml", "[joints]\nyaw = 'NeckYaw'\npitch = ''\n");
  DaemonConfig config;
  load_config_file(dir / "d.toml", config);
  const std::vector<std::string> warnings = ignored_settings(config);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_THAT(warnings[0], HasSubstr("d.toml':2: key 'joints.yaw' is ignored: output.frame is "
                                     "'head'"));
  EXPECT_THAT(warnings[1], HasSubstr("d.toml':3: key 'joints.pitch' is ignored"));
  config.frame = "base";
  EXPECT_EQ(ignored_settings(config), std::vector<std::string>{});
}

TEST(DaemonConfig, TrackingKeysAreCheckedAndAConfirmationThatCannotHappenIsRefused) {
  EXPECT_THAT(error_of("[tracking]\nsilence_s = 0.0\n"),
              HasSubstr("key 'tracking.silence_s': 0.000000 out of range"));
  EXPECT_THAT(error_of("[tracking]\nconfirm_hits = 1.5\n"), HasSubstr("tracking.confirm_hits"));
  // Five hits cannot be found among the default 4 frames.
  const std::string error = error_of("[tracking]\nconfirm_hits = 5\n");
  EXPECT_THAT(error, HasSubstr(":2: key 'tracking.confirm_hits': 5 frames cannot be found in 3"));
  EXPECT_THAT(error, HasSubstr("key 'tracking.confirm_frames'"));
  EXPECT_EQ(error_of("[tracking]\nconfirm_hits = 5\nconfirm_frames = 6\n"), "(no error)");
  // ... unless tracking is off.
  EXPECT_EQ(error_of("[tracking]\nenabled = false\nconfirm_hits = 5\n"), "(no error)");
  const DaemonConfig defaults;
  const TrackerOptions t = defaults.tracker_options();
  EXPECT_EQ(t.confirm_hits, 2u);
  EXPECT_EQ(t.silence_s, TrackerOptions{}.silence_s);
  EXPECT_EQ(tracker_options_error(t), nullptr);
}

TEST(DaemonConfig, PrecisionAndIsaAreChecked) {
  EXPECT_THAT(error_of("[localization]\nprecision = 'int4'\n"),
              HasSubstr("key 'localization.precision': precision 'int4', expected int8 or float"));
  EXPECT_THAT(error_of("[localization]\nisa = 'avx3'\n"),
              HasSubstr("key 'localization.isa': unknown instruction set 'avx3'"));
#if defined(__x86_64__) || defined(__i386__)
  EXPECT_THAT(error_of("[localization]\nisa = 'neon'\n"),
              HasSubstr("instruction set 'neon' is not compiled into this build"));
#endif
}

TEST(DaemonConfig, ErrorsNameTheKeyAndLine) {
  EXPECT_THAT(error_of("[capture]\ndevcie = 'hw:0'\n"),
              HasSubstr("d.toml':2: key 'capture.devcie': unknown key"));
  EXPECT_THAT(error_of("[sound]\ndevice = 'hw:0'\n"), HasSubstr("key 'sound.device': unknown key"));
  EXPECT_THAT(error_of("device = 'hw:0'\n"), HasSubstr("'device' is not a [section]"));
  EXPECT_THAT(error_of("[capture]\nperiod_frames = 10\n"),
              HasSubstr("d.toml':2: key 'capture.period_frames': 10 out of range [64, 4096]"));
  // Cross-key checks come after the whole file is read, and still name the file and line.
  EXPECT_THAT(error_of("[capture]\ndevice = 'x'\nperiod_frames = 1000\n"),
              HasSubstr("d.toml':3: key 'capture.period_frames': 1000 does not divide the "
                        "4096-sample hop"));
  EXPECT_THAT(error_of("[capture]\nperiod_frames = 'many'\n"),
              HasSubstr("key 'capture.period_frames': expected a number"));
  EXPECT_THAT(error_of("[capture]\nperiod_frames = 1024.5\n"), HasSubstr("expected an integer"));
  EXPECT_THAT(error_of("[capture]\nring_hops = 6\n"),
              HasSubstr("d.toml':2: key 'capture.ring_hops': 6 is not a power of two"));
  EXPECT_THAT(error_of("[output]\ntopic_prefix = '/robot/'\n"),
              HasSubstr("d.toml':2: key 'output.topic_prefix': '/robot/' is not a ROS 2 name"));
  EXPECT_EQ(error_of("[output]\ntopic_prefix = 'pepper/ssl'\n"), "(no error)");
  EXPECT_THAT(error_of("[realtime]\nlock_memory = 1\n"),
              HasSubstr("key 'realtime.lock_memory': expected true or false"));
  EXPECT_THAT(error_of("[capture]\nformat = 'S24_3LE'\n"),
              HasSubstr("key 'capture.format': format 'S24_3LE', expected auto, S16_LE or S32_LE"));
  EXPECT_THAT(error_of("[localization]\nthreshold = 1.5\n"),
              HasSubstr("key 'localization.threshold': 1.500000 out of range"));
  EXPECT_THAT(error_of("[localization]\nmethod = 'magic'\n"),
              HasSubstr("key 'localization.method': method 'magic', expected one of srp-phat"));
  EXPECT_THAT(error_of("[localization]\nmethod = 'gevd-music'\n"),
              HasSubstr("d.toml':2: key 'localization.method': gevd-music needs a noise-only "
                        "recording: set key 'localization.noise'"));
  EXPECT_THAT(error_of("[localization]\naverage_frames = 0\n"),
              HasSubstr("d.toml':2: key 'localization.average_frames': 0 out of range [1, 16]"));
  EXPECT_THAT(error_of("[localization]\naverage_frames = 2.5\n"), HasSubstr("expected an integer"));
  EXPECT_EQ(error_of("[localization]\naverage_frames = 16\n"), "(no error)");
  EXPECT_THAT(error_of("[capture\n"), HasSubstr("d.toml':1: "));
  EXPECT_EQ(error_of("[localization]\nthreshold = 0\n"), "(no error)");  // an integer for a float
  // The value as given, not as it comes back through a double (it was -2^63).
  EXPECT_THAT(error_of("[capture]\nring_hops = 9223372036854775807\n"),
              HasSubstr("key 'capture.ring_hops': 9223372036854775807 out of range"));
  EXPECT_THAT(error_of("[capture]\nring_hops = -9223372036854775808\n"),
              HasSubstr("key 'capture.ring_hops': -9223372036854775808 out of range"));
  EXPECT_THAT(error_of("[localization]\nthreshold = nan\n"),
              HasSubstr("key 'localization.threshold': nan out of range"));
}

// Keys the chosen method does not use are warned about, naming where they were set
// (before, `--localization.noise MISSING` was silently ignored by SRP-PHAT).
TEST(DaemonConfig, KeysTheMethodIgnoresAreWarnedAbout) {
  testing::TempDir dir;
  testing::write_text(
      dir / "d.toml",
      "[localization]\nmethod = 'srp-phat'\nmodel = 'x.eshm'\nprecision = 'float'\n");
  DaemonConfig config;
  load_config_file(dir / "d.toml", config);
  CLI::App app;
  ConfigOverrides overrides;
  overrides.add_to(app);
  const char* argv[] = {"earshotd", "--localization.noise", "MISSING.wav"};
  app.parse(3, argv);
  overrides.apply(config);
  validate(config);
  const std::vector<std::string> warnings = ignored_settings(config);
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_EQ(warnings[0],
            "--localization.noise: key 'localization.noise' is ignored: method 'srp-phat' uses "
            "no noise recording (only gevd-music does)");
  EXPECT_THAT(warnings[1], HasSubstr("d.toml':3: key 'localization.model' is ignored: method "
                                     "'srp-phat' is not a network"));
  EXPECT_THAT(warnings[2], HasSubstr("d.toml':4: key 'localization.precision' is ignored"));
  // The same keys with a method that uses them: no warning.
  config.method = "gevd-music";
  EXPECT_EQ(ignored_settings(config).size(), 2u);  // model, precision: still not a network
  config.method = "tsnn";
  EXPECT_EQ(ignored_settings(config).size(), 1u);  // noise only
}

TEST(DaemonConfig, TheShippedConfigurationWarnsAboutNothing) {
  // systemd/earshotd.toml spells out every default (noise = "", precision = "int8"):
  // a default is not a setting the method ignores, whichever method is chosen.
  for (const char* method : {"tsnn", "srp-phat", "gevd-music"}) {
    DaemonConfig config;
    load_config_file(EARSHOT_SOURCE_DIR "/systemd/earshotd.toml", config);
    config.method = method;
    EXPECT_EQ(ignored_settings(config), std::vector<std::string>{}) << method;
  }
}

TEST(DaemonConfig, ADirectoryIsNotAConfigurationFile) {
  testing::TempDir dir;
  DaemonConfig config;
  try {
    load_config_file(dir.path(), config);
    FAIL() << "a directory was read as a configuration";
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("'" + dir.path().string() + "': is a directory, expected a TOML"));
  }
}

TEST(DaemonConfig, TheThresholdIsANumberOrTheModels) {
  // "model" (the shipped file's value and the default) leaves it to the model file.
  EXPECT_FALSE(DaemonConfig{}.threshold.has_value());
  DaemonConfig config;
  config.threshold = 0.3;
  testing::TempDir dir;
  const std::filesystem::path file = dir / "threshold.toml";
  testing::write_text(file, "[localization]\nthreshold = \"model\"\n");
  load_config_file(file, config);
  EXPECT_FALSE(config.threshold.has_value());
  testing::write_text(file, "[localization]\nthreshold = 0.35\n");
  load_config_file(file, config);
  EXPECT_EQ(config.threshold, std::optional<double>(0.35));
  EXPECT_THAT(error_of("[localization]\nthreshold = \"modle\"\n"),
              HasSubstr("key 'localization.threshold': 'modle', expected a number or \"model\""));
  EXPECT_THAT(error_of("[localization]\nthreshold = true\n"),
              HasSubstr("key 'localization.threshold': expected a number or \"model\""));

  config.threshold = 0.3;
  EXPECT_EQ(override_error(config, "localization.threshold", "model"), "(no error)");
  EXPECT_FALSE(config.threshold.has_value());
  EXPECT_THAT(override_error(config, "localization.threshold", "half"),
              HasSubstr("'half' is not a number or \"model\""));
}

TEST(DaemonConfig, TheAverageFramesAreAWholeNumberOrTheModels) {
  // "model" (the default) takes the frames the model's threshold was chosen for.
  EXPECT_FALSE(DaemonConfig{}.average_frames.has_value());
  DaemonConfig config;
  testing::TempDir dir;
  const std::filesystem::path file = dir / "average.toml";
  testing::write_text(file, "[localization]\naverage_frames = 4\n");
  load_config_file(file, config);
  EXPECT_EQ(config.average_frames, std::optional<int>(4));
  testing::write_text(file, "[localization]\naverage_frames = \"model\"\n");
  load_config_file(file, config);
  EXPECT_FALSE(config.average_frames.has_value());
  EXPECT_THAT(error_of("[localization]\naverage_frames = \"three\"\n"),
              HasSubstr("key 'localization.average_frames': 'three', expected a number or "
                        "\"model\""));
  EXPECT_THAT(error_of("[localization]\naverage_frames = 3.0\n"),
              HasSubstr("key 'localization.average_frames': expected an integer or \"model\""));
  EXPECT_THAT(error_of("[localization]\naverage_frames = 17\n"),
              HasSubstr("key 'localization.average_frames': 17 out of range [1, 16]"));

  for (const auto& [given, expected] :
       std::vector<std::pair<std::string, std::optional<int>>>{{"2", 2}, {"model", std::nullopt}}) {
    config.average_frames = 5;
    EXPECT_EQ(override_error(config, "localization.average_frames", given), "(no error)");
    EXPECT_EQ(config.average_frames, expected) << given;
  }
  EXPECT_THAT(override_error(config, "localization.average_frames", "2.5"),
              HasSubstr("expected an integer or \"model\""));
}

TEST(DaemonConfig, CommandLineOverridesEveryKey) {
  CLI::App app;
  ConfigOverrides overrides;
  overrides.add_to(app);
  for (const std::string& key : config_keys()) {
    EXPECT_NE(app.get_option_no_throw("--" + key), nullptr) << key;
  }
  app.parse(std::vector<std::string>{"0.25", "--localization.threshold", "hw:1",
                                     "--capture.device"});  // CLI11 takes them reversed
  DaemonConfig config;
  overrides.apply(config);
  EXPECT_EQ(config.device, "hw:1");
  EXPECT_TRUE(config.lock_memory);
  ASSERT_TRUE(config.threshold.has_value());
  EXPECT_DOUBLE_EQ(*config.threshold, 0.25);

  EXPECT_THAT(
      override_error(config, "realtime.worker_priority", "lots"),
      HasSubstr(
          "--realtime.worker_priority: key 'realtime.worker_priority': 'lots' is not a number"));
}

}  // namespace
}  // namespace earshot::daemon
