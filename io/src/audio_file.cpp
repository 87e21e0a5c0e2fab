#include "earshot/io/audio_file.hpp"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <regex>
#include <string>

namespace earshot::io {

namespace {

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};

// libsndfile opens a WAV/AIFF whose data chunk is cut short and quietly reads what is
// there; only its header log says so ("data : 1152000 (should be 599920)").
struct ChunkShortfall {
  unsigned long long declared_bytes = 0;
  unsigned long long present_bytes = 0;
};

std::optional<ChunkShortfall> truncated_data_chunk(SNDFILE* file) {
  char log[8192] = {};
  sf_command(file, SFC_GET_LOG_INFO, log, sizeof log);
  static const std::regex data_line(R"((?:^|\n)(?:data|SSND)\s*:\s*(\d+)\s*\(should be (\d+)\))");
  std::cmatch m;
  if (!std::regex_search(log, m, data_line)) return std::nullopt;
  ChunkShortfall shortfall{std::stoull(m[1].str()), std::stoull(m[2].str())};
  if (shortfall.present_bytes >= shortfall.declared_bytes) return std::nullopt;
  return shortfall;
}

}  // namespace

struct AudioFileReader::File {
  std::unique_ptr<SNDFILE, SndfileCloser> handle;
};

AudioFileReader::AudioFileReader(const std::filesystem::path& path,
                                 const AudioRequirements& required)
    : path_(path), file_(std::make_unique<File>()) {
  require_file(path, "an audio file (WAV or FLAC)");
  SF_INFO info{};
  file_->handle.reset(sf_open(path.c_str(), SFM_READ, &info));
  if (!file_->handle) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      throw FileError(quoted(path) + ": no such file");
    }
    throw FileError(quoted(path) + ": cannot read as audio: " + sf_strerror(nullptr) +
                    " (expected a WAV or FLAC file)");
  }
  if (required.sample_rate_hz != 0 && info.samplerate != required.sample_rate_hz) {
    throw FileError(quoted(path) + ": sample rate " + std::to_string(info.samplerate) +
                    " Hz, expected " + std::to_string(required.sample_rate_hz) + " Hz");
  }
  if (info.channels != required.channels) {
    throw FileError(quoted(path) + ": " + std::to_string(info.channels) + " channel(s), expected " +
                    std::to_string(required.channels));
  }
  if (info.frames <= 0) {
    throw FileError(quoted(path) + ": holds no samples (empty file), expected at least " +
                    std::to_string(required.min_frames) + " frames");
  }
  if (const auto cut = truncated_data_chunk(file_->handle.get())) {
    const unsigned long long declared_frames =
        static_cast<unsigned long long>(info.frames) * cut->declared_bytes / cut->present_bytes;
    throw FileError(quoted(path) + ": truncated: the header declares " +
                    std::to_string(declared_frames) + " frames (" +
                    std::to_string(cut->declared_bytes) + " data bytes), the file holds " +
                    std::to_string(info.frames) + " (" + std::to_string(cut->present_bytes) +
                    " bytes); expected a complete file (was the recording closed properly?)");
  }
  frames_ = static_cast<std::size_t>(info.frames);
  if (frames_ < required.min_frames) {
    throw FileError(quoted(path) + ": " + std::to_string(frames_) + " frames, expected at least " +
                    std::to_string(required.min_frames));
  }
  sample_rate_hz_ = info.samplerate;
  channels_ = info.channels;
}

AudioFileReader::~AudioFileReader() = default;
AudioFileReader::AudioFileReader(AudioFileReader&&) noexcept = default;
AudioFileReader& AudioFileReader::operator=(AudioFileReader&&) noexcept = default;

void AudioFileReader::rewind() {
  if (sf_seek(file_->handle.get(), 0, SEEK_SET) != 0) {
    throw FileError(quoted(path_) +
                    ": cannot seek back to its start: " + sf_strerror(file_->handle.get()));
  }
  position_ = 0;
}

std::size_t AudioFileReader::read(std::span<float> interleaved) {
  const auto channels = static_cast<std::size_t>(channels_);
  const std::size_t wanted = std::min(interleaved.size() / channels, frames_ - position_);
  if (wanted == 0) return 0;
  const sf_count_t got =
      sf_readf_float(file_->handle.get(), interleaved.data(), static_cast<sf_count_t>(wanted));
  const int decode_error = sf_error(file_->handle.get());
  if (got != static_cast<sf_count_t>(wanted) || decode_error != SF_ERR_NO_ERROR) {
    const std::string why = decode_error != SF_ERR_NO_ERROR
                                ? std::string(": ") + sf_strerror(file_->handle.get())
                                : std::string();
    const std::size_t read_so_far = position_ + static_cast<std::size_t>(got < 0 ? 0 : got);
    throw FileError(quoted(path_) + ": truncated or corrupt: header declares " +
                    std::to_string(frames_) + " frames, " + std::to_string(read_so_far) +
                    " could be read" + why);
  }
  for (std::size_t n = 0; n < wanted * channels; ++n) {
    if (!std::isfinite(interleaved[n])) {
      throw FileError(quoted(path_) + ": non-finite sample at frame " +
                      std::to_string(position_ + n / channels) + ", expected finite values");
    }
    if (std::abs(interleaved[n]) > kMaxSampleMagnitude) {
      // Finite but absurd (a float file of 1e30s): every covariance would overflow and
      // every method would drop or garble every frame without a word.
      char text[160];
      std::snprintf(text, sizeof text,
                    ": sample %g at frame %zu, beyond +-%g (full scale is +-1): not audio",
                    static_cast<double>(interleaved[n]), position_ + n / channels,
                    static_cast<double>(kMaxSampleMagnitude));
      throw FileError(quoted(path_) + text);
    }
  }
  position_ += wanted;
  return wanted;
}

AudioClip read_audio_file(const std::filesystem::path& path, const AudioRequirements& required) {
  AudioFileReader reader(path, required);
  AudioClip clip;
  clip.sample_rate_hz = reader.sample_rate_hz();
  clip.channels = reader.channels();
  clip.frames = reader.frames();
  clip.interleaved.resize(clip.frames * static_cast<std::size_t>(clip.channels));
  (void)reader.read(clip.interleaved);  // all of it, or it throws
  return clip;
}

void write_wav16(const std::filesystem::path& path, std::span<const float> interleaved,
                 int channels, int sample_rate_hz) {
  const std::filesystem::path temporary = path.string() + ".partial";
  SF_INFO info{};
  info.samplerate = sample_rate_hz;
  info.channels = channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* file = sf_open(temporary.c_str(), SFM_WRITE, &info);
  if (file == nullptr) {
    throw FileError(quoted(path) + ": cannot create (" + sf_strerror(nullptr) + ")");
  }
  // Clip rather than wrap around: libsndfile scales floats of full scale 1.0.
  sf_command(file, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  const auto frames =
      static_cast<sf_count_t>(interleaved.size() / static_cast<std::size_t>(channels));
  const sf_count_t written = sf_writef_float(file, interleaved.data(), frames);
  const int closed = sf_close(file);
  std::error_code ec;
  if (written != frames || closed != 0) {
    std::filesystem::remove(temporary, ec);
    throw FileError(quoted(path) + ": writing failed (disk full?)");
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw FileError(quoted(path) + ": cannot move the finished file into place");
  }
}

}  // namespace earshot::io
