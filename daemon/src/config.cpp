#include "earshot/daemon/config.hpp"

#include <toml++/toml.h>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <utility>
#include <variant>

#include "earshot/core/likelihood_average.hpp"
#include "earshot/io/dds_topics.hpp"
#include "earshot/io/error.hpp"
#include "earshot/io/localization_methods.hpp"

namespace earshot::daemon {

namespace {

// Text keys are plain strings or one of the enums they are parsed into.
using Field = std::variant<std::string DaemonConfig::*, int DaemonConfig::*, double DaemonConfig::*,
                           std::optional<double> DaemonConfig::*,
                           std::optional<int> DaemonConfig::*, bool DaemonConfig::*,
                           Precision DaemonConfig::*, std::optional<Isa> DaemonConfig::*,
                           std::optional<io::SampleFormat> DaemonConfig::*>;

bool is_text(const Field& field) {
  return !std::holds_alternative<int DaemonConfig::*>(field) &&
         !std::holds_alternative<double DaemonConfig::*>(field) &&
         !std::holds_alternative<std::optional<double> DaemonConfig::*>(field) &&
         !std::holds_alternative<std::optional<int> DaemonConfig::*>(field) &&
         !std::holds_alternative<bool DaemonConfig::*>(field);
}

bool is_integer(const Field& field) {
  return std::holds_alternative<int DaemonConfig::*>(field) ||
         std::holds_alternative<std::optional<int> DaemonConfig::*>(field);
}

// A number that may also be the text "model" (the model's own value: none here).
constexpr const char* kModelValue = "model";
bool takes_model_value(const Field& field) {
  return std::holds_alternative<std::optional<double> DaemonConfig::*>(field) ||
         std::holds_alternative<std::optional<int> DaemonConfig::*>(field);
}

// "model": the key takes the model's own value (none here).
void set_model_value(const Field& field, DaemonConfig& config) {
  if (const auto* real = std::get_if<std::optional<double> DaemonConfig::*>(&field)) {
    config.*(*real) = std::nullopt;
  } else {
    config.*std::get<std::optional<int> DaemonConfig::*>(field) = std::nullopt;
  }
}

struct Key {
  const char* section;
  const char* name;
  Field field;
  double min = 0.0;  // numbers only
  double max = 0.0;
  const char* help;
};

const std::vector<Key>& keys() {
  static const std::vector<Key> table = {
      {"capture", "device", &DaemonConfig::device, 0, 0, "ALSA capture PCM, e.g. hw:0,0"},
      {"capture", "format", &DaemonConfig::sample_format, 0, 0,
       "sample format: auto (S16_LE if offered, else S32_LE), S16_LE or S32_LE"},
      {"capture", "period_frames", &DaemonConfig::period_frames, 64, 4096,
       "frames per read (divides 4096)"},
      {"capture", "buffer_periods", &DaemonConfig::buffer_periods, 2, 64, "ALSA buffer in periods"},
      {"capture", "ring_hops", &DaemonConfig::ring_hops, 2, 1024,
       "capture ring capacity in 4096-sample hops (power of two)"},
      {"localization", "array", &DaemonConfig::array, 0, 0, "'pepper' or a geometry file"},
      {"localization", "method", &DaemonConfig::method, 0, 0, "localization method"},
      {"localization", "model", &DaemonConfig::model, 0, 0, "network model file"},
      {"localization", "noise", &DaemonConfig::noise, 0, 0, "noise-only recording (gevd-music)"},
      {"localization", "precision", &DaemonConfig::precision, 0, 0,
       "network arithmetic: int8 or float"},
      {"localization", "isa", &DaemonConfig::isa, 0, 0,
       "SIMD kernels: auto, scalar, sse41, avx2, avx512, neon or neon-dotprod"},
      {"localization", "threshold", &DaemonConfig::threshold, 0.0, 1.0,
       "detection threshold xi, or \"model\": the network model's own (else 0.5)"},
      {"localization", "min_level_dbfs", &DaemonConfig::min_level_dbfs, -200.0, 0.0,
       "level (dBFS RMS) below which frames detect nobody"},
      {"localization", "dead_channel_db", &DaemonConfig::dead_channel_db, 0.0, 200.0,
       "a microphone this many dB below the loudest is dead (0: never)"},
      {"localization", "average_frames", &DaemonConfig::average_frames, 1,
       static_cast<double>(kMaxAverageFrames),
       "frames each likelihood map is averaged over, this one and those before (1: none), "
       "or \"model\": the network model's own (else 1)"},
      {"health", "onset_s", &DaemonConfig::health_onset_s, 0.0, 60.0,
       "seconds a channel fault must last before it is reported"},
      {"health", "release_s", &DaemonConfig::health_release_s, 0.0, 600.0,
       "seconds without the fault before it is reported over"},
      {"health", "clip_fraction", &DaemonConfig::health_clip_fraction, 1e-6, 1.0,
       "fraction of a channel's samples at full scale that is clipping"},
      {"tracking", "enabled", &DaemonConfig::tracking, 0, 0,
       "publish speakers as tracks with identities (false: each frame's raw peaks)"},
      {"tracking", "report_coasting", &DaemonConfig::tracking_report_coasting, 0, 0,
       "also publish tracks in a pause (state 'coasting'): true or false"},
      {"tracking", "silence_s", &DaemonConfig::tracking_silence_s, 0.1, 3600.0,
       "seconds without a peak after which a speaker's track is deleted"},
      {"tracking", "confirm_hits", &DaemonConfig::tracking_confirm_hits, 1, 100,
       "frames a new speaker must be heard in before it is published"},
      {"tracking", "confirm_frames", &DaemonConfig::tracking_confirm_frames, 1, 100,
       "... among this many frames from its first peak on"},
      {"tracking", "gate_deg", &DaemonConfig::tracking_gate_deg, 1.0, 180.0,
       "largest distance (degrees) of a peak from a track's prediction that can be its"},
      {"tracking", "min_separation_deg", &DaemonConfig::tracking_min_separation_deg, 0.0, 180.0,
       "a peak closer than this to a speaker starts no new track"},
      {"tracking", "measurement_sigma_deg", &DaemonConfig::tracking_measurement_sigma_deg, 0.1,
       90.0, "scatter (degrees) of peaks about the true azimuth"},
      {"tracking", "acceleration_sigma_deg_s2", &DaemonConfig::tracking_acceleration_sigma_deg_s2,
       0.1, 10000.0, "how fast (deg/s^2) a speaker's angular velocity may change"},
      {"output", "frame_id", &DaemonConfig::frame_id, 0, 0,
       "frame_id of messages in the array's (head's) frame"},
      {"output", "frame", &DaemonConfig::frame, 0, 0,
       "azimuths in the 'head' frame (the array's) or the robot's 'base' (joint states)"},
      {"output", "base_frame_id", &DaemonConfig::base_frame_id, 0, 0,
       "frame_id of detections in the base frame"},
      {"output", "topic_prefix", &DaemonConfig::topic_prefix, 0, 0, "DDS topic prefix"},
      {"output", "dds", &DaemonConfig::dds, 0, 0, "publish on DDS: true or false"},
      {"output", "domain_id", &DaemonConfig::domain_id, -1, 230,
       "DDS domain (-1: Cyclone's default, from CYCLONEDDS_URI or 0)"},
      {"output", "qos_depth", &DaemonConfig::qos_depth, 1, 1000,
       "history depth of the detections writer"},
      {"output", "likelihood", &DaemonConfig::likelihood, 0, 0,
       "also publish the 360-bin likelihood map: true or false"},
      {"joints", "topic", &DaemonConfig::joints_topic, 0, 0,
       "ROS topic of the head's sensor_msgs/JointState (output.frame = base)"},
      {"joints", "yaw", &DaemonConfig::joints_yaw, 0, 0, "name of the head's yaw joint"},
      {"joints", "pitch", &DaemonConfig::joints_pitch, 0, 0,
       "name of the head's pitch joint (empty: the head does not pitch)"},
      {"joints", "max_age_s", &DaemonConfig::joints_max_age_s, 0.01, 10.0,
       "newest joint state this old or gaps this long: azimuths fall back to the head frame"},
      {"realtime", "capture_priority", &DaemonConfig::capture_priority, 0, 99,
       "SCHED_FIFO priority of the capture thread (0: normal)"},
      {"realtime", "worker_priority", &DaemonConfig::worker_priority, 0, 99,
       "SCHED_FIFO priority of the worker thread (0: normal)"},
      {"realtime", "lock_memory", &DaemonConfig::lock_memory, 0, 0,
       "lock all memory (mlockall) in live capture: true or false"},
      {"realtime", "capture_cpu", &DaemonConfig::capture_cpu, -1, 1023,
       "CPU of the capture thread (-1: any)"},
      {"realtime", "worker_cpu", &DaemonConfig::worker_cpu, -1, 1023,
       "CPU of the worker thread (-1: any)"},
  };
  return table;
}

std::string full_name(const Key& key) { return std::string(key.section) + "." + key.name; }

std::string range_text(const Key& key) {
  const bool integer = is_integer(key.field);
  auto number = [&](double v) {
    return integer ? std::to_string(static_cast<long long>(v)) : std::to_string(v);
  };
  return "[" + number(key.min) + ", " + number(key.max) + "]";
}

// Sets one text key (parsed into its enum where it has one); `where` prefixes every message.
void set_text(const Key& key, const std::string& value, DaemonConfig& config,
              const std::string& where) {
  const std::string name = where + "key '" + full_name(key) + "': ";
  if (const auto* precision = std::get_if<Precision DaemonConfig::*>(&key.field)) {
    if (value != "int8" && value != "float") {
      throw ConfigError(name + "precision '" + value + "', expected int8 or float");
    }
    config.*(*precision) = precision_from_string(value);
    return;
  }
  if (const auto* isa = std::get_if<std::optional<Isa> DaemonConfig::*>(&key.field)) {
    try {
      config.*(*isa) =
          value == "auto" ? std::nullopt : std::optional(usable_isa_from_string(value));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(name + e.what());
    }
    return;
  }
  if (const auto* format =
          std::get_if<std::optional<io::SampleFormat> DaemonConfig::*>(&key.field)) {
    if (value == "auto") {
      config.*(*format) = std::nullopt;
    } else if (value == "S16_LE") {
      config.*(*format) = io::SampleFormat::s16_le;
    } else if (value == "S32_LE") {
      config.*(*format) = io::SampleFormat::s32_le;
    } else {
      throw ConfigError(name + "format '" + value + "', expected auto, S16_LE or S32_LE");
    }
    return;
  }
  const auto member = std::get<std::string DaemonConfig::*>(key.field);
  if (member == &DaemonConfig::frame && value != "head" && value != "base") {
    throw ConfigError(name + "frame '" + value + "', expected head or base");
  }
  if (member == &DaemonConfig::method && !io::is_method_name(value)) {
    std::string list;
    for (const std::string& n : io::method_names()) list += (list.empty() ? "" : ", ") + n;
    throw ConfigError(name + "method '" + value + "', expected one of " + list);
  }
  config.*member = value;
}

void set_real(const Key& key, double value, DaemonConfig& config, const std::string& where) {
  if (is_integer(key.field)) {
    throw ConfigError(where + "key '" + full_name(key) + "': expected an integer" +
                      (takes_model_value(key.field) ? " or \"model\"" : ""));
  }
  if (!std::isfinite(value) || value < key.min || value > key.max) {
    throw ConfigError(where + "key '" + full_name(key) + "': " + std::to_string(value) +
                      " out of range " + range_text(key));
  }
  if (const auto* optional = std::get_if<std::optional<double> DaemonConfig::*>(&key.field)) {
    config.*(*optional) = value;
  } else {
    config.*std::get<double DaemonConfig::*>(key.field) = value;
  }
}

// Kept as an integer until range-checked, so that the message quotes the value given
// (through a double, 2^63 - 1 came back as -2^63).
void set_integer(const Key& key, long long value, DaemonConfig& config, const std::string& where) {
  if (!is_integer(key.field)) {
    set_real(key, static_cast<double>(value), config, where);
    return;
  }
  if (static_cast<double>(value) < key.min || static_cast<double>(value) > key.max) {
    throw ConfigError(where + "key '" + full_name(key) + "': " + std::to_string(value) +
                      " out of range " + range_text(key));
  }
  if (const auto* int_member = std::get_if<int DaemonConfig::*>(&key.field)) {
    config.*(*int_member) = static_cast<int>(value);
  } else {
    config.*std::get<std::optional<int> DaemonConfig::*>(key.field) = static_cast<int>(value);
  }
}

const Key* find_key(std::string_view section, std::string_view name) {
  for (const Key& key : keys()) {
    if (section == key.section && name == key.name) return &key;
  }
  return nullptr;
}

std::string known_keys_text() {
  std::string text;
  for (const std::string& k : config_keys()) text += (text.empty() ? "" : ", ") + k;
  return text;
}

}  // namespace

const std::vector<std::string>& config_keys() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const Key& key : keys()) v.push_back(full_name(key));
    return v;
  }();
  return names;
}

