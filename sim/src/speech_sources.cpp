#include "earshot/sim/speech_sources.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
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

const char* to_string(Synthesizer synthesizer) {
  return synthesizer == Synthesizer::flite ? "flite" : "espeak";
}

std::string signal_name(const SynthesisVoice& voice) {
  return std::string(to_string(voice.synthesizer)) + ":" + voice.voice + ":" +
         std::to_string(voice.pitch) + ":" + std::to_string(voice.speed);
}

namespace {

// The command line of one synthesis into `wav`.
std::vector<std::string> synthesis_command(const std::string& text, const SynthesisVoice& voice,
                                           const std::filesystem::path& wav) {
  const std::string pitch = std::to_string(voice.pitch), speed = std::to_string(voice.speed);
  if (voice.synthesizer == Synthesizer::espeak) {
    return {"espeak-ng", "-v", voice.voice,  "-p", pitch, "-s",
            speed,       "-w", wav.string(), "--", text};
  }
  // flite speaks at about 175 words per minute; its F0 target sets the pitch.
  const std::string stretch = std::to_string(175.0 / voice.speed);
  const std::string f0 = std::to_string(80.0 + 1.6 * voice.pitch);
  return {"flite",
          "-voice",
          voice.voice,
          "--setf",
          "duration_stretch=" + stretch,
          "--setf",
          "int_f0_target_mean=" + f0,
          "-t",
          text,
          "-o",
          wav.string()};
}

}  // namespace

std::vector<float> synthesize_speech(const std::string& text, const SynthesisVoice& voice,
                                     double rate_hz, const std::filesystem::path& scratch) {
  // A name of its own for every call: threads of one process synthesize at once.
  static std::atomic<std::uint64_t> calls{0};
  const std::filesystem::path wav =
      scratch / (std::string(to_string(voice.synthesizer)) + "-" + std::to_string(::getpid()) +
                 "-" + std::to_string(calls.fetch_add(1)) + ".wav");
  std::vector<std::string> args = synthesis_command(text, voice, wav);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string program = args.front();
  pid_t pid = 0;
  if (posix_spawnp(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error(program +
                             " is not installed (scripts/install-deps.sh run installs it)");
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !std::filesystem::exists(wav)) {
    std::filesystem::remove(wav);
    throw std::runtime_error(program + " failed for voice '" + voice.voice + "' (exit status " +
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
