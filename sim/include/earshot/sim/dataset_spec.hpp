#pragma once
// The simulator's data-set specification, a TOML file (data/specs/*.toml documents every
// key). Unknown keys, wrong types, empty or reversed ranges, impossible geometry and
// missing speech files are refused with a FileError naming the file and the key.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace earshot::sim {

struct Range {
  double min = 0;
  double max = 0;
};

// The most clips a data set may hold, in a spec or on `earshot sim --clips`.
inline constexpr std::size_t kMaxClips = 10'000'000;

struct DatasetSpec {
  // [dataset]
  std::string name;
  std::uint64_t seed = 1;
  std::size_t clips = 10;
  Range clip_seconds{4.0, 6.0};
  // [room]
  std::array<double, 3> size_min{3.0, 3.0, 2.4};
  std::array<double, 3> size_max{8.0, 7.0, 3.5};
  Range rt60{0.2, 0.8};
  double absorption_jitter = 0.1;  // relative, drawn per wall
  // [array]
  std::string geometry = "pepper";          // 'pepper' or a geometry file
  std::string directivity = "subcardioid";  // a full cardioid hides rear sources
  Range height{1.1, 1.3};
  double wall_margin = 0.5;  // metres between the array and any wall
  // [sources]
  std::vector<double> count_weights{1, 1, 1};  // relative weight of 0, 1, 2, ... sources
  Range distance{0.5, 2.0};
  Range elevation_deg{-39.0, 56.0};
  double min_separation_deg = 20.0;
  std::filesystem::path speech_dir;          // resolved against the spec's folder
  std::vector<std::string> speech_files;     // names in speech_dir
  double synthetic_fraction = 0.3;           // share of sources from espeak-ng
  std::vector<std::string> voices{"en-us"};  // espeak-ng languages
  std::vector<std::string> variants;         // espeak-ng voice variants ("f3", "Alicia")
  std::vector<std::string> flite_voices;     // flite's voices ("slt", "rms", ...)
  double flite_fraction = 0;                 // share of synthetic speakers from flite
  Range pitch{35, 65};
  Range speed{140, 180};
  std::vector<std::string> texts;
  // Every speaker's dry signal changed (voice_change.hpp), drawn per speaker: played this
  // many times faster, and each of its two shelves set to a gain drawn from this range.
  // At [1, 1] and [0, 0] nothing is drawn, and a spec makes the clips it made before.
  Range speech_speed{1.0, 1.0};
  Range speech_shelf_db{0.0, 0.0};
  // [noise]
  Range snr_db{0.0, 20.0};
  // The robot's own noise comes from the noise sources its array geometry declares
  // ([[noise_source]], e.g. Pepper's fan behind the microphones), never from a random
  // direction; the diffuse background is relative to it.
  Range diffuse_to_fan_db{-10.0, 0.0};
  double sensor_db = -30.0;  // sensor noise relative to the rest of the noise
  // Extra broadband point noises at random places in the room (not the robot's), per
  // clip, at a level relative to the robot's own noise; clips.csv counts them.
  std::size_t point_noises = 0;
  // Recordings of the robot's own noise, made on the robot (the array's channels, any
  // length, any rate: resampled to 48 kHz), resolved against the spec's folder. When
  // given, each clip's ego-noise is a random stretch of one of them instead of the
  // declared noise sources; the SNR drawn sets its level.
  std::vector<std::filesystem::path> noise_recordings;
  Range point_noise_db{-10.0, 0.0};
  // [levels]: shares of clips that are digital silence (all zeros) or near-silence
  // (sensor noise only, at near_silence_dbfs RMS), both without any source; the peak
  // level of every other clip (dBFS); a per-channel gain mismatch of up to +-this many
  // dB; and the share of clips driven into clipping (peak +3..+12 dBFS, clipped at
  // full scale).
  double silence_fraction = 0;
  double near_silence_fraction = 0;
  Range near_silence_dbfs{-90.0, -60.0};
  Range level_dbfs{-6.0, -6.0};
  double channel_mismatch_db = 0;
  double clipping_fraction = 0;
  // [motion]: the share of speakers who walk (a straight path at a speed drawn from
  // walk_speed, m/s, inside the room and never nearer the array than sources.distance's
  // minimum) and the share of clips in which the robot turns its head (from one yaw in
  // head_yaw to the next at a speed drawn from head_speed, deg/s, holding in between),
  // rendered by impulse responses updated every motion_update_s and cross-faded. Both 0:
  // every clip is still, and made exactly as without the section.
  double moving_fraction = 0;
  Range walk_speed{0.3, 1.5};
  double head_turn_fraction = 0;
  Range head_speed_deg_s{20.0, 60.0};
  Range head_yaw_deg{-60.0, 60.0};
  double motion_update_s = 0.02;
};

// Reads and checks a spec; throws FileError naming the file and key.
DatasetSpec read_dataset_spec(const std::filesystem::path& path);

}  // namespace earshot::sim