void load_config_file(const std::filesystem::path& path, DaemonConfig& config) {
  const std::string file = "'" + path.string() + "'";
  // toml++ reads a directory as an empty file: the daemon would run on the defaults.
  try {
    io::require_file(path, "a TOML configuration file");
  } catch (const io::FileError& e) {
    throw ConfigError(e.what());
  }
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(file + ":" + std::to_string(e.source().begin.line) + ": " +
                      std::string(e.description()));
  }
  for (const auto& [section, node] : root) {
    const std::string where_section = file + ":" + std::to_string(node.source().begin.line) + ": ";
    const toml::table* table = node.as_table();
    if (table == nullptr) {
      throw ConfigError(where_section + "'" + std::string(section.str()) +
                        "' is not a [section]; known keys: " + known_keys_text());
    }
    for (const auto& [name, value] : *table) {
      const std::string where = file + ":" + std::to_string(value.source().begin.line) + ": ";
      const Key* key = find_key(section.str(), name.str());
      if (key == nullptr) {
        throw ConfigError(where + "key '" + std::string(section.str()) + "." +
                          std::string(name.str()) +
                          "': unknown key; known keys: " + known_keys_text());
      }
      if (const auto* flag = std::get_if<bool DaemonConfig::*>(&key->field)) {
        if (!value.is_boolean()) {
          throw ConfigError(where + "key '" + full_name(*key) + "': expected true or false");
        }
        config.*(*flag) = **value.as_boolean();
      } else if (is_text(key->field)) {
        if (!value.is_string()) {
          throw ConfigError(where + "key '" + full_name(*key) + "': expected a string");
        }
        set_text(*key, **value.as_string(), config, where);
      } else if (takes_model_value(key->field) && value.is_string()) {
        if (**value.as_string() != kModelValue) {
          throw ConfigError(where + "key '" + full_name(*key) + "': '" + **value.as_string() +
                            "', expected a number or \"model\"");
        }
        set_model_value(key->field, config);
      } else if (value.is_integer()) {
        set_integer(*key, **value.as_integer(), config, where);
      } else if (value.is_floating_point()) {
        set_real(*key, **value.as_floating_point(), config, where);
      } else {
        throw ConfigError(where + "key '" + full_name(*key) + "': expected a number" +
                          (takes_model_value(key->field) ? " or \"model\"" : ""));
      }
      config.given_at[full_name(*key)] = file + ":" + std::to_string(value.source().begin.line);
    }
  }
}

