#include "recording_frames.hpp"

#include <algorithm>
#include <cmath>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/core/signal_gate.hpp"
#include "earshot/io/error.hpp"
#include "progress_bar.hpp"

namespace earshot::tools {

namespace {

std::vector<std::filesystem::path> wav_files(const std::vector<std::string>& inputs) {
  std::vector<std::filesystem::path> files;
  for (const std::string& input : inputs) {
    if (std::filesystem::is_directory(input)) {
      std::vector<std::filesystem::path> found;
      for (const auto& entry : std::filesystem::recursive_directory_iterator(input)) {
        if (entry.is_regular_file() && entry.path().extension() == ".wav")
          found.push_back(entry.path());
      }
      if (found.empty()) throw io::FileError("'" + input + "': no .wav files in this folder");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::is_regular_file(input)) {
      files.emplace_back(input);
    } else {
      throw io::FileError("'" + input + "': no such file or folder");
    }
  }
  return files;
}

}  // namespace

RecordingFrames::RecordingFrames(const std::vector<std::string>& inputs, const ArrayGeometry& array,
                                 const FeatureConfig& framing, std::size_t max_frames,
                                 const SignalGateOptions& gate)
    : framing_(framing), channels_(array.size()), paths_(wav_files(inputs)) {
  io::AudioRequirements required;
  required.sample_rate_hz = framing.sample_rate_hz;
  required.channels = static_cast<int>(array.size());
  required.min_frames = framing.window;
  for (const std::filesystem::path& path : paths_) {
    clips_.push_back(io::read_audio_file(path, required));
    for (std::size_t f = 0; f < frame_count(clips_.back().frames, framing); ++f) {
      frames_.push_back({clips_.size() - 1, f});
      if (gate_frame(window(frames_.size() - 1), channels_, gate).verdict != GateVerdict::open) {
        frames_.pop_back();
        ++gated_;
      }
    }
  }
  if (max_frames > 0 && frames_.size() > max_frames) {
    std::vector<Frame> kept;
    for (std::size_t i = 0; i < max_frames; ++i)
      kept.push_back(frames_[i * frames_.size() / max_frames]);
    frames_ = std::move(kept);
  }
}

std::span<const float> RecordingFrames::window(std::size_t i) const {
  const Frame& frame = frames_[i];
  return {clips_[frame.clip].interleaved.data() + frame_start(frame.index, framing_) * channels_,
          framing_.window * channels_};
}

std::string RecordingFrames::describe(std::size_t i) const {
  return paths_[frames_[i].clip].stem().string() + " frame " + std::to_string(frames_[i].index);
}

LikelihoodDifference int8_float_difference(const RecordingFrames& frames,
                                           FeatureExtractor& extractor, Network& reference,
                                           Network& quantized, const std::string& label) {
  std::vector<float> x(extractor.output_size()), y(kAzimuthBins), y8(kAzimuthBins);
  LikelihoodDifference result;
  double total = 0.0;
  ProgressBar progress(label, frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    extractor.compute(frames.window(i), x);
    reference.forward(x, y);
    quantized.forward(x, y8);
    for (std::size_t a = 0; a < kAzimuthBins; ++a) {
      const double d = std::abs(static_cast<double>(y8[a]) - y[a]);
      total += d;
      if (d > result.largest) result = {d, 0.0, i, a};
    }
    progress.update(i + 1);
  }
  progress.finish();
  const double count = static_cast<double>(frames.size() * kAzimuthBins);
  result.mean = count > 0 ? total / count : 0.0;
  return result;
}

}  // namespace earshot::tools
