#include "earshot/sim/dataset_spec.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <map>
#include <set>

#include "earshot/io/error.hpp"
#include "earshot/io/toml_number.hpp"

namespace earshot::sim {

namespace {

class SpecReader {
 public:
  explicit SpecReader(std::filesystem::path path) : path_(std::move(path)) {}

  DatasetSpec read() {
    toml::table root;
    try {
      root = toml::parse_file(path_.string());
    } catch (const toml::parse_error& e) {
      throw io::FileError(io::quoted(path_) + ":" + std::to_string(e.source().begin.line) + ": " +
                          std::string(e.description()));
    }
    static const std::map<std::string, std::set<std::string>> known = {
        {"dataset", {"name", "seed", "clips", "clip_seconds"}},
        {"room", {"size_min", "size_max", "rt60", "absorption_jitter"}},
        {"array", {"geometry", "directivity", "height", "wall_margin"}},
        {"sources",
         {"count_weights", "distance", "elevation", "min_separation", "speech_dir", "speech_files",
          "synthetic_fraction", "voices", "variants", "flite_voices", "flite_fraction", "pitch",
          "speed", "texts", "speech_speed", "speech_shelf_db"}},
        {"noise",
         {"snr_db", "diffuse_to_fan_db", "sensor_db", "point_noises", "point_noise_db",
          "recordings"}},
        {"levels",
         {"silence_fraction", "near_silence_fraction", "near_silence_dbfs", "level_dbfs",
          "channel_mismatch_db", "clipping_fraction"}},
        {"motion",
         {"moving_fraction", "speed", "head_turn_fraction", "head_speed", "head_yaw", "update_s"}}};
    for (const auto& [section, node] : root) {
      if (section.str() == "noise" && node.is_table() &&
          node.as_table()->contains("fan_distance")) {
        fail("noise.fan_distance",
             "the robot's fan is no longer placed at random: declare it in the array "
             "geometry file ([[noise_source]] kind = \"fan\", position, jitter)",
             *node.as_table()->get("fan_distance"));
      }
      const auto it = known.find(std::string(section.str()));
      if (it == known.end() || !node.is_table()) {
        fail(std::string(section.str()),
             "unknown section (expected [dataset], [room], [array], "
             "[sources], [noise], [levels], [motion])",
             node);
      }
      for (const auto& [key, value] : *node.as_table()) {
        if (!it->second.contains(std::string(key.str()))) {
          fail(std::string(section.str()) + "." + std::string(key.str()), "unknown key", value);
        }
      }
    }
    root_ = &root;
    DatasetSpec s;
    s.name = text("dataset", "name", path_.stem().string());
    s.seed = static_cast<std::uint64_t>(integer("dataset", "seed", 1, 0, 1LL << 62));
    s.clips = static_cast<std::size_t>(
        integer("dataset", "clips", 10, 1, static_cast<long long>(kMaxClips)));
    s.clip_seconds = range("dataset", "clip_seconds", s.clip_seconds, 0.5, 600);

    s.size_min = vec3("room", "size_min", s.size_min);
    s.size_max = vec3("room", "size_max", s.size_max);
    for (int a = 0; a < 3; ++a) {
      if (s.size_min[a] > s.size_max[a]) {
        // Either may be the default (found by fuzzing: a lone size_max dereferenced the
        // absent size_min): name the one given, or both.
        const toml::node* given_min = root["room"]["size_min"].node();
        const toml::node* given_max = root["room"]["size_max"].node();
        const std::string values = " (" + std::to_string(s.size_min[a]) + " > " +
                                   std::to_string(s.size_max[a]) + " m in dimension " +
                                   std::to_string(a) + ")";
        if (given_min != nullptr) {
          fail("room.size_min", "larger than room.size_max" + values, *given_min);
        }
        fail("room.size_max", "smaller than the default room.size_min" + values,
             given_max != nullptr ? *given_max : root);
      }
    }
    s.rt60 = range("room", "rt60", s.rt60, 0.05, 3.0);
    s.absorption_jitter = number("room", "absorption_jitter", s.absorption_jitter, 0.0, 0.9);

    s.geometry = text("array", "geometry", s.geometry);
    s.directivity = text("array", "directivity", s.directivity);
    s.height = range("array", "height", s.height, 0.0, 10.0);
    s.wall_margin = number("array", "wall_margin", s.wall_margin, 0.0, 10.0);
    const double max_height = s.size_min[2];
    if (s.height.max >= max_height) {
      fail("array.height",
           "the array would not fit under the lowest ceiling (room.size_min z = " +
               std::to_string(max_height) + " m)",
           *section("array"));
    }
    for (int a = 0; a < 2; ++a) {
      if (2 * s.wall_margin >= s.size_min[a]) {
        fail("array.wall_margin", "leaves no room for the array in the smallest room",
             *section("array"));
      }
    }

    s.count_weights = numbers("sources", "count_weights", s.count_weights);
    double total = 0;
    for (double w : s.count_weights) {
      if (w < 0) fail("sources.count_weights", "weights cannot be negative", *section("sources"));
      total += w;
    }
    if (total <= 0) fail("sources.count_weights", "needs a positive weight", *section("sources"));
    s.distance = range("sources", "distance", s.distance, 0.05, 50);
    s.elevation_deg = range("sources", "elevation", s.elevation_deg, -90, 90);
    s.min_separation_deg = number("sources", "min_separation", s.min_separation_deg, 0, 90);
    const std::size_t max_sources = s.count_weights.size() - 1;
    if (max_sources > 0 && s.min_separation_deg * static_cast<double>(max_sources) >= 360) {
      fail("sources.min_separation", "too large for " + std::to_string(max_sources) + " sources",
           *section("sources"));
    }
    // Every source must fit in the smallest room: at the largest distance from an array
    // that keeps its wall margin, within half the smallest width.
    if (s.distance.min > 0.5 * std::min(s.size_min[0], s.size_min[1])) {
      fail("sources.distance",
           "the nearest allowed source (" + std::to_string(s.distance.min) +
               " m) cannot fit inside the smallest room",
           *section("sources"));
    }
    s.speech_dir = path_.parent_path() / text("sources", "speech_dir", "");
    s.speech_files = strings("sources", "speech_files", {});
    for (const std::string& f : s.speech_files) {
      if (!std::filesystem::is_regular_file(s.speech_dir / f)) {
        fail("sources.speech_files", "'" + f + "' is not in " + io::quoted(s.speech_dir),
             *section("sources"));
      }
    }
    s.synthetic_fraction = number("sources", "synthetic_fraction", s.synthetic_fraction, 0, 1);
    s.voices = strings("sources", "voices", s.voices);
    s.variants = strings("sources", "variants", {});
    s.flite_voices = strings("sources", "flite_voices", {});
    s.flite_fraction = number("sources", "flite_fraction", s.flite_fraction, 0, 1);
    if (s.flite_fraction > 0 && s.flite_voices.empty()) {
      fail("sources.flite_fraction", "asks for flite speakers, but sources.flite_voices is empty",
           *section("sources"));
    }
    s.pitch = range("sources", "pitch", s.pitch, 0, 99);
    s.speed = range("sources", "speed", s.speed, 80, 450);
    s.texts = strings("sources", "texts", {});
    s.speech_speed = range("sources", "speech_speed", s.speech_speed, 0.5, 2.0);
    s.speech_shelf_db = range("sources", "speech_shelf_db", s.speech_shelf_db, -24.0, 24.0);
    if (s.synthetic_fraction < 1 && s.speech_files.empty() && total > s.count_weights[0]) {
      fail("sources.speech_files", "empty, but synthetic_fraction < 1 asks for recorded speech",
           *section("sources"));
    }
    if (s.synthetic_fraction > 0 && (s.texts.empty() || s.voices.empty())) {
      fail("sources.texts", "synthetic speech needs texts and voices", *section("sources"));
    }

    s.snr_db = range("noise", "snr_db", s.snr_db, -30, 60);
    s.diffuse_to_fan_db = range("noise", "diffuse_to_fan_db", s.diffuse_to_fan_db, -60, 60);
    s.sensor_db = number("noise", "sensor_db", s.sensor_db, -100, 0);
    s.point_noises = static_cast<std::size_t>(integer("noise", "point_noises", 0, 0, 8));
    s.point_noise_db = range("noise", "point_noise_db", s.point_noise_db, -60, 60);
    for (const std::string& f : strings("noise", "recordings", {})) {
      const std::filesystem::path recording = path_.parent_path() / f;
      if (!std::filesystem::is_regular_file(recording)) {
        fail("noise.recordings", "no such recording " + io::quoted(recording), *section("noise"));
      }
      s.noise_recordings.push_back(recording);
    }

    s.silence_fraction = number("levels", "silence_fraction", s.silence_fraction, 0, 1);
    s.near_silence_fraction =
        number("levels", "near_silence_fraction", s.near_silence_fraction, 0, 1);
    if (s.silence_fraction + s.near_silence_fraction > 1) {
      fail("levels.near_silence_fraction", "with levels.silence_fraction, more than every clip",
           *section("levels"));
    }
    s.near_silence_dbfs = range("levels", "near_silence_dbfs", s.near_silence_dbfs, -120, -20);
    s.level_dbfs = range("levels", "level_dbfs", s.level_dbfs, -80, 0);
    s.channel_mismatch_db = number("levels", "channel_mismatch_db", s.channel_mismatch_db, 0, 6);
    s.clipping_fraction = number("levels", "clipping_fraction", s.clipping_fraction, 0, 1);
    read_motion(s);
    return s;
  }