void ConfigOverrides::add_to(CLI::App& app) {
  values_.assign(keys().size(), std::nullopt);
  for (std::size_t k = 0; k < keys().size(); ++k) {
    app.add_option("--" + full_name(keys()[k]), values_[k], keys()[k].help)
        ->group("Configuration (overrides the file)");
  }
}

void ConfigOverrides::apply(DaemonConfig& config) const {
  for (std::size_t k = 0; k < values_.size(); ++k) {
    if (!values_[k]) continue;
    const Key& key = keys()[k];
    const std::string& text = *values_[k];
    const std::string where = "--" + full_name(key) + ": ";
    config.given_at[full_name(key)] = "--" + full_name(key);
    if (is_text(key.field)) {
      set_text(key, text, config, where);
      continue;
    }
    if (const auto* flag = std::get_if<bool DaemonConfig::*>(&key.field)) {
      if (text != "true" && text != "false") {
        throw ConfigError(where + "key '" + full_name(key) + "': '" + text +
                          "', expected true or false");
      }
      config.*(*flag) = text == "true";
      continue;
    }
    if (takes_model_value(key.field) && text == kModelValue) {
      set_model_value(key.field, config);
      continue;
    }
    long long integer = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), integer);
    if (ec == std::errc() && end == text.data() + text.size()) {
      set_integer(key, integer, config, where);
      continue;
    }
    try {
      std::size_t used = 0;
      const double value = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
      set_real(key, value, config, where);
    } catch (const std::logic_error&) {
      throw ConfigError(where + "key '" + full_name(key) + "': '" + text + "' is not a number" +
                        (takes_model_value(key.field) ? " or \"model\"" : ""));
    }
  }
}

