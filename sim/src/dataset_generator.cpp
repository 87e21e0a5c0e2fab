#include "earshot/sim/dataset_generator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "earshot/io/geometry_file.hpp"
#include "earshot/sim/room_acoustics.hpp"
#include "earshot/sim/scene.hpp"
#include "earshot/sim/speech_sources.hpp"

namespace earshot::sim {

namespace {

constexpr double kFs = 48000.0;
constexpr double kRad = std::numbers::pi / 180.0;
// A 0-source clip has no speech to set the noise against: its noise takes the level it
// would have at the SNR drawn, next to unit-RMS speech at 1.25 m (the middle distance).
constexpr double kReferenceSpeechPower = 1.0 / (1.25 * 1.25);

// SplitMix64: a well-mixed seed for clip `index` of a data set seeded `seed`.
std::uint64_t clip_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + index + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit_(rng); }
  double uniform(const Range& r) { return uniform(r.min, r.max); }
  std::size_t index(std::size_t n) {
    return std::min(n - 1, static_cast<std::size_t>(unit_(rng) * static_cast<double>(n)));
  }
  std::size_t weighted(const std::vector<double>& weights) {
    double total = 0;
    for (double w : weights) total += w;
    double x = uniform(0, total);
    for (std::size_t k = 0; k < weights.size(); ++k) {
      if (x < weights[k]) return k;
      x -= weights[k];
    }
    return weights.size() - 1;
  }
  std::mt19937_64 rng;

 private:
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
};

bool inside_with_margin(const Vec3& p, const Vec3& size, double margin) {
  return p.x > margin && p.x < size.x - margin && p.y > margin && p.y < size.y - margin &&
         p.z > margin && p.z < size.z - margin;
}

double angular_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180 ? 360 - d : d;
}

// A clip's length is its first draw, so that planning can repeat it without rendering.
std::size_t draw_length(Draw& draw, const DatasetSpec& spec) {
  return static_cast<std::size_t>(draw.uniform(spec.clip_seconds) * kFs);
}

}  // namespace

std::size_t DatasetGenerator::clip_samples(std::size_t index) const {
  Draw draw(clip_seed(spec_.seed, index));
  return draw_length(draw, spec_);
}

DatasetGenerator::DatasetGenerator(DatasetSpec spec, std::filesystem::path scratch)
    : spec_(std::move(spec)),
      scratch_(std::move(scratch)),
      array_(io::resolve_array(spec_.geometry)) {
  (void)directivity_from_string(spec_.directivity);  // fails early on a bad name
  for (const std::string& file : spec_.speech_files) {
    speech_.push_back(load_speech(spec_.speech_dir / file, kFs));
  }
}

