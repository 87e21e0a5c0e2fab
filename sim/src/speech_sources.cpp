#include "earshot/sim/speech_sources.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <stdexcept>

#include "earshot/io/audio_file.hpp"
#include "earshot/io/error.hpp"
#include "earshot/sim/resample.hpp"
#include "earshot/sim/voice_activity.hpp"

extern char** environ;

namespace earshot::sim {

void normalize_active_rms(std::vector<float>& x, double rate_hz) {
  double power = 0;
  std::size_t count = 0;
  for (const Interval& i : voice_activity(x, rate_hz)) {
    for (std::size_t t = i.start; t < i.end; ++t) power += static_cast<double>(x[t]) * x[t];
    count += i.end - i.start;
  }
  if (count == 0 || power <= 0) return;
  const double gain = 1.0 / std::sqrt(power / static_cast<double>(count));
  for (float& v : x) v = static_cast<float>(v * gain);
}

std::vector<float> load_speech(const std::filesystem::path& path, double rate_hz) {
  io::AudioRequirements required;
  required.sample_rate_hz = 0;  // any: resampled below
  required.channels = 1;
  const io::AudioClip clip = io::read_audio_file(path, required);
  std::vector<float> x = resample(clip.interleaved, clip.sample_rate_hz, rate_hz);
  normalize_active_rms(x, rate_hz);
  return x;
}

std::vector<float> synthesize_speech(const std::string& text, const SynthesisVoice& voice,
                                     double rate_hz, const std::filesystem::path& scratch) {
  const std::filesystem::path wav =
      scratch / ("espeak-" + std::to_string(::getpid()) + "-" +
                 std::to_string(std::hash<std::string>{}(text + voice.voice)) + ".wav");
  const std::string pitch = std::to_string(voice.pitch), speed = std::to_string(voice.speed);
  std::vector<std::string> args = {"espeak-ng", "-v", voice.voice,  "-p", pitch, "-s",
                                   speed,       "-w", wav.string(), "--", text};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "espeak-ng", nullptr, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error(
        "espeak-ng is not installed (scripts/install-deps.sh run installs it)");
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !std::filesystem::exists(wav)) {
    std::filesystem::remove(wav);
    throw std::runtime_error("espeak-ng failed for voice '" + voice.voice + "' (exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
  std::vector<float> x;
  try {
    x = load_speech(wav, rate_hz);
  } catch (...) {
    std::filesystem::remove(wav);
    throw;
  }
  std::filesystem::remove(wav);
  return x;
}

}  // namespace earshot::sim
