#pragma once
// The pieces of a simulated clip around the robot (docs/DESIGN.md frames): the array placed
// in a room at a position and heading, sources rendered through the room at the
// microphones, the robot's ego-noise (a fan inside the head: broadband noise plus hum
// lines, a few centimetres from the microphones), spatially diffuse background noise,
// sensor noise, and mixing at a requested speech-to-noise ratio. Everything random
// takes an explicit generator, so a clip is a function of its seed.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <span>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/sim/room_acoustics.hpp"

namespace earshot::sim {

// The array in the room: its frame's origin (the microphones' centroid) at `position`,
// turned by `yaw` (radians, counter-clockwise about the room's z axis); the array frame
// is upright.
class PlacedArray {
 public:
  PlacedArray(ArrayGeometry array, Vec3 position, double yaw);

  const ArrayGeometry& array() const { return array_; }
  const Vec3& position() const { return position_; }
  double yaw() const { return yaw_; }
  // A microphone in room coordinates (position and look axis).
  Microphone microphone_in_room(std::size_t m) const;
  // Room point -> array frame, and the direction of a room point seen from the array.
  Vec3 to_array_frame(const Vec3& room_point) const;
  Vec3 to_room(const Vec3& array_point) const;
  struct Direction {
    double azimuth_deg;  // (-180, 180], docs/DESIGN.md
    double elevation_deg;
    double distance_m;
  };
  Direction direction_of(const Vec3& room_point) const;

 private:
  ArrayGeometry array_;
  Vec3 position_;
  double yaw_;
  Vec3 centroid_;  // of the geometry's own coordinates
};

// A dry mono signal rendered at every microphone through the room (room_impulse_responses:
// `rng` draws the late tail), starting at sample `start` of a clip of `length` samples;
// returns channels x length, interleaved.
std::vector<float> render_in_room(const Room& room, const PlacedArray& placed,
                                  const Directivity& pattern, const Vec3& source,
                                  std::span<const float> dry, std::size_t start, std::size_t length,
                                  std::mt19937_64& rng, const RirOptions& options = {});

// Where a moving scene is at a clip sample: the source (room coordinates) and the
// array's heading (radians, as PlacedArray's yaw: the robot's base turned by its head).
struct ScenePose {
  Vec3 source;
  double array_yaw = 0;
};

// As render_in_room, while the source walks and the head turns: the signal is cut into
// blocks of `update` samples, each rendered through the impulse responses of the scene
// at the block's centre, and each block cross-faded into the next by complementary Hann
// windows two blocks long (they sum to one, so a still scene renders as render_in_room
// does). Every block's late tail is drawn from the same copy of `rng`, so the tails of
// neighbouring blocks are alike and cross-fade without a dip. `scene_at(n)` gives the
// scene at clip sample n; the array stays at `position`.
std::vector<float> render_moving_in_room(const Room& room, const ArrayGeometry& array,
                                         const Vec3& position, const Directivity& pattern,
                                         const std::function<ScenePose(double sample)>& scene_at,
                                         std::span<const float> dry, std::size_t start,
                                         std::size_t length, std::mt19937_64& rng,
                                         std::size_t update = 1024, const RirOptions& options = {});

struct FanNoiseOptions {
  double hum_hz_min = 90.0, hum_hz_max = 250.0;  // fundamental of the fan's hum
  int harmonics = 8;
  double hum_to_broadband_db_min = -6.0, hum_to_broadband_db_max = 6.0;
  // The broadband part: white noise through a one-pole low-pass at a random corner.
  double corner_hz_min = 500.0, corner_hz_max = 4000.0;
};
// The fan's signal (mono, unit RMS), randomized per call.
std::vector<float> fan_noise(std::size_t length, double sample_rate_hz,
                             const FanNoiseOptions& options, std::mt19937_64& rng);

// Spatially diffuse noise at the array: the field of infinitely many uncorrelated plane
// waves from every direction (spherically isotropic), made per frequency bin with
// exactly its coherence between every two microphones, sin(k d) / (k d); unit RMS per
// channel on average. Interleaved.
std::vector<float> diffuse_noise(const ArrayGeometry& array, std::size_t length,
                                 double sample_rate_hz, std::mt19937_64& rng,
                                 double speed_of_sound = 343.0);

// Mean power of `interleaved` over the frames where `active` (one flag per frame) is
// set; all frames when `active` is empty.
double mean_power(std::span<const float> interleaved, std::size_t channels,
                  std::span<const std::uint8_t> active = {});

// The gain that brings `noise` to `snr_db` below `speech` (both measured over the
// frames where speech is active): the achieved SNR is then exactly snr_db.
double noise_gain_for_snr(std::span<const float> speech, std::span<const float> noise,
                          std::size_t channels, double snr_db,
                          std::span<const std::uint8_t> speech_active = {});

}  // namespace earshot::sim
