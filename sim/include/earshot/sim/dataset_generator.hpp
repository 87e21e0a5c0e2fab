#pragma once
// One simulated clip per index, a pure function of the spec's seed and the index (so
// clips can be made on any number of threads, in any order, with the same bytes): a
// shoebox room with an RT60, the array at a random place, height and heading, 0..N
// sources of recorded or synthetic speech around it, the robot's fan noise, diffuse
// and sensor noise, mixed at a drawn SNR, with the ground truth of every source.

#include <filesystem>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/sim/dataset_spec.hpp"
#include "earshot/sim/voice_activity.hpp"

namespace earshot::sim {

struct GeneratedSource {
  std::size_t id = 0;
  double azimuth_deg = 0, elevation_deg = 0, distance_m = 0;  // seen from the array
  std::vector<Interval> active;                               // clip samples
  std::string signal;  // the speech file, or "espeak:<voice>:<pitch>:<speed>"
};

struct GeneratedClip {
  std::string name;
  std::vector<float> audio;  // interleaved, channels x samples
  std::size_t samples = 0;
  std::vector<GeneratedSource> sources;
  double snr_db = 0;
  double rt60_s = 0;
  Vec3 room_size;
};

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
  DatasetSpec spec_;
  std::filesystem::path scratch_;
  ArrayGeometry array_;
  std::vector<std::vector<float>> speech_;  // 48 kHz, unit active RMS
};

}  // namespace earshot::sim