 private:
  void read_motion(DatasetSpec& s) const {
    s.moving_fraction = number("motion", "moving_fraction", s.moving_fraction, 0, 1);
    // People walk at up to 1.5 m/s; faster is not a speaker the array is for.
    s.walk_speed = range("motion", "speed", s.walk_speed, 0.0, 1.5);
    s.head_turn_fraction = number("motion", "head_turn_fraction", s.head_turn_fraction, 0, 1);
    s.head_speed_deg_s = range("motion", "head_speed", s.head_speed_deg_s, 1.0, 360.0);
    // Pepper's HeadYaw spans +-119.5 degrees.
    s.head_yaw_deg = range("motion", "head_yaw", s.head_yaw_deg, -119.5, 119.5);
    // One impulse response per block: a walker at 1.5 m/s moves 3 cm in 20 ms.
    s.motion_update_s = number("motion", "update_s", s.motion_update_s, 0.002, 0.1);
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what,
                         const toml::node& node) const {
    throw io::FileError(io::quoted(path_) + ":" + std::to_string(node.source().begin.line) +
                        ": key '" + key + "': " + what);
  }
  const toml::node* section(const char* name) const {
    const toml::node* n = root_->get(name);
    return n ? n : root_;
  }
  const toml::node* find(const char* sec, const char* key) const {
    const toml::table* t = (*root_)[sec].as_table();
    return t ? t->get(key) : nullptr;
  }
  std::string full(const char* sec, const char* key) const { return std::string(sec) + "." + key; }

