#include "sim_command.hpp"

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <new>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/io/atomic_file.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/error.hpp"
#include "earshot/sim/dataset_generator.hpp"
#include "earshot/sim/voice_activity.hpp"
#include "progress_bar.hpp"

namespace earshot::tools {

namespace {

struct SimOptions {
  std::string spec;
  std::string out;
  unsigned jobs = 0;
  bool force = false;
  bool plan = false;
  std::optional<std::uint64_t> seed;  // instead of the spec's [dataset] seed
  std::optional<std::size_t> clips;   // instead of its clip count
};

// What one clip contributes to the CSV files.
struct ClipRows {
  std::string sources, frames, clip;
  // Specs with [motion] only: frames in the base frame, the walkers, the joint states.
  std::string frames_base, motion, joints;
  double seconds = 0;
  std::size_t frame_count = 0;
  std::vector<std::string> voices;  // voice_of() each source
};

// Who speaks: a recording's speaker ("<corpus>_<speaker>_<id>.flac" -> "<corpus>_<speaker>",
// each "unknown" speaker's file counted on its own), a synthetic voice without its pitch
// and speed ("espeak:en-us+f3").
std::string voice_of(const std::string& signal) {
  if (signal.starts_with("espeak:") || signal.starts_with("flite:")) {
    const std::size_t first = signal.find(':');
    return signal.substr(0, signal.find(':', first + 1));
  }
  const std::size_t first = signal.find('_');
  const std::size_t second = first == std::string::npos ? first : signal.find('_', first + 1);
  if (second == std::string::npos) return signal;
  const std::string speaker = signal.substr(0, second);
  return speaker.ends_with("_unknown") ? signal : speaker;
}

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

// "x:y:z" of each of the robot's noise sources in the clip (array frame, metres), ';'-joined.
std::string ego_noise_text(const std::vector<Vec3>& positions) {
  std::string text;
  for (const Vec3& p : positions) {
    text += (text.empty() ? "" : ";") + format("%.4f", p.x) + ":" + format("%.4f", p.y) + ":" +
            format("%.4f", p.z);
  }
  return text;
}

// An azimuth in (-180, 180] printed with `decimals`: a value that rounds to -180 is
// printed as 180 (-179.96 as "-180.0" was refused by every reader of the truth).
std::string azimuth_text(double azimuth_deg, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, azimuth_deg);
  const std::string printed = text;
  return printed.starts_with("-180") && std::stod(printed) <= -180.0 ? printed.substr(1) : printed;
}

// frames.csv's rows of one clip.
std::string frames_text(const std::string& clip, const std::vector<sim::FrameTruthRow>& truth) {
  std::string text;
  for (const sim::FrameTruthRow& row : truth) {
    std::string azimuths, ids;
    for (double a : row.azimuths_deg)
      azimuths += (azimuths.empty() ? "" : ";") + azimuth_text(a, 1);
    for (std::size_t id : row.speaker_ids) ids += (ids.empty() ? "" : ";") + std::to_string(id);
    text += clip + "," + std::to_string(row.frame) + "," + std::to_string(row.azimuths_deg.size()) +
            "," + azimuths + "," + ids + "\n";
  }
  return text;
}

// `moving`: the spec has [motion], and the base-frame truth and joint states are written.
ClipRows rows_of(const sim::GeneratedClip& clip, double fs, bool moving) {
  ClipRows rows;
  std::vector<sim::SourceActivity> activity;
  for (const sim::GeneratedSource& s : clip.sources) {
    rows.voices.push_back(voice_of(s.signal));
    std::string intervals;
    for (const sim::Interval& i : s.active) {
      intervals += (intervals.empty() ? "" : ";") +
                   format("%.3f", static_cast<double>(i.start) / fs) + "-" +
                   format("%.3f", static_cast<double>(i.end) / fs);
    }
    const double start = s.active.empty() ? 0 : static_cast<double>(s.active.front().start) / fs;
    const double end = s.active.empty() ? 0 : static_cast<double>(s.active.back().end) / fs;
    rows.sources += clip.name + "," + std::to_string(s.id) + "," + azimuth_text(s.azimuth_deg, 3) +
                    "," + format("%.3f", s.elevation_deg) + "," + format("%.3f", s.distance_m) +
                    "," + format("%.3f", start) + "," + format("%.3f", end) + "," + intervals +
                    "," + s.signal + "," + format("%.4f", s.voice_change.speed) + "," +
                    format("%.2f", s.voice_change.low_shelf_db) + "," +
                    format("%.2f", s.voice_change.high_shelf_db) + "\n";
    const bool moves = s.moving() || clip.head.turns();
    activity.push_back(
        {s.id, s.azimuth_deg, s.active,
         moves ? clip.tracks[activity.size()].head_azimuth_deg : std::vector<double>{}});
    if (s.moving()) {
      const double heading = std::atan2(s.velocity.y, s.velocity.x) - clip.base_yaw_rad;
      rows.motion += clip.name + "," + std::to_string(s.id) + "," +
                     format("%.3f", std::hypot(s.velocity.x, s.velocity.y)) + "," +
                     format("%.3f", s.walk_s) + "," +
                     format("%.1f", wrap_azimuth_deg(heading * 180.0 / std::numbers::pi)) + "\n";
    }
  }
  const FeatureConfig framing;
  const std::vector<sim::FrameTruthRow> truth = sim::frame_truth(activity, clip.samples, framing);
  rows.frames = frames_text(clip.name, truth);
  rows.frame_count = truth.size();
  if (moving) {
    // The same truth in the robot base's frame: the head's turns taken out.
    for (std::size_t k = 0; k < activity.size(); ++k) {
      activity[k].azimuth_per_frame_deg = clip.tracks[k].base_azimuth_deg;
    }
    rows.frames_base = frames_text(clip.name, sim::frame_truth(activity, clip.samples, framing));
    // The head's yaw as the joint states it implies, at 100 Hz (HeadPitch stays 0).
    for (std::size_t n = 0; n * 480 < clip.samples; ++n) {
      const double t = static_cast<double>(n) / 100.0;
      rows.joints += format("%.2f", t) + "," + format("%.6f", clip.head.yaw_at(t)) + ",0\n";
    }
  }
  rows.seconds = static_cast<double>(clip.samples) / fs;
  rows.clip = clip.name + "," + format("%.3f", rows.seconds) + "," + format("%.3f", clip.rt60_s) +
              "," + format("%.2f", clip.room_size.x) + "," + format("%.2f", clip.room_size.y) +
              "," + format("%.2f", clip.room_size.z) + "," + format("%.2f", clip.snr_db) + "," +
              std::to_string(clip.sources.size()) + "," + clip.kind + "," +
              (std::isfinite(clip.level_dbfs) ? format("%.2f", clip.level_dbfs) : "-inf") + "," +
              (clip.clipped ? "1" : "0") + "," + std::to_string(clip.point_noises) + "," +
              ego_noise_text(clip.ego_noise) + "," +
              (clip.ego_recording.empty()
                   ? std::string()
                   : clip.ego_recording + "@" + std::to_string(clip.ego_recording_offset)) +
              "\n";
  return rows;
}

// --jobs as asked, but never more threads than clips or than the machine has cores: more
// would only share the cores, each holding a clip's buffers (hundreds of MB).
unsigned thread_count(unsigned asked, std::size_t clips) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const auto most =
      static_cast<unsigned>(std::min<std::size_t>(cores, std::max<std::size_t>(clips, 1)));
  if (asked == 0) return most;
  if (asked > most) {
    std::fprintf(stderr, "earshot sim: --jobs %u capped at %u (%s)\n", asked, most,
                 most == cores ? "the machine's cores" : "one thread per clip");
  }
  return std::min(asked, most);
}

