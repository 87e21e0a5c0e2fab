#include "earshot/sim/dataset_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "earshot/core/feature_config.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/geometry_file.hpp"
#include "earshot/sim/normal_noise.hpp"
#include "earshot/sim/resample.hpp"
#include "earshot/sim/room_acoustics.hpp"
#include "earshot/sim/scene.hpp"
#include "earshot/sim/speech_sources.hpp"
#include "earshot/sim/voice_change.hpp"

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

}  // namespace

double HeadTrajectory::yaw_at(double time_s) const {
  if (time_s <= knots.front().time_s) return knots.front().yaw_rad;
  for (std::size_t k = 1; k < knots.size(); ++k) {
    if (time_s < knots[k].time_s) {
      const Knot& a = knots[k - 1];
      const Knot& b = knots[k];
      return a.yaw_rad + (b.yaw_rad - a.yaw_rad) * (time_s - a.time_s) / (b.time_s - a.time_s);
    }
  }
  return knots.back().yaw_rad;
}

// Every random choice of a clip, in order, from the clip's own seed.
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

namespace {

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

// A multichannel recording at 48 kHz, interleaved; other rates resampled channel by
// channel. Throws FileError naming the file (wrong channel count, unreadable).
std::vector<float> load_recording(const std::filesystem::path& path, std::size_t channels) {
  io::AudioRequirements required;
  required.sample_rate_hz = 0;  // any rate
  required.channels = static_cast<int>(channels);
  const io::AudioClip clip = io::read_audio_file(path, required);
  if (clip.sample_rate_hz == static_cast<int>(kFs)) return clip.interleaved;
  std::vector<float> out;
  for (std::size_t c = 0; c < channels; ++c) {
    std::vector<float> mono(clip.frames);
    for (std::size_t n = 0; n < clip.frames; ++n) mono[n] = clip.interleaved[n * channels + c];
    const std::vector<float> resampled = resample(mono, clip.sample_rate_hz, kFs);
    if (out.empty()) out.assign(resampled.size() * channels, 0.0f);
    const std::size_t frames = std::min(resampled.size(), out.size() / channels);
    for (std::size_t n = 0; n < frames; ++n) out[n * channels + c] = resampled[n];
  }
  return out;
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
  for (const std::filesystem::path& file : spec_.noise_recordings) {
    recordings_.push_back(load_recording(file, array_.size()));
  }
}

namespace {

Room draw_room(Draw& draw, const DatasetSpec& spec) {
  // Size, RT60 and per-wall absorption with jitter.
  Room room;
  room.size = {draw.uniform(spec.size_min[0], spec.size_max[0]),
               draw.uniform(spec.size_min[1], spec.size_max[1]),
               draw.uniform(spec.size_min[2], spec.size_max[2])};
  return room;
}

void draw_absorption(Draw& draw, const DatasetSpec& spec, double rt60_s, Room& room) {
  double alpha;
  try {
    alpha = sabine_absorption(room.size, rt60_s);
  } catch (const std::invalid_argument&) {
    alpha = 0.99;  // the shortest RT60 this room can have
  }
  for (double& a : room.absorption) {
    a = std::clamp(alpha * (1 + draw.uniform(-spec.absorption_jitter, spec.absorption_jitter)),
                   0.01, 0.99);
  }
}

// A point uniformly in the ball of `radius` (rejection sampling: 3 draws per try).
Vec3 in_ball(Draw& draw, double radius) {
  if (radius <= 0) return {};
  while (true) {
    const Vec3 v{draw.uniform(-1, 1), draw.uniform(-1, 1), draw.uniform(-1, 1)};
    if (dot(v, v) <= 1) return {radius * v.x, radius * v.y, radius * v.z};
  }
}

void add_to(std::vector<float>& sum, const std::vector<float>& part, double gain) {
  for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += static_cast<float>(gain) * part[k];
}

}  // namespace

GeneratedClip DatasetGenerator::generate(std::size_t index) const {
  Draw draw(clip_seed(spec_.seed, index));
  GeneratedClip clip;
  clip.name = spec_.name + "_" + [&] {
    std::string n = std::to_string(index);
    return std::string(n.size() < 5 ? 5 - n.size() : 0, '0') + n;
  }();
  clip.samples = draw_length(draw, spec_);
  const std::size_t channels = array_.size();
  clip.audio.assign(channels * clip.samples, 0.0f);

  Room room = draw_room(draw, spec_);
  clip.room_size = room.size;
  clip.rt60_s = draw.uniform(spec_.rt60);
  draw_absorption(draw, spec_, clip.rt60_s, room);

  // Silence, and near-silence (a muted or idle input: sensor noise only): no source.
  const double kind = draw.uniform(0, 1);
  if (kind < spec_.silence_fraction) {
    clip.kind = "silence";
    clip.level_dbfs = -std::numeric_limits<double>::infinity();
    return clip;
  }
  if (kind < spec_.silence_fraction + spec_.near_silence_fraction) {
    clip.kind = "near-silence";
    clip.level_dbfs = draw.uniform(spec_.near_silence_dbfs);  // RMS, not peak
    NormalNoise(draw.rng()).fill(clip.audio, std::pow(10.0, clip.level_dbfs / 20.0));
    return clip;
  }

  // The robot.
  const Vec3 position{draw.uniform(spec_.wall_margin, room.size.x - spec_.wall_margin),
                      draw.uniform(spec_.wall_margin, room.size.y - spec_.wall_margin),
                      draw.uniform(spec_.height)};
  clip.array_position = position;
  clip.base_yaw_rad = draw.uniform(-std::numbers::pi, std::numbers::pi);
  // Drawn only when the spec asks for head turns: a still spec makes the clips it always made.
  if (spec_.head_turn_fraction > 0 && draw.uniform(0, 1) < spec_.head_turn_fraction) {
    clip.head = draw_head_turns(draw, static_cast<double>(clip.samples) / kFs);
  }
  const PlacedArray placed(array_, position, clip.base_yaw_rad + clip.head.yaw_at(0));
  std::vector<float> speech(channels * clip.samples, 0.0f);
  std::vector<std::uint8_t> speech_active(clip.samples, 0);
  render_sources(draw, room, placed, clip, speech, speech_active);
  clip.kind = clip.sources.empty() ? "noise" : "speech";
  const std::vector<float> noise = render_noise(draw, room, placed, clip);

  clip.snr_db = draw.uniform(spec_.snr_db);
  double noise_gain;
  if (!clip.sources.empty() && mean_power(speech, channels, speech_active) > 0) {
    noise_gain = noise_gain_for_snr(speech, noise, channels, clip.snr_db, speech_active);
  } else {
    noise_gain = std::sqrt(kReferenceSpeechPower * std::pow(10.0, -clip.snr_db / 10.0) /
                           std::max(mean_power(noise, channels), 1e-30));
  }
  for (std::size_t k = 0; k < speech.size(); ++k) {
    clip.audio[k] = speech[k] + static_cast<float>(noise_gain) * noise[k];
  }
  const double level = bring_to_level(draw, clip);
  if (!clip.ego_recording.empty()) clip.ego_recording_gain *= noise_gain * level;
  clip.tracks = source_tracks(clip);
  return clip;
}

HeadTrajectory DatasetGenerator::draw_head_turns(Draw& draw, double clip_s) const {
  // From a yaw drawn in head_yaw: hold a while, turn to the next drawn yaw at a drawn
  // speed, hold, ... until the clip ends.
  HeadTrajectory head;
  double yaw = draw.uniform(spec_.head_yaw_deg) * kRad;
  double t = draw.uniform(0.2, 1.0);
  head.knots = {{0.0, yaw}, {t, yaw}};
  while (t < clip_s) {
    const double target = draw.uniform(spec_.head_yaw_deg) * kRad;
    const double speed = draw.uniform(spec_.head_speed_deg_s) * kRad;
    t += std::abs(target - yaw) / speed;
    yaw = target;
    head.knots.push_back({t, yaw});
    t += draw.uniform(0.3, 1.5);
    head.knots.push_back({t, yaw});
  }
  return head;
}

void DatasetGenerator::draw_walk(Draw& draw, const Room& room, const GeneratedClip& clip,
                                 GeneratedSource& source) const {
  // A straight, level path at a drawn speed, in the heading (of twelve, 30 degrees apart
  // from a drawn one) that walks longest inside the room and out of the robot's reach;
  // the walker then stands. Shorter than a second: it stands throughout.
  const double clip_s = static_cast<double>(clip.samples) / kFs;
  const double speed = draw.uniform(spec_.walk_speed);
  const double heading = draw.uniform(-std::numbers::pi, std::numbers::pi);
  constexpr double kStep = 0.05;
  double best_s = 0;
  Vec3 best_velocity;
  for (int k = 0; k < 12; ++k) {
    const double h = heading + k * std::numbers::pi / 6;
    const Vec3 v{speed * std::cos(h), speed * std::sin(h), 0.0};
    double walked = 0;
    while (walked < clip_s) {
      const double t = std::min(clip_s, walked + kStep);
      const Vec3 p{source.start_in_room.x + v.x * t, source.start_in_room.y + v.y * t,
                   source.start_in_room.z};
      const Vec3 from_array = p - clip.array_position;
      if (!inside_with_margin(p, room.size, 0.2) ||
          std::sqrt(dot(from_array, from_array)) < spec_.distance.min) {
        break;
      }
      walked = t;
    }
    if (walked > best_s) {
      best_s = walked;
      best_velocity = v;
    }
  }
  if (best_s < 1.0 || speed <= 0) return;
  source.velocity = best_velocity;
  source.walk_s = best_s;
}

std::vector<float> DatasetGenerator::render(const Room& room, const GeneratedClip& clip,
                                            const Directivity& pattern,
                                            const GeneratedSource& source,
                                            std::span<const float> dry, std::size_t start,
                                            Draw& draw) const {
  if (!source.moving() && !clip.head.turns()) {
    const PlacedArray placed(array_, clip.array_position, clip.base_yaw_rad + clip.head.yaw_at(0));
    return render_in_room(room, placed, pattern, source.start_in_room, dry, start, clip.samples,
                          draw.rng);
  }
  const auto update = static_cast<std::size_t>(std::lround(spec_.motion_update_s * kFs));
  return render_moving_in_room(
      room, array_, clip.array_position, pattern,
      [&](double sample) {
        const double t = sample / kFs;
        return ScenePose{source.position_at(t), clip.base_yaw_rad + clip.head.yaw_at(t)};
      },
      dry, start, clip.samples, draw.rng, std::max<std::size_t>(update, 1));
}

std::vector<SourceTrack> DatasetGenerator::source_tracks(const GeneratedClip& clip) const {
  const FeatureConfig framing;
  std::vector<SourceTrack> tracks(clip.sources.size());
  const std::size_t frames = frame_count(clip.samples, framing);
  const PlacedArray base(array_, clip.array_position, clip.base_yaw_rad);
  for (std::size_t s = 0; s < clip.sources.size(); ++s) {
    for (std::size_t k = 0; k < frames; ++k) {
      const double t = frame_middle_s(k, framing);
      const Vec3 p = clip.sources[s].position_at(t);
      const PlacedArray head(array_, clip.array_position, clip.base_yaw_rad + clip.head.yaw_at(t));
      tracks[s].head_azimuth_deg.push_back(head.direction_of(p).azimuth_deg);
      tracks[s].base_azimuth_deg.push_back(base.direction_of(p).azimuth_deg);
    }
  }
  return tracks;
}

std::vector<float> DatasetGenerator::recorded_ego_noise(Draw& draw, GeneratedClip& clip) const {
  const std::size_t channels = array_.size();
  std::vector<float> ego(channels * clip.samples, 0.0f);
  if (recordings_.empty()) return ego;
  const std::size_t k = draw.index(recordings_.size());
  const std::vector<float>& recording = recordings_[k];
  const std::size_t frames = recording.size() / channels;
  clip.ego_recording = spec_.noise_recordings[k].filename().string();
  clip.ego_recording_offset = draw.index(frames);
  clip.ego_recording_gain = 1.0;  // the noise and level gains multiply it in generate()
  for (std::size_t n = 0; n < clip.samples; ++n) {
    const std::size_t from = (clip.ego_recording_offset + n) % frames;  // repeats if short
    std::copy_n(recording.data() + from * channels, channels, ego.data() + n * channels);
  }
  return ego;
}

namespace {

// Draws a speaker's voice change (only what the spec asks for, so a spec without it keeps
// its clips) and applies it to the stretch of the signal that the clip can use: a long
// recording is not resampled whole.
std::vector<float> vary_voice(Draw& draw, const DatasetSpec& spec, std::vector<float> dry,
                              std::size_t clip_samples, VoiceChange& change) {
  const bool speed = spec.speech_speed.min != 1.0 || spec.speech_speed.max != 1.0;
  const bool shelves = spec.speech_shelf_db.min != 0.0 || spec.speech_shelf_db.max != 0.0;
  if (!speed && !shelves) return dry;
  if (speed) change.speed = draw.uniform(spec.speech_speed);
  if (shelves) {
    change.low_shelf_db = draw.uniform(spec.speech_shelf_db);
    change.high_shelf_db = draw.uniform(spec.speech_shelf_db);
  }
  // The clip's length at the new speed, and a margin for the resampler's and filters' start.
  const auto needed =
      static_cast<std::size_t>(std::ceil(static_cast<double>(clip_samples) * change.speed)) + 1024;
  std::span<const float> used(dry);
  if (dry.size() > needed) used = used.subspan(draw.index(dry.size() - needed + 1), needed);
  return change_voice(used, kFs, change);
}

}  // namespace

void DatasetGenerator::render_sources(Draw& draw, const Room& room, const PlacedArray& placed,
                                      GeneratedClip& clip, std::vector<float>& speech,
                                      std::vector<std::uint8_t>& speech_active) const {
  const Directivity pattern = directivity_from_string(spec_.directivity);
  const std::size_t count = draw.weighted(spec_.count_weights);
  for (std::size_t s = 0; s < count; ++s) {
    GeneratedSource source;
    source.id = s;
    source.start_in_room = place_source(draw, room, placed, clip, source);
    if (spec_.moving_fraction > 0 && draw.uniform(0, 1) < spec_.moving_fraction) {
      draw_walk(draw, room, clip, source);
    }
    // Its signal: recorded or synthetic speech, a random stretch of it placed at a
    // random time, so that sources overlap partly or fully.
    std::vector<float> dry =
        vary_voice(draw, spec_, source_signal(draw, source), clip.samples, source.voice_change);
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
    add_to(speech, render(room, clip, pattern, source, dry, start, draw), 1.0);
    clip.sources.push_back(std::move(source));
  }
}

Vec3 DatasetGenerator::place_source(Draw& draw, const Room& room, const PlacedArray& placed,
                                    const GeneratedClip& clip, GeneratedSource& source) const {
  // Direction and distance from the array, inside the room, apart from the others.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double az = draw.uniform(-180.0, 180.0), el = draw.uniform(spec_.elevation_deg);
    const double d = draw.uniform(spec_.distance);
    bool separated = true;
    for (const GeneratedSource& other : clip.sources) {
      separated = separated && angular_distance(az, other.azimuth_deg) >= spec_.min_separation_deg;
    }
    const Vec3 u = direction_from_angles(az * kRad, el * kRad);
    const Vec3 room_point = placed.to_room({d * u.x, d * u.y, d * u.z});
    if (separated && inside_with_margin(room_point, room.size, 0.2)) {
      const auto dir = placed.direction_of(room_point);
      source.azimuth_deg = dir.azimuth_deg;
      source.elevation_deg = dir.elevation_deg;
      source.distance_m = dir.distance_m;
      return room_point;
    }
  }
  throw std::runtime_error(clip.name + ": cannot place source " + std::to_string(source.id) +
                           " inside a " + std::to_string(room.size.x) + " x " +
                           std::to_string(room.size.y) +
                           " m room; lower sources.distance or raise room.size_min");
}