  double number(const char* sec, const char* key, double fallback, double lo, double hi) const {
    const toml::node* n = find(sec, key);
    if (!n) return fallback;
    const std::optional<double> given = io::toml_number(*n);
    if (!given) fail(full(sec, key), "expected a number", *n);
    const double v = *given;
    if (!(v >= lo && v <= hi)) {
      fail(full(sec, key),
           std::to_string(v) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) +
               "]",
           *n);
    }
    return v;
  }
  long long integer(const char* sec, const char* key, long long fallback, long long lo,
                    long long hi) const {
    const toml::node* n = find(sec, key);
    if (!n) return fallback;
    if (!n->is_integer()) fail(full(sec, key), "expected an integer", *n);
    const long long v = **n->as_integer();
    if (v < lo || v > hi) fail(full(sec, key), std::to_string(v) + " out of range", *n);
    return v;
  }
  std::string text(const char* sec, const char* key, const std::string& fallback) const {
    const toml::node* n = find(sec, key);
    if (!n) return fallback;
    if (!n->is_string()) fail(full(sec, key), "expected a string", *n);
    return **n->as_string();
  }
  std::vector<double> numbers(const char* sec, const char* key,
                              std::vector<double> fallback) const {
    const toml::node* n = find(sec, key);
    if (!n) return fallback;
    const toml::array* a = n->as_array();
    if (!a || a->empty()) fail(full(sec, key), "expected a non-empty array of numbers", *n);
    std::vector<double> out;
    for (const toml::node& e : *a) {
      const std::optional<double> v = io::toml_number(e);
      if (!v) fail(full(sec, key), "expected numbers", e);
      out.push_back(*v);
    }
    return out;
  }
  std::vector<std::string> strings(const char* sec, const char* key,
                                   std::vector<std::string> fallback) const {
    const toml::node* n = find(sec, key);
    if (!n) return fallback;
    const toml::array* a = n->as_array();
    if (!a) fail(full(sec, key), "expected an array of strings", *n);
    std::vector<std::string> out;
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(full(sec, key), "expected strings", e);
      out.push_back(**e.as_string());
    }
    return out;
  }
  Range range(const char* sec, const char* key, Range fallback, double lo, double hi) const {
    const toml::node* n = find(sec, key);
    if (!n) return fallback;
    const std::vector<double> v = numbers(sec, key, {});
    if (v.size() != 2) fail(full(sec, key), "expected [min, max]", *n);
    if (!std::isfinite(v[0]) || !std::isfinite(v[1])) {
      fail(full(sec, key), "expected finite numbers", *n);
    }
    if (v[0] > v[1]) fail(full(sec, key), "min is larger than max", *n);
    if (v[0] < lo || v[1] > hi) {
      fail(full(sec, key), "outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", *n);
    }
    return {v[0], v[1]};
  }
  std::array<double, 3> vec3(const char* sec, const char* key,
                             std::array<double, 3> fallback) const {
    const toml::node* n = find(sec, key);
    if (!n) return fallback;
    const std::vector<double> v = numbers(sec, key, {});
    if (v.size() != 3 || v[0] <= 0 || v[1] <= 0 || v[2] <= 0) {
      fail(full(sec, key), "expected [x, y, z], positive metres", *n);
    }
    return {v[0], v[1], v[2]};
  }

  std::filesystem::path path_;
  const toml::table* root_ = nullptr;
};

}  // namespace

DatasetSpec read_dataset_spec(const std::filesystem::path& path) {
  io::require_file(path, "a dataset spec (TOML)");
  return SpecReader(path).read();
}

}  // namespace earshot::sim
