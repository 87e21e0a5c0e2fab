#pragma once
// Microphone array geometry in the array frame of docs/DESIGN.md (REP 103: x forward,
// y left, z up, metres) and the pair/TDOA conventions shared by every feature.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace earshot {

// m/s, the speed of sound the features' delay window, the simulator and the baselines
// assume (air at about 20 degrees C).
inline constexpr double kSpeedOfSound = 343.0;

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

double dot(const Vec3& a, const Vec3& b);
Vec3 operator-(const Vec3& a, const Vec3& b);

struct Microphone {
  Vec3 position;
  // Axis of a directional microphone (unit vector); empty for an omnidirectional one.
  std::optional<Vec3> look;
};

// A noise source fixed to the robot, such as the head's fan: its kind ("fan"), where it
// is in the array's frame (metres, the geometry's own coordinates) and how far it may be
// from there in any one simulated clip (mounting tolerance, at most 5 cm).
struct NoiseSource {
  std::string kind;
  Vec3 position;
  double jitter_m = 0.0;
};

// The noise source kinds the simulator can render.
const std::vector<std::string>& noise_source_kinds();

// A microphone pair (i < j). Its delay is positive when the sound reaches j after i.
struct MicPair {
  std::size_t i = 0;
  std::size_t j = 0;
};

// No array on a robot head or body is wider (Pepper's: 0.15 m).
inline constexpr double kMaxPlausibleApertureM = 2.0;

class ArrayGeometry {
 public:
  // Throws std::invalid_argument for fewer than two microphones, non-finite
  // coordinates, coincident microphones, a look vector that is not unit length, or a
  // noise source of an unknown kind, at a non-finite place or with a jitter outside
  // [0, 0.05] m, and for two microphones more than kMaxPlausibleApertureM apart.
  ArrayGeometry(std::string name, std::vector<Microphone> microphones,
                std::vector<NoiseSource> noise_sources = {});

  // The Pepper head array of docs/DESIGN.md (ODAS's positions, looking forward), with
  // the head's fan 5 cm behind the microphones' centre.
  static ArrayGeometry pepper();

  const std::string& name() const { return name_; }
  std::size_t size() const { return microphones_.size(); }
  const std::vector<Microphone>& microphones() const { return microphones_; }
  const Microphone& microphone(std::size_t m) const { return microphones_.at(m); }
  // The robot's own noise sources (the simulator renders its ego-noise from them).
  const std::vector<NoiseSource>& noise_sources() const { return noise_sources_; }
  Vec3 centroid() const;

  // All pairs i < j in lexicographic order: (0,1), (0,2), (0,3), (1,2), (1,3), (2,3).
  const std::vector<MicPair>& pairs() const { return pairs_; }
  // Metres between microphones i and j.
  double distance(std::size_t i, std::size_t j) const;
  // Metres between the two microphones farthest apart (0 for one microphone).
  double widest_spacing() const;

  // Far-field time difference of arrival of `pair`, in seconds, for a source in the
  // unit direction `toward_source` (seen from the array): t_j - t_i.
  double far_field_tdoa(const MicPair& pair, const Vec3& toward_source,
                        double speed_of_sound) const;

 private:
  std::string name_;
  std::vector<Microphone> microphones_;
  std::vector<NoiseSource> noise_sources_;
  std::vector<MicPair> pairs_;
};

// Unit vector for an azimuth (atan2(y, x), counter-clockwise from +x) and an
// elevation above the x-y plane, both in radians.
Vec3 direction_from_angles(double azimuth_rad, double elevation_rad);

}  // namespace earshot
