#pragma once
// Dry speech for the simulator: real recordings (any rate, resampled to the array's)
// and synthetic speech from Debian's espeak-ng (languages and voice variants) and flite
// (its built-in voices), with pitch and speed varied.

#include <filesystem>
#include <string>
#include <vector>

namespace earshot::sim {

// A mono speech file at `rate_hz`, scaled to unit RMS over its active (voiced) part.
// Throws FileError naming the file.
std::vector<float> load_speech(const std::filesystem::path& path, double rate_hz);

enum class Synthesizer { espeak, flite };
const char* to_string(Synthesizer synthesizer);  // "espeak", "flite"

struct SynthesisVoice {
  Synthesizer synthesizer = Synthesizer::espeak;
  // espeak-ng: a language, optionally "+variant" (espeak-ng --voices, --voices=variant),
  // e.g. "en-us+Alicia"; flite: one of its voices (flite -lv), e.g. "slt".
  std::string voice = "en-us";
  int pitch = 50;   // 0..99 (flite: a mean F0 of 80 + 1.6 * pitch Hz)
  int speed = 160;  // words per minute, 80..450
};

// "espeak:<voice>:<pitch>:<speed>" or "flite:...": how sources.csv names the signal.
std::string signal_name(const SynthesisVoice& voice);

// Runs the synthesizer (no shell) into a WAV under `scratch`, reads it back at
// `rate_hz`, unit RMS over its active part. Throws std::runtime_error when the program
// is missing or fails, naming the voice. Safe to call from several threads at once.
std::vector<float> synthesize_speech(const std::string& text, const SynthesisVoice& voice,
                                     double rate_hz, const std::filesystem::path& scratch);

// Scales `x` to unit RMS over its active part (voice_activity); silence stays silence.
void normalize_active_rms(std::vector<float>& x, double rate_hz);

}  // namespace earshot::sim
