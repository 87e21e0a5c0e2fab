#include "earshot/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "earshot/sim/diffuse_field.hpp"
#include "earshot/sim/fft_convolution.hpp"
#include "earshot/sim/normal_noise.hpp"

namespace earshot::sim {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

Vec3 rotate_z(const Vec3& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

}  // namespace

PlacedArray::PlacedArray(ArrayGeometry array, Vec3 position, double yaw)
    : array_(std::move(array)), position_(position), yaw_(yaw), centroid_(array_.centroid()) {}

Vec3 PlacedArray::to_room(const Vec3& p) const {
  const Vec3 r = rotate_z(p, yaw_);
  return {position_.x + r.x, position_.y + r.y, position_.z + r.z};
}

Vec3 PlacedArray::to_array_frame(const Vec3& room_point) const {
  return rotate_z(room_point - position_, -yaw_);
}

Microphone PlacedArray::microphone_in_room(std::size_t m) const {
  const Microphone& mic = array_.microphone(m);
  Microphone out;
  out.position = to_room(mic.position - centroid_);
  if (mic.look) out.look = rotate_z(*mic.look, yaw_);
  return out;
}

PlacedArray::Direction PlacedArray::direction_of(const Vec3& room_point) const {
  const Vec3 v = to_array_frame(room_point);
  const double horizontal = std::hypot(v.x, v.y);
  Direction d;
  d.azimuth_deg = std::atan2(v.y, v.x) * kDegrees;
  if (d.azimuth_deg <= -180.0) d.azimuth_deg += 360.0;  // (-180, 180]
  d.elevation_deg = std::atan2(v.z, horizontal) * kDegrees;
  d.distance_m = std::sqrt(dot(v, v));
  return d;
}

std::vector<float> render_in_room(const Room& room, const PlacedArray& placed,
                                  const Directivity& pattern, const Vec3& source,
                                  std::span<const float> dry, std::size_t start, std::size_t length,
                                  std::mt19937_64& rng, const RirOptions& options) {
  const std::size_t channels = placed.array().size();
  std::vector<Microphone> mics;
  for (std::size_t m = 0; m < channels; ++m) mics.push_back(placed.microphone_in_room(m));
  const std::vector<std::vector<float>> wet =
      fft_convolve_each(dry, room_impulse_responses(room, source, mics, pattern, options, rng));
  std::vector<float> out(channels * length, 0.0f);
  for (std::size_t m = 0; m < channels; ++m) {
    for (std::size_t t = 0; t < wet[m].size() && start + t < length; ++t) {
      out[(start + t) * channels + m] = wet[m][t];
    }
  }
  return out;
}

std::vector<float> render_moving_in_room(const Room& room, const ArrayGeometry& array,
                                         const Vec3& position, const Directivity& pattern,
                                         const std::function<ScenePose(double sample)>& scene_at,
                                         std::span<const float> dry, std::size_t start,
                                         std::size_t length, std::mt19937_64& rng,
                                         std::size_t update, const RirOptions& options) {
  if (update == 0) throw std::invalid_argument("render_moving_in_room: a block of 0 samples");
  const std::size_t channels = array.size();
  std::vector<float> out(channels * length, 0.0f);
  const std::size_t end = std::min(length, start + dry.size());  // clip samples with signal
  if (end <= start) return out;
  const std::mt19937_64 tail_rng(rng());  // every block's tail from the same stream
  std::vector<float> segment;
  // Block b is centred on sample b * update, its window spans [(b-1) update, (b+1) update).
  const std::size_t first = start / update, last = (end - 1) / update + 1;
  for (std::size_t b = first; b <= last; ++b) {
    const std::size_t from = std::max(start, b == 0 ? 0 : (b - 1) * update);
    const std::size_t to = std::min(end, (b + 1) * update);
    if (to <= from) continue;
    segment.assign(to - from, 0.0f);
    for (std::size_t n = from; n < to; ++n) {
      // Hann over two blocks: w(n) + w(n + update) = 1.
      const double block = static_cast<double>(update);
      const double phase =
          std::numbers::pi * (static_cast<double>(n) - static_cast<double>(b) * block) / block;
      segment[n - from] = static_cast<float>(0.5 + 0.5 * std::cos(phase)) * dry[n - start];
    }
    const ScenePose pose = scene_at(static_cast<double>(b * update));
    const PlacedArray placed(array, position, pose.array_yaw);
    std::vector<Microphone> mics;
    for (std::size_t m = 0; m < channels; ++m) mics.push_back(placed.microphone_in_room(m));
    std::mt19937_64 block_rng = tail_rng;
    const std::vector<std::vector<float>> wet = fft_convolve_each(
        segment, room_impulse_responses(room, pose.source, mics, pattern, options, block_rng));
    for (std::size_t m = 0; m < channels; ++m) {
      for (std::size_t t = 0; t < wet[m].size() && from + t < length; ++t) {
        out[(from + t) * channels + m] += wet[m][t];
      }
    }
  }
  return out;
}

std::vector<float> fan_noise(std::size_t length, double fs, const FanNoiseOptions& options,
                             std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto between = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  NormalNoise gauss(rng());

  // Broadband: white noise through a one-pole low-pass.
  const double corner = between(options.corner_hz_min, options.corner_hz_max);
  const double pole = std::exp(-2.0 * std::numbers::pi * corner / fs);
  std::vector<double> broadband(length);
  double state = 0, power = 0;
  for (double& v : broadband) {
    state = pole * state + (1.0 - pole) * gauss();
    v = state;
    power += v * v;
  }
  const double broadband_rms =
      std::sqrt(power / static_cast<double>(std::max<std::size_t>(length, 1)));

  // Hum: harmonics of the fan's rotation, amplitudes falling as 1/h, random phases.
  const double f0 = between(options.hum_hz_min, options.hum_hz_max);
  std::vector<double> hum(length, 0.0);
  double hum_power = 0;
  for (int h = 1; h <= options.harmonics && h * f0 < fs / 2; ++h) {
    const double amplitude = 1.0 / h, phase = between(0.0, 2 * std::numbers::pi);
    const double w = 2 * std::numbers::pi * h * f0 / fs;
    // sin(w t + phase) as the imaginary part of a phasor turned by w every sample (in
    // double, the phase drifts by about 1e-11 rad over a clip).
    std::complex<double> phasor = std::polar(amplitude, phase);
    const std::complex<double> turn = std::polar(1.0, w);
    for (std::size_t t = 0; t < length; ++t, phasor *= turn) hum[t] += phasor.imag();
    hum_power += amplitude * amplitude / 2;
  }
  const double hum_db = between(options.hum_to_broadband_db_min, options.hum_to_broadband_db_max);
  const double hum_gain =
      hum_power > 0 ? std::pow(10.0, hum_db / 20.0) / std::sqrt(hum_power) : 0.0;

  std::vector<float> out(length);
  double total = 0;
  for (std::size_t t = 0; t < length; ++t) {
    const double v = broadband[t] / std::max(broadband_rms, 1e-12) + hum_gain * hum[t];
    out[t] = static_cast<float>(v);
    total += v * v;
  }
  const double rms = std::sqrt(total / static_cast<double>(std::max<std::size_t>(length, 1)));
  for (float& v : out) v = static_cast<float>(v / std::max(rms, 1e-12));
  return out;
}

std::vector<float> diffuse_noise(const ArrayGeometry& array, std::size_t length, double fs,
                                 std::mt19937_64& rng, double c) {
  std::vector<Vec3> points;
  for (std::size_t m = 0; m < array.size(); ++m) points.push_back(array.microphone(m).position);
  return diffuse_field(points, length, fs, rng, c);
}

double mean_power(std::span<const float> x, std::size_t channels,
                  std::span<const std::uint8_t> active) {
  const std::size_t frames = x.size() / channels;
  double sum = 0;
  std::size_t counted = 0;
  for (std::size_t t = 0; t < frames; ++t) {
    if (!active.empty() && !active[t]) continue;
    for (std::size_t m = 0; m < channels; ++m) {
      const double v = x[t * channels + m];
      sum += v * v;
    }
    counted += channels;
  }
  return counted ? sum / static_cast<double>(counted) : 0.0;
}

double noise_gain_for_snr(std::span<const float> speech, std::span<const float> noise,
                          std::size_t channels, double snr_db,
                          std::span<const std::uint8_t> speech_active) {
  if (speech.size() != noise.size())
    throw std::invalid_argument("mixing: speech and noise differ in length");
  const double ps = mean_power(speech, channels, speech_active);
  const double pn = mean_power(noise, channels, speech_active);
  if (!(ps > 0) || !(pn > 0)) throw std::invalid_argument("mixing: silent speech or noise");
  return std::sqrt(ps / (pn * std::pow(10.0, snr_db / 10.0)));
}

}  // namespace earshot::sim
