// libFuzzer target: audio files through libsndfile and our checks, read whole and
// streamed in windows, as `localize` and `--replay` read them.
#include "earshot/core/feature_config.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/audio_windows.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace earshot;
  io::AudioRequirements any_rate;
  any_rate.sample_rate_hz = 0;
  any_rate.channels = 4;
  fuzz::parse_input(data, size, ".wav", [&](const std::filesystem::path& path) {
    (void)io::read_audio_file(path, any_rate);
  });
  io::AudioRequirements windows;
  windows.min_frames = FeatureConfig{}.window;
  fuzz::parse_input(data, size, ".wav", [&](const std::filesystem::path& path) {
    io::AudioWindows stream(io::AudioFileReader(path, windows), FeatureConfig{});
    while (!stream.next().empty()) {
    }
  });
  return 0;
}
