#pragma once
// More voices than the corpus has: a speaker's dry signal played faster or slower (tempo
// and pitch together, as speed perturbation does for speech recognition) and tilted by
// two shelving filters, drawn per speaker (`sources.speech_speed`, `sources.speech_shelf_db`).
// A network trained on a few dozen recorded voices otherwise learns their spectra: the
// mixed-noise TSNN-GCCFB of 2026-12-23 placed 0.62 of the sources of new clips in its
// training voices within 5 deg, and 0.55 of the same clips in other voices
// (docs/TRAINING.md, "More voices").

#include <span>
#include <vector>

namespace earshot::sim {

// The shelves' corner frequencies: below the first formants, and above the second.
inline constexpr double kLowShelfHz = 400.0;
inline constexpr double kHighShelfHz = 2500.0;

struct VoiceChange {
  double speed = 1.0;          // > 1: faster and higher
  double low_shelf_db = 0.0;   // gain well below kLowShelfHz
  double high_shelf_db = 0.0;  // gain well above kHighShelfHz
};

// The dry signal changed: resampled to 1/speed of its length, then through both shelves.
// The identity returns the signal as it is.
std::vector<float> change_voice(std::span<const float> dry, double fs_hz,
                                const VoiceChange& change);

// Second-order shelving filter (the "Audio EQ Cookbook" shelf, slope 1) at the corner
// frequency, in place; `high`: a high shelf, else a low shelf.
void apply_shelf(std::vector<float>& signal, double fs_hz, double corner_hz, double gain_db,
                 bool high);

}  // namespace earshot::sim
