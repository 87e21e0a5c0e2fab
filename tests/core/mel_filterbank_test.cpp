#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "earshot/core/mel_filterbank.hpp"

namespace earshot {
namespace {

TEST(MelScale, MatchesDesignFormula) {
  EXPECT_NEAR(hz_to_mel(700.0), 1125.0 * std::log(2.0), 1e-9);
  EXPECT_NEAR(hz_to_mel(0.0), 0.0, 1e-12);
  for (double hz : {100.0, 1000.0, 8000.0}) EXPECT_NEAR(mel_to_hz(hz_to_mel(hz)), hz, 1e-9);
}

TEST(MelFilterbank, FortyNormalizedBandsBetween100And8000Hz) {
  const FeatureConfig config;
  const MelFilterbank bank(config);
  ASSERT_EQ(bank.band_count(), 40u);
  ASSERT_EQ(bank.bin_count(), 1365u);
  const double hz_per_bin = 48000.0 / 8192.0;
  for (std::size_t b = 0; b < bank.band_count(); ++b) {
    const MelBand& band = bank.bands()[b];
    double sum = 0.0;
    for (std::size_t n = 0; n < band.bin_count; ++n) {
      const float w = bank.weights()[band.weight_offset + n];
      EXPECT_GT(w, 0.0f) << "band " << b << " bin " << band.first_bin + n;
      sum += w;
    }
    EXPECT_NEAR(sum, 1.0, 1e-6) << "band " << b;
  }
  // The lowest filter starts above 100 Hz, the highest stays below 8 kHz.
  const MelBand& first = bank.bands().front();
  EXPECT_GT(static_cast<double>(first.first_bin) * hz_per_bin, 100.0);
  EXPECT_LE(static_cast<double>(first.first_bin - 1) * hz_per_bin, 100.0);
  const MelBand& last = bank.bands().back();
  EXPECT_LT(static_cast<double>(last.first_bin + last.bin_count - 1) * hz_per_bin, 8000.0);
}

TEST(MelFilterbank, TrianglesPeakAtMelSpacedCentres) {
  const FeatureConfig config;
  const MelFilterbank bank(config);
  const std::vector<double> dense = bank.unnormalized_dense();
  const double mel_lo = hz_to_mel(100.0), mel_hi = hz_to_mel(8000.0);
  const double hz_per_bin = 48000.0 / 8192.0;
  for (std::size_t b = 0; b < 40; ++b) {
    const double centre_hz = mel_to_hz(mel_lo + (mel_hi - mel_lo) * double(b + 1) / 41.0);
    const auto below = static_cast<std::size_t>(std::floor(centre_hz / hz_per_bin));
    const double* row = dense.data() + b * 1365;
    const auto peak = static_cast<std::size_t>(std::max_element(row, row + 1365) - row);
    // The triangles are lopsided (wider above), so the top is one of the two bins
    // around the centre, with a weight above one half.
    EXPECT_TRUE(peak == below || peak == below + 1) << "band " << b << " peak " << peak;
    EXPECT_LE(row[peak], 1.0);
    EXPECT_GT(row[peak], 0.5);
  }
}

}  // namespace
}  // namespace earshot
