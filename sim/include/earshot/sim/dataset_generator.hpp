#pragma once
// One simulated clip per index, a pure function of the spec's seed and the index (so
// clips can be made on any number of threads, in any order, with the same bytes): a
// shoebox room with an RT60, the array at a random place, height and heading, 0..N
// sources of recorded or synthetic speech around it, the robot's own noise from the
// noise sources its geometry declares (never from a random direction), diffuse, sensor
// and optional point noises, mixed at a drawn SNR and brought to a drawn level, with
// the ground truth of every source. Some clips are digital silence or near-silence.

#include <algorithm>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/sim/dataset_spec.hpp"
#include "earshot/sim/room_acoustics.hpp"
#include "earshot/sim/scene.hpp"
#include "earshot/sim/voice_activity.hpp"
#include "earshot/sim/voice_change.hpp"

namespace earshot::sim {

struct GeneratedSource {
  std::size_t id = 0;
  // Seen from the array at the clip's start (a walker: where it starts).
  double azimuth_deg = 0, elevation_deg = 0, distance_m = 0;
  std::vector<Interval> active;  // clip samples
  std::string signal;            // the speech file, or "espeak:<voice>:<pitch>:<speed>" (or flite:)
  VoiceChange voice_change;      // what sources.speech_speed and speech_shelf_db drew
  // Room coordinates at the clip's start; a walker goes at `velocity` (m/s) for the
  // first walk_s seconds of the clip, then stands (zero velocity: it stands throughout).
  Vec3 start_in_room;
  Vec3 velocity;
  double walk_s = 0;
  Vec3 position_at(double time_s) const {
    const double t = std::clamp(time_s, 0.0, walk_s);
    return {start_in_room.x + velocity.x * t, start_in_room.y + velocity.y * t,
            start_in_room.z + velocity.z * t};
  }
  bool moving() const { return velocity.x != 0 || velocity.y != 0 || velocity.z != 0; }
};

// The head's yaw over a clip (radians, relative to the robot's base): linear between
// knots, held before the first and after the last. One knot: the head stays still.
struct HeadTrajectory {
  struct Knot {
    double time_s;
    double yaw_rad;
  };
  std::vector<Knot> knots{{0.0, 0.0}};
  double yaw_at(double time_s) const;
  bool turns() const { return knots.size() > 1; }
};

// Where each source is, frame by frame, in the array's (head's) frame and in the robot
// base's: azimuths at the middle of each frame's window (docs/DESIGN.md's framing).
struct SourceTrack {
  std::vector<double> head_azimuth_deg;
  std::vector<double> base_azimuth_deg;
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
  // The robot: the array's place in the room, its base's heading (radians about the
  // room's z), and its head's yaw over the clip.
  Vec3 array_position;
  double base_yaw_rad = 0;
  HeadTrajectory head;
  // One per source, in the order of `sources` (empty for clips without sources).
  std::vector<SourceTrack> tracks;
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
  HeadTrajectory draw_head_turns(Draw& draw, double clip_s) const;
  void draw_walk(Draw& draw, const Room& room, const GeneratedClip& clip,
                 GeneratedSource& source) const;
  // Renders `source` (a noise: a still GeneratedSource) through the room: at once when
  // neither it nor the head moves, else block by block (render_moving_in_room).
  std::vector<float> render(const Room& room, const GeneratedClip& clip, const Directivity& pattern,
                            const GeneratedSource& source, std::span<const float> dry,
                            std::size_t start, Draw& draw) const;
  std::vector<SourceTrack> source_tracks(const GeneratedClip& clip) const;

  DatasetSpec spec_;
  std::filesystem::path scratch_;
  ArrayGeometry array_;
  std::vector<std::vector<float>> speech_;      // 48 kHz, unit active RMS
  std::vector<std::vector<float>> recordings_;  // ego-noise, 48 kHz, interleaved
};

}  // namespace earshot::sim
