#pragma once
// Helpers shared by the test suites: data paths, reproducible random signals and a
// readable comparison of feature tensors.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/networks.hpp"

namespace earshot::testing {

std::filesystem::path test_data(const std::string& name);  // tests/data/<name>
std::filesystem::path source_tree(const std::string& relative);
// A name usable in a GoogleTest parameter name: "tsnn-gccfb" -> "tsnn_gccfb".
std::string test_name(std::string text);

// A fresh folder under $TMPDIR, removed with its contents at the end of the scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

void write_text(const std::filesystem::path& path, const std::string& text);

// An earshotd configuration with SRP-PHAT pinned (and its threshold): for tests of the
// daemon's machinery, whatever the shipped default method is.
inline constexpr const char* kSrpPhatConfig =
    "[localization]\nmethod = \"srp-phat\"\nthreshold = 0.7\n";

// The hand-made frames of tests/core/evaluation_test.cpp as evaluation CSV files:
// a has a strong wrong prediction before the right one, b an extra (third)
// prediction, c no prediction at all (no row), d a false alarm, e one prediction for
// two sources. Known answers: overall MAE 470/6, ACC 2/6; N=1 135, 0; N=2 50, 0.5;
// AP 37/180, best F1 0.5 at threshold 0.6.
extern const char* const kHandMadeTruthCsv;
extern const char* const kHandMadePredictionsCsv;

// A seeded generator; the seed is printed on failure by the tests that use it.
std::mt19937 seeded_rng(std::uint32_t seed);
std::vector<float> white_noise(std::size_t n, std::uint32_t seed, float amplitude = 0.3f);

// A far-field plane wave of Gaussian noise reaching `array` from the unit direction
// `toward_source`: every channel is the same periodic noise delayed exactly (fractional
// delays included) by its time of arrival, made in the frequency domain, and the
// `samples` returned (interleaved) are cut from the middle of the period. With
// band_parity 0 or 1 only alternate 250 Hz bands carry energy (0: even, 1: odd), which
// makes two sources uncorrelated and disjoint in frequency, as speech nearly is.
std::vector<float> plane_wave(const ArrayGeometry& array, const Vec3& toward_source,
                              std::uint32_t seed, std::size_t samples = 8192, int band_parity = -1,
                              float amplitude = 1e-3f);

// Largest |a - b| over a frame, relative to the largest |b| of that frame.
struct FrameComparison {
  double worst_relative_error = 0.0;
  std::size_t worst_frame = 0;
  std::size_t worst_index = 0;  // within the frame
  float value = 0.0f;
  float reference = 0.0f;
};
FrameComparison compare_frames(const std::vector<float>& values,
                               const std::vector<float>& reference, std::size_t frame_size);

// Index of the largest value in [first, first + n).
std::size_t argmax(const float* first, std::size_t n);

// A float32 tensor of `shape` with every value `value`.
Tensor filled_tensor(std::vector<std::size_t> shape, float value);
// An MLP-GCC whose answer is known by hand: every weight w, every bias c, `hidden` units
// per layer, so each layer's units are equal (layer 1: relu(306 w + c), and so on).
TensorMap uniform_mlp(float w, float c, std::size_t hidden = 3);

}  // namespace earshot::testing