void write_text_atomically(const std::filesystem::path& path, const std::string& header,
                           const std::vector<ClipRows>& rows, std::string ClipRows::*field) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << header << "\n";
    for (const ClipRows& r : rows) out << r.*field;
  });
}

// Sizes a data set (clips, seconds, frames) without rendering it.
void print_plan(const sim::DatasetSpec& spec) {
  sim::DatasetSpec lengths_only = spec;
  lengths_only.speech_files.clear();      // the plan needs no speech loaded
  lengths_only.noise_recordings.clear();  // nor noise
  const sim::DatasetGenerator generator(lengths_only, std::filesystem::temp_directory_path());
  const FeatureConfig framing;
  double seconds = 0;
  std::size_t frames = 0;
  for (std::size_t k = 0; k < spec.clips; ++k) {
    const std::size_t samples = generator.clip_samples(k);
    seconds += static_cast<double>(samples) / 48000.0;
    frames += frame_count(samples, framing);
  }
  std::printf("%s (plan): %zu clips, %.1f s of audio, %zu frames\n", spec.name.c_str(), spec.clips,
              seconds, frames);
}

void run_sim(const SimOptions& options) {
  sim::DatasetSpec spec = sim::read_dataset_spec(options.spec);
  // Clip k is a function of (seed, k) alone: --clips N makes the spec's first N clips, and
  // --seed S the clips of the same spec seeded S (a fresh set per training epoch).
  if (options.seed) spec.seed = *options.seed;
  if (options.clips) spec.clips = *options.clips;
  if (options.plan) {
    print_plan(spec);
    return;
  }
  const std::filesystem::path out = options.out;
  if (std::filesystem::exists(out / "frames.csv") && !options.force) {
    throw io::FileError(io::quoted(out) +
                        ": already holds a data set (frames.csv); choose another "
                        "folder or pass --force to replace it");
  }
  // --force replaces the data set whole: frames.csv first (it marks a complete set), then
  // everything else it wrote, so that no clip or truth of the old set (a bigger one, or
  // one with motion) is left beside the new.
  if (std::filesystem::exists(out / "frames.csv")) {
    for (const char* name : {"frames.csv", "frames_base.csv", "motion.csv", "sources.csv",
                             "clips.csv", "audio", "joints"}) {
      std::filesystem::remove_all(out / name);
    }
  }
  std::filesystem::create_directories(out / "audio");
  // A spec with motion also writes the truth in the robot base's frame, the walkers, and
  // the head's joint states of each clip (README, "Moving speakers and a turning head").
  const bool moving = spec.moving_fraction > 0 || spec.head_turn_fraction > 0;
  if (moving) std::filesystem::create_directories(out / "joints");
  const std::filesystem::path scratch = out / ".scratch";
  std::filesystem::create_directories(scratch);
  // The scratch folder goes on every way out, a failure included.
  struct ScratchRemover {
    std::filesystem::path path;
    ~ScratchRemover() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  } scratch_remover{scratch};
  // Every clip allocates and frees some hundred megabytes of buffers; glibc would hand
  // them back to the kernel and fault them in again, clip after clip (a tenth of the
  // time). A hint only: a libc that refuses it just runs slower.
  mallopt(M_MMAP_THRESHOLD, 16 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  const sim::DatasetGenerator generator(spec, scratch);
  const unsigned jobs = thread_count(options.jobs, spec.clips);

  // Clips are independent functions of (seed, index): any thread, any order, same bytes.
  std::vector<ClipRows> rows(spec.clips);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  const auto start = std::chrono::steady_clock::now();
  auto work = [&] {
    while (true) {
      const std::size_t k = next.fetch_add(1);
      if (k >= spec.clips) return;
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error) return;
      }
      try {
        const sim::GeneratedClip clip = generator.generate(k);
        io::write_wav16(out / "audio" / (clip.name + ".wav"), clip.audio,
                        static_cast<int>(generator.array().size()), 48000);
        rows[k] = rows_of(clip, 48000.0, moving);
        if (moving) {
          io::write_file_atomically(out / "joints" / (clip.name + ".csv"), [&](std::ostream& o) {
            o << "time_s,HeadYaw,HeadPitch\n" << rows[k].joints;
          });
          rows[k].joints.clear();
        }
      } catch (const std::bad_alloc&) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) {
          error = std::make_exception_ptr(std::runtime_error(
              "clip " + std::to_string(k) + ": out of memory with " + std::to_string(jobs) +
              " clips rendered at once; try a smaller --jobs"));
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
      done.fetch_add(1);
    }
  };
  std::vector<std::thread> threads;
  try {
    for (unsigned j = 0; j < jobs; ++j) threads.emplace_back(work);
  } catch (const std::system_error& e) {
    next.store(spec.clips);  // the threads already running take no new clip
    for (std::thread& t : threads) t.join();
    throw std::runtime_error("cannot start thread " + std::to_string(threads.size() + 1) + " of " +
                             std::to_string(jobs) + " (" + e.what() + "); try a smaller --jobs");
  }
  {
    ProgressBar bar("sim " + spec.name, spec.clips);
    while (done.load() < spec.clips) {
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error) break;
      }
      bar.update(done.load());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    for (std::thread& t : threads) t.join();
    bar.finish();
  }
  if (error) std::rethrow_exception(error);

  write_text_atomically(
      out / "sources.csv",
      "clip,source_id,azimuth_deg,elevation_deg,distance_m,start_s,end_s,active_s,signal,speed,"
      "low_shelf_db,high_shelf_db",
      rows, &ClipRows::sources);
  write_text_atomically(out / "clips.csv",
                        "clip,seconds,rt60_s,room_x,room_y,room_z,snr_db,n_sources,kind,"
                        "level_dbfs,clipped,point_noises,ego_noise_m,ego_recording",
                        rows, &ClipRows::clip);
  if (moving) {
    write_text_atomically(out / "frames_base.csv", "clip,frame,n_sources,azimuths_deg,speaker_ids",
                          rows, &ClipRows::frames_base);
    write_text_atomically(out / "motion.csv", "clip,source_id,speed_m_s,walk_s,heading_deg", rows,
                          &ClipRows::motion);
  }
  // frames.csv last: its presence marks a complete data set.
  write_text_atomically(out / "frames.csv", "clip,frame,n_sources,azimuths_deg,speaker_ids", rows,
                        &ClipRows::frames);
  double seconds = 0;
  std::size_t frames = 0;
  std::set<std::string> voices, synthetic;
  for (const ClipRows& r : rows) {
    seconds += r.seconds;
    frames += r.frame_count;
    for (const std::string& v : r.voices) {
      voices.insert(v);
      if (v.find(':') != std::string::npos) synthetic.insert(v);
    }
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "%s: %zu clips, %.1f s of audio, %zu frames, %zu distinct voices (%zu recorded "
      "speakers, %zu synthetic), seed %llu, in %.1f s (%.2f s of audio per second on %u "
      "threads)\n",
      spec.name.c_str(), spec.clips, seconds, frames, voices.size(),
      voices.size() - synthetic.size(), synthetic.size(),
      static_cast<unsigned long long>(spec.seed), elapsed, seconds / elapsed, jobs);
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto options = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sim", "Simulate a data set around the robot from a spec (rooms, speech, ego-noise)");
  cmd->add_option("--spec", options->spec, "Data-set spec (TOML), e.g. data/specs/train.toml")
      ->required();
  CLI::Option* out = cmd->add_option(
      "--out", options->out, "Output folder: audio/*.wav, sources.csv, frames.csv, clips.csv");
  cmd->callback([options, out] {
    if (!options->plan && out->count() == 0) throw CLI::RequiredError("--out");
    run_sim(*options);
  });
  cmd->add_option("--jobs", options->jobs,
                  "Threads (default and most: one per core, and no more than clips)");
  cmd->add_flag("--force", options->force, "Replace a data set already in --out");
  cmd->add_option("--seed", options->seed,
                  "Seed instead of the spec's [dataset] seed (the same spec, other clips)");
  cmd->add_option("--clips", options->clips,
                  "Number of clips instead of the spec's (its first N: the same bytes)")
      ->check(CLI::Range(std::size_t{1}, sim::kMaxClips));
  cmd->add_flag("--plan", options->plan,
                "Only print the data set's size (clips, seconds, frames); render nothing");
}

}  // namespace earshot::tools
