#include "earshot/sim/resample.hpp"

#include <samplerate.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace earshot::sim {

std::vector<float> resample(std::span<const float> mono, double from_hz, double to_hz,
                            ResampleQuality quality) {
  if (!(from_hz > 0) || !(to_hz > 0))
    throw std::invalid_argument("resample: rates must be positive");
  if (from_hz == to_hz || mono.empty()) return {mono.begin(), mono.end()};
  const double ratio = to_hz / from_hz;
  std::vector<float> out(
      static_cast<std::size_t>(std::ceil(static_cast<double>(mono.size()) * ratio)) + 16);
  SRC_DATA data{};
  data.data_in = mono.data();
  data.input_frames = static_cast<long>(mono.size());
  data.data_out = out.data();
  data.output_frames = static_cast<long>(out.size());
  data.src_ratio = ratio;
  const int converter =
      quality == ResampleQuality::best ? SRC_SINC_BEST_QUALITY : SRC_SINC_MEDIUM_QUALITY;
  if (const int err = src_simple(&data, converter, 1); err != 0) {
    throw std::runtime_error(std::string("resample: ") + src_strerror(err));
  }
  out.resize(static_cast<std::size_t>(data.output_frames_gen));
  return out;
}

}  // namespace earshot::sim
