#include "earshot/sim/room_acoustics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "earshot/sim/diffuse_field.hpp"

namespace earshot::sim {

namespace {

constexpr double kSabineConstant = 0.161;  // s/m, 24 ln(10) / c at 343 m/s

double volume(const Vec3& s) { return s.x * s.y * s.z; }
std::array<double, 6> wall_areas(const Vec3& s) {
  return {s.y * s.z, s.y * s.z, s.x * s.z, s.x * s.z, s.x * s.y, s.x * s.y};
}

bool inside(const Room& room, const Vec3& p) {
  return p.x > 0 && p.x < room.size.x && p.y > 0 && p.y < room.size.y && p.z > 0 &&
         p.z < room.size.z;
}

void check_room(const Vec3& size) {
  if (!(size.x > 0 && size.y > 0 && size.z > 0)) {
    throw std::invalid_argument("room: every dimension must be positive");
  }
}

// Adds amplitude * sinc(k - delay) * hann((k - delay) / W) for the 2W taps around the
// delay. One sin and one cos per image: sin(pi t) alternates sign from tap to tap, and
// the window's cos(pi t / W) advances by a fixed rotation.
void add_windowed_sinc(std::vector<double>& h, double delay, double amplitude, int W) {
  const long first = static_cast<long>(std::floor(delay)) - W + 1;
  const double t0 = static_cast<double>(first) - delay;  // in (-W, -W + 1]
  double sin_pi_t = std::sin(std::numbers::pi * t0);
  const double step = std::numbers::pi / W;
  double wc = std::cos(step * t0), ws = std::sin(step * t0);
  const double rc = std::cos(step), rs = std::sin(step);
  const long n = static_cast<long>(h.size());
  for (long j = 0; j < 2 * W; ++j, sin_pi_t = -sin_pi_t) {
    const long k = first + j;
    const double t = t0 + static_cast<double>(j);
    if (k >= 0 && k < n) {
      const double sinc = std::abs(t) < 1e-9 ? 1.0 : sin_pi_t / (std::numbers::pi * t);
      h[static_cast<std::size_t>(k)] += amplitude * sinc * 0.5 * (1.0 + wc);
    }
    const double next_c = wc * rc - ws * rs;  // cos(step (t + 1))
    ws = ws * rc + wc * rs;
    wc = next_c;
  }
}

}  // namespace

double sabine_absorption(const Vec3& size, double rt60_s) {
  check_room(size);
  if (!(rt60_s > 0)) throw std::invalid_argument("room: RT60 must be positive");
  const double total_area = 2 * (size.x * size.y + size.x * size.z + size.y * size.z);
  const double alpha = kSabineConstant * volume(size) / (total_area * rt60_s);
  if (alpha >= 1.0) {
    throw std::invalid_argument("room: an RT60 of " + std::to_string(rt60_s) +
                                " s is too short for this room (Sabine needs at least " +
                                std::to_string(kSabineConstant * volume(size) / total_area) +
                                " s)");
  }
  return alpha;
}

double sabine_rt60(const Room& room) {
  check_room(room.size);
  const auto areas = wall_areas(room.size);
  double absorption_area = 0;
  for (std::size_t w = 0; w < 6; ++w) absorption_area += areas[w] * room.absorption[w];
  return kSabineConstant * volume(room.size) / std::max(absorption_area, 1e-12);
}

Directivity directivity_from_string(const std::string& name) {
  if (name == "omni") return {1.0};
  if (name == "subcardioid") return {0.75};
  if (name == "cardioid") return {0.5};
  if (name == "supercardioid") return {0.37};
  if (name == "hypercardioid") return {0.25};
  if (name == "figure8") return {0.0};
  throw std::invalid_argument("directivity '" + name +
                              "', expected omni, subcardioid, cardioid, supercardioid, "
                              "hypercardioid or figure8");
}

namespace {

// The direct path's length and the default response length (RT60 plus the direct delay).
std::size_t default_length(const Room& room, double farthest_m, const RirOptions& options) {
  return static_cast<std::size_t>(std::ceil(
             (sabine_rt60(room) + farthest_m / options.speed_of_sound) * options.sample_rate_hz)) +
         static_cast<std::size_t>(options.sinc_half_width);
}

double distance_between(const Vec3& a, const Vec3& b) { return std::sqrt(dot(a - b, a - b)); }

// Every image within `max_distance` of the microphone, summed into `length` samples
// (unfiltered).
std::vector<double> images(const Room& room, const Vec3& source, const Microphone& mic,
                           const Directivity& pattern, const RirOptions& options,
                           std::size_t length, double max_distance) {
  const double fs = options.sample_rate_hz, c = options.speed_of_sound;
  std::vector<double> h(length, 0.0);
  // Pressure reflection coefficients from the energy absorption.
  std::array<double, 6> beta{};
  for (std::size_t w = 0; w < 6; ++w) beta[w] = std::sqrt(std::max(0.0, 1.0 - room.absorption[w]));
  const std::array<double, 3> L = {room.size.x, room.size.y, room.size.z};
  const std::array<double, 3> s = {source.x, source.y, source.z};
  const std::array<double, 3> m = {mic.position.x, mic.position.y, mic.position.z};
  std::array<int, 3> n_max{};
  for (int a = 0; a < 3; ++a) n_max[a] = static_cast<int>(std::ceil(max_distance / (2 * L[a]))) + 1;

  const int W = options.sinc_half_width;
  // Per axis: the image coordinate's offset from the mic and its wall-reflection gain,
  // for every (n, parity); images are then the products over the three axes.
  struct AxisImage {
    double offset;
    double gain;
  };
  std::array<std::vector<AxisImage>, 3> axes;
  for (int a = 0; a < 3; ++a) {
    for (int n = -n_max[a]; n <= n_max[a]; ++n) {
      for (int q = 0; q <= 1; ++q) {
        // Image coordinate (1 - 2q) s + 2 n L; it bounced |n - q| times off the wall at
        // 0 and |n| times off the wall at L.
        const double coordinate = (1 - 2 * q) * s[a] + 2 * n * L[a];
        const double gain =
            std::pow(beta[2 * a], std::abs(n - q)) * std::pow(beta[2 * a + 1], std::abs(n));
        axes[a].push_back({coordinate - m[a], gain});
      }
    }
  }
  const double max_d2 = max_distance * max_distance;
  for (const AxisImage& ix : axes[0]) {
    if (ix.gain == 0 || std::abs(ix.offset) > max_distance) continue;
    for (const AxisImage& iy : axes[1]) {
      const double gxy = ix.gain * iy.gain;
      const double dxy2 = ix.offset * ix.offset + iy.offset * iy.offset;
      if (gxy == 0 || dxy2 > max_d2) continue;
      for (const AxisImage& iz : axes[2]) {
        const double g = gxy * iz.gain;
        if (g == 0) continue;
        const double d2 = dxy2 + iz.offset * iz.offset;
        if (d2 > max_d2) continue;
        const double d = std::max(std::sqrt(d2), 1e-3);
        double amplitude = g / d;
        if (mic.look) {
          const double cos_theta =
              (ix.offset * mic.look->x + iy.offset * mic.look->y + iz.offset * mic.look->z) / d;
          amplitude *= pattern.gain(cos_theta);
        }
        add_windowed_sinc(h, d / c * fs, amplitude, W);
      }
    }
  }
  return h;
}

std::vector<float> filtered(const std::vector<double>& h, const RirOptions& options) {
  // (In place, after the conversion to float, as the images were always filtered.)
  std::vector<float> out(h.begin(), h.end());
  if (options.highpass_hz > 0) highpass(out, options.highpass_hz, options.sample_rate_hz);
  return out;
}

void check_inside(const Room& room, const Vec3& source, std::span<const Microphone> mics) {
  check_room(room.size);
  if (!inside(room, source)) throw std::invalid_argument("room: the source is outside the room");
  for (const Microphone& mic : mics) {
    if (!inside(room, mic.position)) {
      throw std::invalid_argument("room: the microphone is outside the room");
    }
  }
}

// The statistical tail from sample `first` on (zero before): diffuse noise at the
// microphones under the decay exp(-delta t) of the room's RT60, at the energy per sample
// that `early` (the images, high-passed) has over [window_begin, window_end).
std::vector<std::vector<float>> late_tail(const std::vector<std::vector<float>>& early,
                                          std::span<const Microphone> mics, std::size_t first,
                                          std::size_t window_begin, std::size_t window_end,
                                          double rt60_s, const RirOptions& options,
                                          std::mt19937_64& rng) {
  const double fs = options.sample_rate_hz;
  const double delta = 3.0 * std::log(10.0) / rt60_s;  // amplitude: -60 dB after RT60
  auto decay = [&](double samples_after_first) {
    return std::exp(-delta * samples_after_first / fs);
  };
  double energy = 0, model = 0;
  for (std::size_t k = window_begin; k < window_end; ++k) {
    for (const std::vector<float>& channel : early) {
      energy += static_cast<double>(channel[k]) * channel[k];
    }
    const double e = decay(static_cast<double>(k) - static_cast<double>(first));
    model += e * e;
  }
  std::vector<Vec3> points;
  for (const Microphone& mic : mics) points.push_back(mic.position);
  const std::size_t length = early.front().size();
  const std::vector<float> field =
      diffuse_field(points, length - first, fs, rng, options.speed_of_sound);
  const double level = std::sqrt(energy / (model * static_cast<double>(mics.size())));
  std::vector<std::vector<float>> tail(mics.size(), std::vector<float>(length, 0.0f));
  for (std::size_t t = 0; t + first < length; ++t) {
    const double a = level * decay(static_cast<double>(t));
    for (std::size_t m = 0; m < mics.size(); ++m) {
      tail[m][first + t] = static_cast<float>(a * field[t * mics.size() + m]);
    }
  }
  return tail;
}

}  // namespace

std::vector<float> image_source_rir(const Room& room, const Vec3& source, const Microphone& mic,
                                    const Directivity& pattern, const RirOptions& options) {
  check_inside(room, source, {&mic, 1});
  const std::size_t length =
      options.length ? options.length
                     : default_length(room, distance_between(source, mic.position), options);
  const double max_distance =
      static_cast<double>(length + static_cast<std::size_t>(options.sinc_half_width)) /
      options.sample_rate_hz * options.speed_of_sound;
  return filtered(images(room, source, mic, pattern, options, length, max_distance), options);
}

std::vector<std::vector<float>> room_impulse_responses(const Room& room, const Vec3& source,
                                                       std::span<const Microphone> mics,
                                                       const Directivity& pattern,
                                                       const RirOptions& options,
                                                       std::mt19937_64& rng) {
  if (mics.empty()) return {};
  check_inside(room, source, mics);
  const double fs = options.sample_rate_hz, c = options.speed_of_sound;
  double nearest = std::numeric_limits<double>::infinity(), farthest = 0;
  for (const Microphone& mic : mics) {
    nearest = std::min(nearest, distance_between(source, mic.position));
    farthest = std::max(farthest, distance_between(source, mic.position));
  }
  const std::size_t length =
      options.length ? options.length : default_length(room, farthest, options);
  const auto W = static_cast<std::size_t>(options.sinc_half_width);
  const double rt60 = sabine_rt60(room);
  // The tail starts once the reverberation has decayed by late_tail_after_db (and not
  // before late_tail_min_s); its level is measured over the 40 ms of images before it (past the
  // direct paths and clear of the images cut off at the transition, whose sincs reach W samples
  // back).
  const double exact_s =
      std::max(options.late_tail_after_db / 60.0 * rt60, options.late_tail_min_s);
  const auto first = static_cast<std::size_t>(std::ceil((nearest / c + exact_s) * fs));
  const std::size_t window_end = first > W ? first - W : 0;
  const std::size_t past_direct = static_cast<std::size_t>(std::ceil(farthest / c * fs)) + W;
  const std::size_t window_begin =
      std::max(past_direct, window_end - std::min(window_end, static_cast<std::size_t>(0.04 * fs)));
  const bool tail = options.late_tail_after_db > 0 && first < length &&
                    window_end >= window_begin + static_cast<std::size_t>(0.005 * fs);
  const double max_distance =
      tail ? static_cast<double>(first) / fs * c : static_cast<double>(length + W) / fs * c;
  std::vector<std::vector<float>> h;
  for (const Microphone& mic : mics) {
    h.push_back(
        filtered(images(room, source, mic, pattern, options, length, max_distance), options));
  }
  if (!tail) return h;
  // The tail's level is measured above 50 Hz at least: the images, all positive pulses,
  // sum to a large DC that the zero-mean tail must not copy. The high-pass is linear and
  // causal, so filtering the tail on its own equals filtering the sum.
  // (A filtered copy only when the responses' own high-pass is below that.)
  const double measured_above_hz = std::max(options.highpass_hz, 50.0);
  std::vector<std::vector<float>> refiltered;
  if (measured_above_hz != options.highpass_hz) {
    refiltered = h;
    for (std::vector<float>& channel : refiltered) highpass(channel, measured_above_hz, fs);
  }
  std::vector<std::vector<float>> decay =
      late_tail(refiltered.empty() ? h : refiltered, mics, first, window_begin, window_end, rt60,
                options, rng);
  for (std::size_t m = 0; m < h.size(); ++m) {
    if (options.highpass_hz > 0) highpass(decay[m], options.highpass_hz, fs);
    for (std::size_t k = first; k < length; ++k) h[m][k] += decay[m][k];
  }
  return h;
}

void highpass(std::span<float> signal, double cutoff_hz, double sample_rate_hz) {
  // Bilinear-transform Butterworth (RBJ cookbook, Q = 1/sqrt(2)).
  const double w0 = 2 * std::numbers::pi * cutoff_hz / sample_rate_hz;
  const double alpha = std::sin(w0) / std::numbers::sqrt2;  // sin(w0) / (2Q)
  const double cw = std::cos(w0);
  const double a0 = 1 + alpha;
  const double b0 = (1 + cw) / 2 / a0, b1 = -(1 + cw) / a0, b2 = (1 + cw) / 2 / a0;
  const double a1 = -2 * cw / a0, a2 = (1 - alpha) / a0;
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  for (float& v : signal) {
    const double x0 = v;
    const double y0 = b0 * x0 + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x0;
    y2 = y1;
    y1 = y0;
    v = static_cast<float>(y0);
  }
}

double schroeder_rt60(std::span<const float> rir, double sample_rate_hz) {
  std::vector<double> edc(rir.size() + 1, 0.0);
  for (std::size_t k = rir.size(); k-- > 0;) {
    edc[k] = edc[k + 1] + static_cast<double>(rir[k]) * static_cast<double>(rir[k]);
  }
  if (edc[0] <= 0) throw std::invalid_argument("schroeder_rt60: an all-zero response");
  // Least-squares line through the decay curve (dB) between -5 and -25 dB.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t n = 0;
  bool reached = false;
  for (std::size_t k = 0; k < rir.size(); ++k) {
    const double db = 10 * std::log10(edc[k] / edc[0]);
    if (db < -25) {
      reached = true;
      break;
    }
    if (db > -5) continue;
    const double t = static_cast<double>(k) / sample_rate_hz;
    sx += t;
    sy += db;
    sxx += t * t;
    sxy += t * db;
    ++n;
  }
  if (!reached || n < 2)
    throw std::invalid_argument("schroeder_rt60: the response does not decay by 25 dB");
  const double slope =
      (static_cast<double>(n) * sxy - sx * sy) / (static_cast<double>(n) * sxx - sx * sx);
  return -60.0 / slope;
}

}  // namespace earshot::sim