namespace {

// "'FILE':LINE: key 'k'" or "--k: key 'k'" (or "key 'k'" for a default), as the messages
// of load_config_file start.
std::string key_where(const DaemonConfig& config, const std::string& key) {
  const auto it = config.given_at.find(key);
  return (it == config.given_at.end() ? "" : it->second + ": ") + "key '" + key + "'";
}

}  // namespace

TrackerOptions DaemonConfig::tracker_options() const {
  TrackerOptions t;
  t.report_coasting = tracking_report_coasting;
  t.silence_s = tracking_silence_s;
  t.confirm_hits = static_cast<std::size_t>(tracking_confirm_hits);
  t.confirm_frames = static_cast<std::size_t>(tracking_confirm_frames);
  t.gate_deg = tracking_gate_deg;
  t.min_separation_deg = tracking_min_separation_deg;
  t.measurement_sigma_deg = tracking_measurement_sigma_deg;
  t.acceleration_sigma_deg_s2 = tracking_acceleration_sigma_deg_s2;
  return t;
}

void validate(const DaemonConfig& config) {
  if (4096 % config.period_frames != 0) {
    throw ConfigError(key_where(config, "capture.period_frames") + ": " +
                      std::to_string(config.period_frames) +
                      " does not divide the 4096-sample hop (use 256, 512, 1024, 2048 or 4096)");
  }
  if ((config.ring_hops & (config.ring_hops - 1)) != 0) {
    throw ConfigError(key_where(config, "capture.ring_hops") + ": " +
                      std::to_string(config.ring_hops) + " is not a power of two");
  }
  if (!io::is_valid_topic_prefix(config.topic_prefix)) {
    throw ConfigError(key_where(config, "output.topic_prefix") + ": '" + config.topic_prefix +
                      "' " + io::kTopicPrefixRule);
  }
  if (config.frame == "base" && !config.dds) {
    throw ConfigError(key_where(config, "output.frame") +
                      ": the base frame needs the head's joint states, which come over DDS (" +
                      key_where(config, "output.dds") + " is false)");
  }
  if (config.frame == "base" && !io::is_valid_topic_prefix(config.joints_topic)) {
    throw ConfigError(key_where(config, "joints.topic") + ": '" + config.joints_topic + "' " +
                      io::kTopicPrefixRule);
  }
  if (config.frame == "base" && config.joints_yaw.empty()) {
    throw ConfigError(key_where(config, "joints.yaw") +
                      ": empty; the base frame needs the head's yaw joint");
  }
  if (config.tracking && config.tracking_confirm_hits > config.tracking_confirm_frames) {
    throw ConfigError(key_where(config, "tracking.confirm_hits") + ": " +
                      std::to_string(config.tracking_confirm_hits) + " frames cannot be found in " +
                      std::to_string(config.tracking_confirm_frames) + " (" +
                      key_where(config, "tracking.confirm_frames") +
                      "): no speaker could ever be confirmed");
  }
  if (config.method == "gevd-music" && config.noise.empty()) {
    throw ConfigError(key_where(config, "localization.method") +
                      ": gevd-music needs a noise-only recording: set key 'localization.noise'");
  }
}

