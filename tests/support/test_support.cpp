#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace earshot::testing {

std::filesystem::path test_data(const std::string& name) {
  return std::filesystem::path(EARSHOT_TEST_DATA_DIR) / name;
}

std::filesystem::path source_tree(const std::string& relative) {
  return std::filesystem::path(EARSHOT_SOURCE_DIR) / relative;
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

std::mt19937 seeded_rng(std::uint32_t seed) { return std::mt19937(seed); }

std::vector<float> white_noise(std::size_t n, std::uint32_t seed, float amplitude) {
  std::mt19937 rng = seeded_rng(seed);
  std::uniform_real_distribution<float> uniform(-amplitude, amplitude);
  std::vector<float> samples(n);
  for (float& s : samples) s = uniform(rng);
  return samples;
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

}  // namespace earshot::testing
