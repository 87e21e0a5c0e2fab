#include "earshot/sim/voice_change.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "earshot/sim/resample.hpp"

namespace earshot::sim {

void apply_shelf(std::vector<float>& signal, double fs_hz, double corner_hz, double gain_db,
                 bool high) {
  if (gain_db == 0.0) return;
  if (!(corner_hz > 0 && corner_hz < fs_hz / 2)) {
    throw std::invalid_argument("apply_shelf: the corner frequency must lie below fs/2");
  }
  const double a = std::pow(10.0, gain_db / 40.0);
  const double w0 = 2.0 * std::numbers::pi * corner_hz / fs_hz;
  const double c = std::cos(w0);
  const double alpha = std::sin(w0) / 2.0 * std::sqrt(2.0);  // slope 1
  const double r = 2.0 * std::sqrt(a) * alpha;
  // A high shelf is a low shelf with the sign of the cosine terms turned (cookbook).
  const double s = high ? -1.0 : 1.0;
  double b0 = a * ((a + 1) - s * (a - 1) * c + r);
  double b1 = s * 2 * a * ((a - 1) - s * (a + 1) * c);
  double b2 = a * ((a + 1) - s * (a - 1) * c - r);
  const double a0 = (a + 1) + s * (a - 1) * c + r;
  double a1 = -s * 2 * ((a - 1) + s * (a + 1) * c);
  double a2 = (a + 1) + s * (a - 1) * c - r;
  b0 /= a0, b1 /= a0, b2 /= a0, a1 /= a0, a2 /= a0;
  double z1 = 0, z2 = 0;  // transposed direct form II, in double
  for (float& x : signal) {
    const double in = x;
    const double out = b0 * in + z1;
    z1 = b1 * in - a1 * out + z2;
    z2 = b2 * in - a2 * out;
    x = static_cast<float>(out);
  }
}

std::vector<float> change_voice(std::span<const float> dry, double fs_hz,
                                const VoiceChange& change) {
  if (!(change.speed > 0)) throw std::invalid_argument("change_voice: speed must be positive");
  // Read as if sampled speed times faster, then brought back to fs: 1/speed as long.
  std::vector<float> out =
      change.speed == 1.0 ? std::vector<float>(dry.begin(), dry.end())
                          : resample(dry, fs_hz * change.speed, fs_hz, ResampleQuality::medium);
  apply_shelf(out, fs_hz, kLowShelfHz, change.low_shelf_db, false);
  apply_shelf(out, fs_hz, kHighShelfHz, change.high_shelf_db, true);
  return out;
}

}  // namespace earshot::sim