std::vector<float> DatasetGenerator::source_signal(Draw& draw, GeneratedSource& source) const {
  if (speech_.empty() || draw.uniform(0, 1) < spec_.synthetic_fraction) {
    SynthesisVoice voice;
    // Draws only for what the spec uses, so a spec without flite or variants keeps the
    // clips it always made.
    if (!spec_.flite_voices.empty() && draw.uniform(0, 1) < spec_.flite_fraction) {
      voice.synthesizer = Synthesizer::flite;
      voice.voice = spec_.flite_voices[draw.index(spec_.flite_voices.size())];
    } else {
      voice.voice = spec_.voices[draw.index(spec_.voices.size())];
      if (!spec_.variants.empty()) {
        voice.voice += "+" + spec_.variants[draw.index(spec_.variants.size())];
      }
    }
    voice.pitch = static_cast<int>(std::lround(draw.uniform(spec_.pitch)));
    voice.speed = static_cast<int>(std::lround(draw.uniform(spec_.speed)));
    const std::string& text = spec_.texts[draw.index(spec_.texts.size())];
    source.signal = signal_name(voice);
    return synthesize_speech(text, voice, kFs, scratch_);
  }
  const std::size_t k = draw.index(speech_.size());
  source.signal = spec_.speech_files[k];
  return speech_[k];
}