std::vector<std::string> ignored_settings(const DaemonConfig& config) {
  std::vector<std::string> warnings;
  // A key counts when it was given a value other than its default: the shipped
  // configuration file spells out every default, and must not warn about itself.
  const auto given = [&](const char* key, bool is_default) {
    return config.given_at.count(key) > 0 && !is_default;
  };
  const std::string method = "method '" + config.method + "'";
  if (given("localization.noise", config.noise.empty()) && config.method != "gevd-music") {
    warnings.push_back(key_where(config, "localization.noise") + " is ignored: " + method +
                       " uses no noise recording (only gevd-music does)");
  }
  if (!io::is_network_method(config.method)) {
    const std::pair<const char*, bool> keys[] = {
        {"localization.model", config.model.empty()},
        {"localization.precision", config.precision == Precision::int8}};
    for (const auto& [key, is_default] : keys) {
      if (given(key, is_default)) {
        warnings.push_back(key_where(config, key) + " is ignored: " + method +
                           " is not a network (tsnn, cnn, mlp)");
      }
    }
  }
  if (config.frame != "base") {
    const DaemonConfig defaults;
    const std::pair<const char*, bool> keys[] = {
        {"output.base_frame_id", config.base_frame_id == defaults.base_frame_id},
        {"joints.topic", config.joints_topic == defaults.joints_topic},
        {"joints.yaw", config.joints_yaw == defaults.joints_yaw},
        {"joints.pitch", config.joints_pitch == defaults.joints_pitch},
        {"joints.max_age_s", config.joints_max_age_s == defaults.joints_max_age_s}};
    for (const auto& [key, is_default] : keys) {
      if (given(key, is_default)) {
        warnings.push_back(key_where(config, key) +
                           " is ignored: output.frame is 'head' (joint states are read only "
                           "for the base frame)");
      }
    }
  }
  return warnings;
}

}  // namespace earshot::daemon
