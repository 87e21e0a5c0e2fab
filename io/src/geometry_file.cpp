#include "earshot/io/geometry_file.hpp"

#include <toml++/toml.h>
#include <optional>
#include <stdexcept>
#include <vector>

#include "earshot/io/toml_number.hpp"

namespace earshot::io {

namespace {

class GeometryParser {
 public:
  explicit GeometryParser(const std::filesystem::path& path) : path_(path) {}

  ArrayGeometry parse() {
    toml::table root;
    try {
      root = toml::parse_file(path_.string());
    } catch (const toml::parse_error& e) {
      throw FileError(where(e.source().begin.line) + ": " + std::string(e.description()));
    }
    for (const auto& [key, node] : root) {
      if (key.str() != "name" && key.str() != "microphones" && key.str() != "noise_source") {
        fail(key.str(), "unknown key (expected 'name', [[microphones]] and [[noise_source]])",
             node);
      }
    }
    std::string name = path_.stem().string();
    if (const toml::node* node = root.get("name")) {
      if (!node->is_string()) fail("name", "expected a string", *node);
      name = **node->as_string();
    }
    const toml::array* mics = root["microphones"].as_array();
    if (mics == nullptr || mics->empty()) {
      throw FileError(quoted(path_) +
                      ": key 'microphones': expected one [[microphones]] table per "
                      "channel, found none");
    }
    std::vector<Microphone> microphones;
    for (std::size_t m = 0; m < mics->size(); ++m) {
      const std::string prefix = "microphones[" + std::to_string(m) + "]";
      const toml::table* table = (*mics)[m].as_table();
      if (table == nullptr) fail(prefix, "expected a table", (*mics)[m]);
      for (const auto& [key, node] : *table) {
        if (key.str() != "position" && key.str() != "look") {
          fail(prefix + "." + std::string(key.str()), "unknown key (expected 'position', 'look')",
               node);
        }
      }
      Microphone mic;
      const toml::node* position = table->get("position");
      if (position == nullptr) {
        fail(prefix + ".position", "missing; expected [x, y, z] in metres", *table);
      }
      mic.position = vec3(prefix + ".position", *position);
      if (const toml::node* look = table->get("look")) mic.look = vec3(prefix + ".look", *look);
      microphones.push_back(mic);
    }
    std::vector<NoiseSource> noise_sources = parse_noise_sources(root);
    try {
      return ArrayGeometry(name, std::move(microphones), std::move(noise_sources));
    } catch (const std::invalid_argument& e) {
      throw FileError(quoted(path_) + ": " + e.what());
    }
  }

 private:
  // [[noise_source]] tables: kind, position [x, y, z] (metres, array frame), jitter (m).
  std::vector<NoiseSource> parse_noise_sources(const toml::table& root) const {
    std::vector<NoiseSource> sources;
    const toml::node* node = root.get("noise_source");
    if (node == nullptr) return sources;
    const toml::array* tables = node->as_array();
    if (tables == nullptr) fail("noise_source", "expected [[noise_source]] tables", *node);
    for (std::size_t n = 0; n < tables->size(); ++n) {
      const std::string prefix = "noise_source[" + std::to_string(n) + "]";
      const toml::table* table = (*tables)[n].as_table();
      if (table == nullptr) fail(prefix, "expected a table", (*tables)[n]);
      for (const auto& [key, value] : *table) {
        if (key.str() != "kind" && key.str() != "position" && key.str() != "jitter") {
          fail(prefix + "." + std::string(key.str()),
               "unknown key (expected 'kind', 'position', 'jitter')", value);
        }
      }
      NoiseSource source;
      const toml::node* kind = table->get("kind");
      if (kind == nullptr || !kind->is_string()) {
        fail(prefix + ".kind", "expected a string: fan", kind ? *kind : *table);
      }
      source.kind = **kind->as_string();
      const toml::node* position = table->get("position");
      if (position == nullptr) {
        fail(prefix + ".position", "missing; expected [x, y, z] in metres", *table);
      }
      source.position = vec3(prefix + ".position", *position);
      if (const toml::node* jitter = table->get("jitter")) {
        const std::optional<double> v = toml_number(*jitter);
        if (!v || !(*v >= 0.0 && *v <= 0.05)) {
          fail(prefix + ".jitter", "expected metres from 0 to 0.05", *jitter);
        }
        source.jitter_m = *v;
      }
      sources.push_back(source);
    }
    return sources;
  }

  std::string where(std::uint32_t line) const {
    return quoted(path_) + (line > 0 ? ":" + std::to_string(line) : std::string());
  }

  [[noreturn]] void fail(std::string_view key, std::string_view what,
                         const toml::node& node) const {
    throw FileError(where(node.source().begin.line) + ": key '" + std::string(key) +
                    "': " + std::string(what));
  }

  Vec3 vec3(const std::string& key, const toml::node& node) const {
    const toml::array* values = node.as_array();
    if (values == nullptr || values->size() != 3) {
      fail(key, "expected an array of 3 numbers [x, y, z]", node);
    }
    double xyz[3] = {};
    for (std::size_t c = 0; c < 3; ++c) {
      std::optional<double> v = toml_number((*values)[c]);
      if (!v) fail(key, "expected an array of 3 numbers [x, y, z]", node);
      xyz[c] = *v;
    }
    return {xyz[0], xyz[1], xyz[2]};
  }

  std::filesystem::path path_;
};

}  // namespace

ArrayGeometry load_geometry_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw FileError(quoted(path) + ": is a directory, expected an array geometry file (TOML)");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw FileError(quoted(path) +
                    ": no such geometry file (expected 'pepper' or the "
                    "path of a TOML geometry file)");
  }
  return GeometryParser(path).parse();
}

ArrayGeometry resolve_array(const std::string& name_or_path) {
  if (name_or_path == "pepper") return ArrayGeometry::pepper();
  return load_geometry_file(name_or_path);
}

}  // namespace earshot::io
