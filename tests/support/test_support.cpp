#include "support/test_support.hpp"

#include "earshot/core/stft.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <stdexcept>

namespace earshot::testing {

std::filesystem::path test_data(const std::string& name) {
  return std::filesystem::path(EARSHOT_TEST_DATA_DIR) / name;
}

std::filesystem::path source_tree(const std::string& relative) {
  return std::filesystem::path(EARSHOT_SOURCE_DIR) / relative;
}

std::string test_name(std::string text) {
  for (char& c : text) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return text;
}

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "earshot-test-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

const char* const kHandMadeTruthCsv =
    "clip,frame,n_sources,azimuths_deg\n"
    "a,0,1,10\n"
    "b,0,2,-170;50\n"
    "c,0,1,30\n"
    "d,0,0,\n"
    "e,0,2,0;90\n";
const char* const kHandMadePredictionsCsv =
    "clip,frame,azimuth_deg,score\n"
    "a,0,12,0.9\n"
    "a,0,100,0.95\n"
    "b,0,175,0.8\n"
    "b,0,52,0.7\n"
    "b,0,0,0.1\n"
    "d,0,0,0.99\n"
    "e,0,3,0.6\n";

std::mt19937 seeded_rng(std::uint32_t seed) { return std::mt19937(seed); }

std::vector<float> white_noise(std::size_t n, std::uint32_t seed, float amplitude) {
  std::mt19937 rng = seeded_rng(seed);
  std::uniform_real_distribution<float> uniform(-amplitude, amplitude);
  std::vector<float> samples(n);
  for (float& s : samples) s = uniform(rng);
  return samples;
}

std::vector<float> plane_wave(const ArrayGeometry& array, const Vec3& toward_source,
                              std::uint32_t seed, std::size_t samples, int band_parity,
                              float amplitude) {
  std::size_t period = 4096;
  while (period < 4 * samples) period *= 2;
  const double fs = 48000.0, c = 343.0;
  const Vec3 origin = array.centroid();
  std::mt19937 rng = seeded_rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<std::complex<double>> spectrum(period / 2 + 1);
  for (std::size_t k = 1; k < period / 2; ++k) {
    spectrum[k] = {gauss(rng), gauss(rng)};
    const auto band = static_cast<int>(static_cast<double>(k) * fs / double(period) / 250.0);
    if (band_parity >= 0 && band % 2 != band_parity) spectrum[k] = 0.0;
  }
  InverseRealFft synthesis(period);
  std::vector<float> frame(samples * array.size());
  for (std::size_t m = 0; m < array.size(); ++m) {
    const double delay_samples =
        -dot(array.microphone(m).position - origin, toward_source) / c * fs;
    for (std::size_t k = 0; k < spectrum.size(); ++k) {
      const double phase = -2.0 * std::numbers::pi * double(k) * delay_samples / double(period);
      const std::complex<double> delayed = spectrum[k] * std::polar(1.0, phase);
      synthesis.input()[k] = {static_cast<float>(delayed.real()),
                              static_cast<float>(delayed.imag())};
    }
    const float* x = synthesis.execute();
    for (std::size_t n = 0; n < samples; ++n) {
      frame[n * array.size() + m] = amplitude * x[n + period / 2 - samples / 2];
    }
  }
  return frame;
}

FrameComparison compare_frames(const std::vector<float>& values,
                               const std::vector<float>& reference, std::size_t frame_size) {
  FrameComparison result;
  EXPECT_EQ(values.size(), reference.size());
  const std::size_t frames = std::min(values.size(), reference.size()) / frame_size;
  for (std::size_t f = 0; f < frames; ++f) {
    const float* v = values.data() + f * frame_size;
    const float* r = reference.data() + f * frame_size;
    double scale = 0.0;
    for (std::size_t i = 0; i < frame_size; ++i) scale = std::max(scale, std::abs(double{r[i]}));
    if (scale == 0.0) scale = 1.0;
    for (std::size_t i = 0; i < frame_size; ++i) {
      const double error = std::abs(double{v[i]} - double{r[i]}) / scale;
      if (error > result.worst_relative_error || std::isnan(error)) {
        result = {std::isnan(error) ? INFINITY : error, f, i, v[i], r[i]};
      }
    }
  }
  return result;
}

std::size_t argmax(const float* first, std::size_t n) {
  return static_cast<std::size_t>(std::max_element(first, first + n) - first);
}

Tensor filled_tensor(std::vector<std::size_t> shape, float value) {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return {std::move(shape), TensorType::float32, std::vector<float>(n, value), {}};
}

TensorMap uniform_mlp(float w, float c, std::size_t hidden) {
  TensorMap t;
  t["fc1.weight"] = filled_tensor({hidden, 306}, w);
  t["fc1.bias"] = filled_tensor({hidden}, c);
  t["fc2.weight"] = filled_tensor({hidden, hidden}, w);
  t["fc2.bias"] = filled_tensor({hidden}, c);
  t["fc3.weight"] = filled_tensor({hidden, hidden}, w);
  t["fc3.bias"] = filled_tensor({hidden}, c);
  t["out.weight"] = filled_tensor({360, hidden}, w);
  t["out.bias"] = filled_tensor({360}, c);
  return t;
}

}  // namespace earshot::testing
