// Uses the installed earshot::core as a downstream project would: GCC-PHAT of white
// noise whose channels are delayed by known whole samples must peak, for every pair,
// at the difference of the two delays. Exit 0 only then.
#include <cstdint>
#include <cstdio>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/feature_extractor.hpp"

int main() {
  const earshot::FeatureConfig config;
  earshot::FeatureExtractor extractor(earshot::ArrayGeometry::pepper(), config,
                                      earshot::FeatureKind::gcc_phat);
  const int delays[4] = {0, 2, -3, 4};  // samples by which each channel lags the source
  const std::size_t channels = extractor.channels();
  std::vector<float> source(config.window + 16);
  std::uint32_t state = 12345;
  for (float& s : source) {  // white noise from a fixed LCG
    state = state * 1664525u + 1013904223u;
    s = static_cast<float>(state >> 8) / 16777216.0f - 0.5f;
  }
  std::vector<float> window(config.window * channels);
  for (std::size_t t = 0; t < config.window; ++t) {
    for (std::size_t c = 0; c < channels; ++c) {
      // x_c[t] = s[t - delay_c], 8 samples into the noise so no index goes below 0.
      window[t * channels + c] =
          source[static_cast<std::size_t>(static_cast<int>(t) + 8 - delays[c])];
    }
  }
  std::vector<float> gcc(extractor.output_size());
  extractor.compute(window, gcc);
  const std::size_t lags = config.delay_count();
  int correct = 0;
  for (std::size_t p = 0; p < extractor.pair_count(); ++p) {
    const earshot::MicPair pair = extractor.pairs()[p];
    std::size_t best = 0;
    for (std::size_t d = 1; d < lags; ++d) {
      if (gcc[p * lags + d] > gcc[p * lags + best]) best = d;
    }
    const int expected = delays[pair.j] - delays[pair.i];
    const int found = static_cast<int>(best) - config.max_delay;
    std::printf("pair (%zu,%zu): peak at %+d samples, expected %+d\n", pair.i, pair.j, found,
                expected);
    correct += found == expected;
  }
  std::printf("earshot::core consumer: %d of %zu pairs peak at the expected delay\n", correct,
              extractor.pair_count());
  return correct == static_cast<int>(extractor.pair_count()) ? 0 : 1;
}
