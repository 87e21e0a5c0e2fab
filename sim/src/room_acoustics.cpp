#include "earshot/sim/room_acoustics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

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

std::vector<float> image_source_rir(const Room& room, const Vec3& source, const Microphone& mic,
                                    const Directivity& pattern, const RirOptions& options) {
  check_room(room.size);
  if (!inside(room, source)) throw std::invalid_argument("room: the source is outside the room");
  if (!inside(room, mic.position)) {
    throw std::invalid_argument("room: the microphone is outside the room");
  }
  const double fs = options.sample_rate_hz, c = options.speed_of_sound;
  const double direct_m = std::sqrt(dot(source - mic.position, source - mic.position));
  std::size_t length = options.length;
  if (length == 0) {
    length = static_cast<std::size_t>(std::ceil((sabine_rt60(room) + direct_m / c) * fs)) +
             options.sinc_half_width;
  }
  std::vector<double> h(length, 0.0);
  const double max_distance = static_cast<double>(length + options.sinc_half_width) / fs * c;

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
  for (const AxisImage& ix : axes[0]) {
    if (ix.gain == 0 || std::abs(ix.offset) > max_distance) continue;
    for (const AxisImage& iy : axes[1]) {
      const double gxy = ix.gain * iy.gain;
      const double dxy2 = ix.offset * ix.offset + iy.offset * iy.offset;
      if (gxy == 0 || dxy2 > max_distance * max_distance) continue;
      for (const AxisImage& iz : axes[2]) {
        const double g = gxy * iz.gain;
        if (g == 0) continue;
        const double d2 = dxy2 + iz.offset * iz.offset;
        if (d2 > max_distance * max_distance) continue;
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
  std::vector<float> out(h.begin(), h.end());
  if (options.highpass_hz > 0) highpass(out, options.highpass_hz, fs);
  return out;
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
