#include "earshot/core/feature_config.hpp"

#include <cmath>
#include <stdexcept>

namespace earshot {

const char* to_string(FeatureKind kind) {
  switch (kind) {
    case FeatureKind::gcc_phat: return "gcc";
    case FeatureKind::gccfb: return "gccfb";
  }
  return "?";
}

FeatureKind feature_kind_from_string(const std::string& name) {
  if (name == "gcc") return FeatureKind::gcc_phat;
  if (name == "gccfb") return FeatureKind::gccfb;
  throw std::invalid_argument("feature kind '" + name + "': expected 'gcc' or 'gccfb'");
}

std::size_t FeatureConfig::gccfb_bins() const {
  // The authors keep bins [0, floor(f_max * N / fs)): 1365 bins for 8 kHz at 48 kHz.
  return static_cast<std::size_t>(
      std::floor(mel_max_hz * static_cast<double>(window) / sample_rate_hz));
}

void FeatureConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("feature configuration: " + what);
  };
  if (sample_rate_hz <= 0) fail("sample_rate_hz must be positive");
  if (window < 16 || (window & (window - 1)) != 0) fail("window must be a power of two >= 16");
  if (hop == 0 || hop > window) fail("hop must be in [1, window]");
  if (max_delay < 0 || static_cast<std::size_t>(2 * max_delay + 1) > window / 2) {
    fail("max_delay must be in [0, window/4)");
  }
  if (mel_bands == 0) fail("mel_bands must be at least 1");
  if (!(mel_min_hz >= 0.0) || !(mel_max_hz > mel_min_hz)) {
    fail("mel band edges need 0 <= mel_min_hz < mel_max_hz");
  }
  if (mel_max_hz > sample_rate_hz / 2.0) fail("mel_max_hz must not exceed the Nyquist frequency");
}

}  // namespace earshot
