#pragma once
// One simulated clip per index, a pure function of the spec's seed and the index (so
// clips can be made on any number of threads, in any order, with the same bytes): a
// shoebox room with an RT60, the array at a random place, height and heading, 0..N
// sources of recorded or synthetic speech around it, the robot's own noise from the
// noise sources its geometry declares (never from a random direction), diffuse, sensor
// and optional point noises, mixed at a drawn SNR and brought to a drawn level, with
// the ground truth of every source. Some clips are digital silence or near-silence.

#include <filesystem>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/sim/dataset_spec.hpp"
#include "earshot/sim/room_acoustics.hpp"
#include "earshot/sim/scene.hpp"
#include "earshot/sim/voice_activity.hpp"

namespace earshot::sim {

struct GeneratedSource {
  std::size_t id = 0;
  double azimuth_deg = 0, elevation_deg = 0, distance_m = 0;  // seen from the array
  std::vector<Interval> active;                               // clip samples
  std::string signal;  // the speech file, or "espeak:<voice>:<pitch>:<speed>" (or flite:)
};

struct GeneratedClip {
  std::string name;
  std::vector<float> audio;  // interleaved, channels x samples
  std::size_t samples = 0;
  std::vector<GeneratedSource> sources;
  double snr_db = 0;
  double rt60_s = 0;
  Vec3 room_size;
  // "speech" (at least one source), "noise" (no source), "silence" (all zeros) or
  // "near-silence" (sensor noise only).
  std::string kind = "noise";
  double level_dbfs = 0;  // peak the clip was brought to (> 0: clipped; near-silence: RMS)
  bool clipped = false;
  std::vector<Vec3> ego_noise;  // where the robot's noise sources were (array frame)
  // Or, with recorded ego-noise: which recording, from which frame of it (48 kHz; it
  // repeats when shorter than the clip), and the gain its samples have in `audio` (before
  // the channel mismatch).
  std::string ego_recording;
  std::size_t ego_recording_offset = 0;
  double ego_recording_gain = 0;
  std::size_t point_noises = 0;
};

class Draw;  // the clip's random draws (dataset_generator.cpp)

class DatasetGenerator {
 public:
  // Loads (and resamples) the spec's speech files once; `scratch` holds espeak-ng's
  // temporary output. Throws FileError for unreadable speech or array files.
  DatasetGenerator(DatasetSpec spec, std::filesystem::path scratch);

  const DatasetSpec& spec() const { return spec_; }
  const ArrayGeometry& array() const { return array_; }
  // Thread-safe; throws std::runtime_error when the geometry makes placing a source
  // impossible (naming the spec key to change).
  GeneratedClip generate(std::size_t index) const;
  // The length generate(index) will have, without rendering anything.
  std::size_t clip_samples(std::size_t index) const;

 private:
  void render_sources(Draw& draw, const Room& room, const PlacedArray& placed, GeneratedClip& clip,
                      std::vector<float>& speech, std::vector<std::uint8_t>& speech_active) const;
  Vec3 place_source(Draw& draw, const Room& room, const PlacedArray& placed,
                    const GeneratedClip& clip, GeneratedSource& source) const;
  std::vector<float> source_signal(Draw& draw, GeneratedSource& source) const;
  std::vector<float> render_noise(Draw& draw, const Room& room, const PlacedArray& placed,
                                  GeneratedClip& clip) const;
  // Returns the gain it applied to every sample (before the channel mismatch).
  double bring_to_level(Draw& draw, GeneratedClip& clip) const;
  std::vector<float> recorded_ego_noise(Draw& draw, GeneratedClip& clip) const;

  DatasetSpec spec_;
  std::filesystem::path scratch_;
  ArrayGeometry array_;
  std::vector<std::vector<float>> speech_;      // 48 kHz, unit active RMS
  std::vector<std::vector<float>> recordings_;  // ego-noise, 48 kHz, interleaved
};

}  // namespace earshot::sim
