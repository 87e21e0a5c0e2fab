#pragma once
// The audio and feature settings of docs/DESIGN.md. A model is trained for one of these
// (and one array), so they are data, checked once, not constants scattered around.

#include <cstddef>
#include <string>

namespace earshot {

enum class FeatureKind {
  gcc_phat,  // [pair][delay]: MLP-GCC input
  gccfb,     // [pair][band][delay]: CNN-GCCFB and TSNN-GCCFB input
};

const char* to_string(FeatureKind kind);
// "gcc" or "gccfb"; throws std::invalid_argument naming the accepted values.
FeatureKind feature_kind_from_string(const std::string& name);

struct FeatureConfig {
  int sample_rate_hz = 48000;
  std::size_t window = 8192;  // samples per frame, also the FFT length
  std::size_t hop = 4096;     // samples between frame starts
  int max_delay = 25;         // delays -max_delay..+max_delay samples
  std::size_t mel_bands = 40;
  double mel_min_hz = 100.0;
  double mel_max_hz = 8000.0;

  std::size_t delay_count() const { return static_cast<std::size_t>(2 * max_delay + 1); }
  std::size_t spectrum_bins() const { return window / 2 + 1; }
  // Bins 0..n-1 lie below mel_max_hz: the support of the GCCFB sums.
  std::size_t gccfb_bins() const;

  // Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

}  // namespace earshot
