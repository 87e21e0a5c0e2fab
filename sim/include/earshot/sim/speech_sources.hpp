#pragma once
// Dry speech for the simulator: real recordings (any rate, resampled to the array's)
// and synthetic speech from Debian's espeak-ng (voice, pitch and speed varied).

#include <filesystem>
#include <string>
#include <vector>

namespace earshot::sim {

// A mono speech file at `rate_hz`, scaled to unit RMS over its active (voiced) part.
// Throws FileError naming the file.
std::vector<float> load_speech(const std::filesystem::path& path, double rate_hz);

struct SynthesisVoice {
  std::string voice = "en-us";  // an espeak-ng voice (espeak-ng --voices)
  int pitch = 50;               // 0..99
  int speed = 160;              // words per minute, 80..450
};

// Runs espeak-ng (no shell) into a WAV under `scratch`, reads it back at `rate_hz`,
// unit RMS over its active part. Throws std::runtime_error when espeak-ng is missing
// or fails, naming the voice.
std::vector<float> synthesize_speech(const std::string& text, const SynthesisVoice& voice,
                                     double rate_hz, const std::filesystem::path& scratch);

// Scales `x` to unit RMS over its active part (voice_activity); silence stays silence.
void normalize_active_rms(std::vector<float>& x, double rate_hz);

}  // namespace earshot::sim