std::vector<float> DatasetGenerator::render_noise(Draw& draw, const Room& room,
                                                  const PlacedArray& placed,
                                                  GeneratedClip& clip) const {
  const std::size_t channels = array_.size();
  // The robot's own noise: a stretch of a recording made on it, or else each declared
  // source at its place in the head (moved by at most its jitter), direct path only,
  // with a fan spectrum drawn per clip.
  std::vector<float> ego = recorded_ego_noise(draw, clip);
  Room free_field;
  free_field.size = {placed.position().x * 2, placed.position().y * 2, placed.position().z * 2};
  free_field.absorption.fill(1.0);
  RirOptions near;
  near.length = 512;
  near.late_tail_after_db = 0;  // the direct path only
  const Vec3 centroid = array_.centroid();
  for (const NoiseSource& source :
       recordings_.empty() ? array_.noise_sources() : std::vector<NoiseSource>{}) {
    const std::vector<float> fan = fan_noise(clip.samples, kFs, {}, draw.rng);
    const Vec3 jitter = in_ball(draw, source.jitter_m);
    const Vec3 at{source.position.x + jitter.x, source.position.y + jitter.y,
                  source.position.z + jitter.z};
    clip.ego_noise.push_back(at);
    add_to(ego,
           render_in_room(free_field, placed, Directivity::omni(), placed.to_room(at - centroid),
                          fan, 0, clip.samples, draw.rng, near),
           1.0);
  }
  std::vector<float> diffuse = diffuse_noise(array_, clip.samples, kFs, draw.rng);
  const double diffuse_power = std::max(mean_power(diffuse, channels), 1e-30);
  const double ego_power = mean_power(ego, channels);
  // Without a declared noise source the diffuse background is the reference.
  const double reference = ego_power > 0 ? ego_power : diffuse_power;
  std::vector<float> noise = ego;
  add_to(noise, diffuse,
         ego_power > 0 ? std::sqrt(reference / diffuse_power *
                                   std::pow(10.0, draw.uniform(spec_.diffuse_to_fan_db) / 10.0))
                       : 1.0);
  // Extra point noises in the room, with the room's reverberation.
  clip.point_noises = spec_.point_noises;
  for (std::size_t n = 0; n < spec_.point_noises; ++n) {
    const Vec3 where{draw.uniform(0.3, room.size.x - 0.3), draw.uniform(0.3, room.size.y - 0.3),
                     draw.uniform(0.3, room.size.z - 0.3)};
    const std::vector<float> dry = fan_noise(clip.samples, kFs, {}, draw.rng);
    GeneratedSource noise_source;  // still in the room; the head may turn
    noise_source.start_in_room = where;
    const std::vector<float> wet =
        render(room, clip, Directivity::omni(), noise_source, dry, 0, draw);
    const double gain = std::sqrt(reference / std::max(mean_power(wet, channels), 1e-30) *
                                  std::pow(10.0, draw.uniform(spec_.point_noise_db) / 10.0));
    add_to(noise, wet, gain);
  }
  // Independent sensor noise relative to all of it.
  const double sensor_rms =
      std::sqrt(mean_power(noise, channels) * std::pow(10.0, spec_.sensor_db / 10.0));
  NormalNoise gauss(draw.rng());
  for (float& v : noise) v += static_cast<float>(sensor_rms * gauss());
  return noise;
}

