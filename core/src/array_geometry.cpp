#include "earshot/core/array_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace earshot {

double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string mic_label(const std::string& array, std::size_t m) {
  return "array '" + array + "', microphone " + std::to_string(m);
}

}  // namespace

const std::vector<std::string>& noise_source_kinds() {
  static const std::vector<std::string> kinds = {"fan"};
  return kinds;
}

ArrayGeometry::ArrayGeometry(std::string name, std::vector<Microphone> microphones,
                             std::vector<NoiseSource> noise_sources)
    : name_(std::move(name)),
      microphones_(std::move(microphones)),
      noise_sources_(std::move(noise_sources)) {
  for (std::size_t n = 0; n < noise_sources_.size(); ++n) {
    const NoiseSource& source = noise_sources_[n];
    const std::string label = "array '" + name_ + "', noise source " + std::to_string(n);
    const auto& kinds = noise_source_kinds();
    if (std::find(kinds.begin(), kinds.end(), source.kind) == kinds.end()) {
      throw std::invalid_argument(label + ": kind '" + source.kind + "', expected fan");
    }
    if (!finite(source.position)) {
      throw std::invalid_argument(label + ": position is not finite");
    }
    if (!(source.jitter_m >= 0.0 && source.jitter_m <= 0.05)) {
      throw std::invalid_argument(label + ": jitter " + std::to_string(source.jitter_m) +
                                  " m, expected 0 to 0.05 m");
    }
  }
  if (microphones_.size() < 2) {
    throw std::invalid_argument("array '" + name_ + "': " + std::to_string(microphones_.size()) +
                                " microphone(s), expected at least 2");
  }
  for (std::size_t m = 0; m < microphones_.size(); ++m) {
    const Microphone& mic = microphones_[m];
    if (!finite(mic.position)) {
      throw std::invalid_argument(mic_label(name_, m) + ": position is not finite");
    }
    if (mic.look) {
      const double norm = std::sqrt(dot(*mic.look, *mic.look));
      if (!finite(*mic.look) || std::abs(norm - 1.0) > 1e-3) {
        throw std::invalid_argument(mic_label(name_, m) + ": look direction has length " +
                                    std::to_string(norm) + ", expected a unit vector");
      }
    }
    for (std::size_t other = 0; other < m; ++other) {
      const Vec3 d = mic.position - microphones_[other].position;
      if (dot(d, d) < 1e-12) {
        throw std::invalid_argument(mic_label(name_, m) + " coincides with microphone " +
                                    std::to_string(other));
      }
    }
  }
  for (std::size_t i = 0; i < microphones_.size(); ++i) {
    for (std::size_t j = i + 1; j < microphones_.size(); ++j) pairs_.push_back({i, j});
  }
  // A robot's array spans centimetres: metres beyond this are millimetres written as
  // metres (or worse), and every delay computed from them would be meaningless.
  for (const MicPair& pair : pairs_) {
    const double d = distance(pair.i, pair.j);
    if (d > kMaxPlausibleApertureM) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "microphones %zu and %zu are %.3g m apart, more than %.0f m: positions are "
                    "in metres (were they written in millimetres?)",
                    pair.i, pair.j, d, kMaxPlausibleApertureM);
      throw std::invalid_argument("array '" + name_ + "': " + text);
    }
  }
}

double ArrayGeometry::distance(std::size_t i, std::size_t j) const {
  const Vec3 d = microphones_[i].position - microphones_[j].position;
  return std::sqrt(dot(d, d));
}

double ArrayGeometry::widest_spacing() const {
  double widest = 0;
  for (const MicPair& pair : pairs_) widest = std::max(widest, distance(pair.i, pair.j));
  return widest;
}

ArrayGeometry ArrayGeometry::pepper() {
  const Vec3 forward{1.0, 0.0, 0.0};
  return ArrayGeometry("pepper",
                       {
                           {{-0.0267, +0.0343, 0.0}, forward},
                           {{-0.0267, -0.0343, 0.0}, forward},
                           {{+0.0313, +0.0343, 0.0}, forward},
                           {{+0.0313, -0.0343, 0.0}, forward},
                       },
                       // The fan: 5 cm behind the centroid (x = +2.3 mm), as in the
                       // authors' reference clips; its mounting varies by up to 5 mm.
                       {{"fan", {0.0023 - 0.05, 0.0, 0.0}, 0.005}});
}

Vec3 ArrayGeometry::centroid() const {
  Vec3 c;
  for (const Microphone& mic : microphones_) {
    c.x += mic.position.x;
    c.y += mic.position.y;
    c.z += mic.position.z;
  }
  const double n = static_cast<double>(microphones_.size());
  return {c.x / n, c.y / n, c.z / n};
}

double ArrayGeometry::far_field_tdoa(const MicPair& pair, const Vec3& toward_source,
                                     double speed_of_sound) const {
  // A plane wave reaches microphone m at -(p_m . u)/c relative to the origin.
  const Vec3 d = microphones_.at(pair.i).position - microphones_.at(pair.j).position;
  return dot(d, toward_source) / speed_of_sound;
}

Vec3 direction_from_angles(double azimuth_rad, double elevation_rad) {
  return {std::cos(elevation_rad) * std::cos(azimuth_rad),
          std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad)};
}

}  // namespace earshot