GeneratedClip DatasetGenerator::generate(std::size_t index) const {
  Draw draw(clip_seed(spec_.seed, index));
  GeneratedClip clip;
  clip.name = spec_.name + "_" + [&] {
    std::string n = std::to_string(index);
    return std::string(n.size() < 5 ? 5 - n.size() : 0, '0') + n;
  }();
  clip.samples = draw_length(draw, spec_);

  // The room: size, RT60 and per-wall absorption with jitter.
  Room room;
  room.size = {draw.uniform(spec_.size_min[0], spec_.size_max[0]),
               draw.uniform(spec_.size_min[1], spec_.size_max[1]),
               draw.uniform(spec_.size_min[2], spec_.size_max[2])};
  clip.room_size = room.size;
  clip.rt60_s = draw.uniform(spec_.rt60);
  double alpha;
  try {
    alpha = sabine_absorption(room.size, clip.rt60_s);
  } catch (const std::invalid_argument&) {
    alpha = 0.99;  // the shortest RT60 this room can have
  }
  for (double& a : room.absorption) {
    a = std::clamp(alpha * (1 + draw.uniform(-spec_.absorption_jitter, spec_.absorption_jitter)),
                   0.01, 0.99);
  }

  // The robot.
  const Vec3 position{draw.uniform(spec_.wall_margin, room.size.x - spec_.wall_margin),
                      draw.uniform(spec_.wall_margin, room.size.y - spec_.wall_margin),
                      draw.uniform(spec_.height)};
  const PlacedArray placed(array_, position, draw.uniform(-std::numbers::pi, std::numbers::pi));
  const Directivity pattern = directivity_from_string(spec_.directivity);
  const std::size_t channels = array_.size();

  // The sources: direction and distance from the array, inside the room.
  const std::size_t count = draw.weighted(spec_.count_weights);
  std::vector<float> speech(channels * clip.samples, 0.0f);
  std::vector<std::uint8_t> speech_active(clip.samples, 0);
  for (std::size_t s = 0; s < count; ++s) {
    GeneratedSource source;
    source.id = s;
    Vec3 room_point;
    bool placed_ok = false;
    for (int attempt = 0; attempt < 1000 && !placed_ok; ++attempt) {
      const double az = draw.uniform(-180.0, 180.0), el = draw.uniform(spec_.elevation_deg);
      const double d = draw.uniform(spec_.distance);
      bool separated = true;
      for (const GeneratedSource& other : clip.sources) {
        separated =
            separated && angular_distance(az, other.azimuth_deg) >= spec_.min_separation_deg;
      }
      const Vec3 u = direction_from_angles(az * kRad, el * kRad);
      room_point = placed.to_room({d * u.x, d * u.y, d * u.z});
      if (separated && inside_with_margin(room_point, room.size, 0.2)) {
        placed_ok = true;
        const auto dir = placed.direction_of(room_point);
        source.azimuth_deg = dir.azimuth_deg;
        source.elevation_deg = dir.elevation_deg;
        source.distance_m = dir.distance_m;
      }
    }
    if (!placed_ok) {
      throw std::runtime_error(clip.name + ": cannot place source " + std::to_string(s) +
                               " inside a " + std::to_string(room.size.x) + " x " +
                               std::to_string(room.size.y) +
                               " m room; lower sources.distance or "
                               "raise room.size_min");
    }
    // Its signal: recorded or synthetic speech, a random stretch of it placed at a
    // random time, so that sources overlap partly or fully.
    std::vector<float> dry;
    if (speech_.empty() || draw.uniform(0, 1) < spec_.synthetic_fraction) {
      SynthesisVoice voice{spec_.voices[draw.index(spec_.voices.size())],
                           static_cast<int>(std::lround(draw.uniform(spec_.pitch))),
                           static_cast<int>(std::lround(draw.uniform(spec_.speed)))};
      const std::string& text = spec_.texts[draw.index(spec_.texts.size())];
      dry = synthesize_speech(text, voice, kFs, scratch_);
      source.signal = "espeak:" + voice.voice + ":" + std::to_string(voice.pitch) + ":" +
                      std::to_string(voice.speed);
    } else {
      const std::size_t k = draw.index(speech_.size());
      dry = speech_[k];
      source.signal = spec_.speech_files[k];
    }
    std::size_t start = 0;
    if (dry.size() > clip.samples) {
      const std::size_t skip = draw.index(dry.size() - clip.samples + 1);
      dry = std::vector<float>(dry.begin() + static_cast<long>(skip),
                               dry.begin() + static_cast<long>(skip + clip.samples));
    } else {
      start = draw.index(clip.samples - dry.size() + 1);
    }
    for (Interval i : voice_activity(dry, kFs)) {
      i.start += start;
      i.end += start;
      source.active.push_back(i);
      for (std::size_t t = i.start; t < i.end && t < clip.samples; ++t) speech_active[t] = 1;
    }
    const std::vector<float> wet =
        render_in_room(room, placed, pattern, room_point, dry, start, clip.samples);
    for (std::size_t k = 0; k < speech.size(); ++k) speech[k] += wet[k];
    clip.sources.push_back(std::move(source));
  }

  // The noise: the fan a few centimetres inside the head (direct path only), diffuse
  // background relative to it, and independent sensor noise relative to both.
  const std::vector<float> fan = fan_noise(clip.samples, kFs, {}, draw.rng);
  const double fan_az = draw.uniform(-std::numbers::pi, std::numbers::pi);
  const double fan_el = draw.uniform(-0.5, 0.5), fan_d = draw.uniform(spec_.fan_distance);
  const Vec3 fan_dir = direction_from_angles(fan_az, fan_el);
  Room free_field;
  free_field.size = {position.x * 2, position.y * 2, position.z * 2};
  free_field.absorption.fill(1.0);
  RirOptions near;
  near.length = 512;
  const std::vector<float> fan_image =
      render_in_room(free_field, placed, Directivity::omni(),
                     placed.to_room({fan_d * fan_dir.x, fan_d * fan_dir.y, fan_d * fan_dir.z}), fan,
                     0, clip.samples, near);
  std::vector<float> diffuse = diffuse_noise(array_, clip.samples, kFs, 64, draw.rng);
  const double fan_power = mean_power(fan_image, channels);
  const double diffuse_gain =
      std::sqrt(fan_power / std::max(mean_power(diffuse, channels), 1e-30) *
                std::pow(10.0, draw.uniform(spec_.diffuse_to_fan_db) / 10.0));
  std::vector<float> noise(fan_image.size());
  for (std::size_t k = 0; k < noise.size(); ++k)
    noise[k] = fan_image[k] + static_cast<float>(diffuse_gain) * diffuse[k];
  const double sensor_rms =
      std::sqrt(mean_power(noise, channels) * std::pow(10.0, spec_.sensor_db / 10.0));
  std::normal_distribution<double> gauss(0.0, sensor_rms);
  for (float& v : noise) v += static_cast<float>(gauss(draw.rng));

  clip.snr_db = draw.uniform(spec_.snr_db);
  double noise_gain;
  if (count > 0 && mean_power(speech, channels, speech_active) > 0) {
    noise_gain = noise_gain_for_snr(speech, noise, channels, clip.snr_db, speech_active);
  } else {
    noise_gain = std::sqrt(kReferenceSpeechPower * std::pow(10.0, -clip.snr_db / 10.0) /
                           std::max(mean_power(noise, channels), 1e-30));
  }
  clip.audio.resize(speech.size());
  float peak = 0;
  for (std::size_t k = 0; k < speech.size(); ++k) {
    clip.audio[k] = speech[k] + static_cast<float>(noise_gain) * noise[k];
    peak = std::max(peak, std::abs(clip.audio[k]));
  }
  // One gain for everything (the SNR is unchanged): peaks at half of full scale.
  const float level = peak > 0 ? 0.5f / peak : 1.0f;
  for (float& v : clip.audio) v *= level;
  return clip;
}

}  // namespace earshot::sim