double DatasetGenerator::bring_to_level(Draw& draw, GeneratedClip& clip) const {
  const std::size_t channels = array_.size();
  // Microphones differ a little in gain.
  std::vector<float> gain(channels);
  for (float& g : gain) {
    g = static_cast<float>(
        std::pow(10.0, draw.uniform(-spec_.channel_mismatch_db, spec_.channel_mismatch_db) / 20.0));
  }
  float peak = 0;
  for (std::size_t k = 0; k < clip.audio.size(); ++k) {
    clip.audio[k] *= gain[k % channels];
    peak = std::max(peak, std::abs(clip.audio[k]));
  }
  // One gain for everything (the SNR is unchanged): the peak at the drawn level, or,
  // for a clip driven into clipping, 3 to 12 dB above full scale, then clipped.
  clip.clipped = draw.uniform(0, 1) < spec_.clipping_fraction;
  clip.level_dbfs = clip.clipped ? draw.uniform(3.0, 12.0) : draw.uniform(spec_.level_dbfs);
  const float level =
      peak > 0 ? static_cast<float>(std::pow(10.0, clip.level_dbfs / 20.0)) / peak : 1.0f;
  for (float& v : clip.audio) v = std::clamp(v * level, -1.0f, 1.0f);
  return level;
}

}  // namespace earshot::sim
