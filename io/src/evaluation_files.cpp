#include "earshot/io/evaluation_files.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <string_view>

namespace earshot::io {

namespace {

// Reads a CSV file line by line; every error names the file and the line.
class CsvReader {
 public:
  CsvReader(const std::filesystem::path& path, std::string_view expected_header)
      : CsvReader(path, std::array<std::string_view, 2>{expected_header, {}}) {}
  // A file with one of two headers (the second may be empty); header() says which.
  CsvReader(const std::filesystem::path& path, std::array<std::string_view, 2> headers)
      : path_((require_file(path, "a CSV file"), path)), in_(path) {
    if (!in_) throw FileError(quoted(path) + ": cannot open");
    std::string expected = "'" + std::string(headers[0]) + "'";
    if (!headers[1].empty()) expected += " or '" + std::string(headers[1]) + "'";
    std::string header;
    if (!next(header))
      throw FileError(quoted(path) + ": empty file, expected the header " + expected);
    if (header != headers[0] && (headers[1].empty() || header != headers[1])) {
      fail("header '" + header + "', expected " + expected);
    }
    header_ = header == headers[0] ? 0 : 1;
  }
  std::size_t header() const { return header_; }

  // The fields of the next non-empty line; false at the end of the file.
  bool next_row(std::vector<std::string>& fields, std::size_t expected_fields) {
    std::string line;
    do {
      if (!next(line)) return false;
    } while (line.empty());
    fields.clear();
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(line.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (fields.size() != expected_fields) {
      fail(std::to_string(fields.size()) + " columns, expected " + std::to_string(expected_fields));
    }
    return true;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(quoted(path_) + ":" + std::to_string(line_) + ": " + what);
  }

  std::size_t to_index(const std::string& text, const char* column) const {
    std::size_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) {
      fail(std::string(column) + " '" + text + "', expected a non-negative integer");
    }
    return value;
  }

  double to_number(const std::string& text, const char* column) const {
    try {
      std::size_t used = 0;
      const double value = std::stod(text, &used);
      if (used == text.size() && std::isfinite(value)) return value;
    } catch (const std::exception&) {
    }
    fail(std::string(column) + " '" + text + "', expected a finite number");
  }

  double to_azimuth(const std::string& text) const {
    const double a = to_number(text, "azimuth");
    if (!(a > -180.0 && a <= 180.0)) {
      fail("azimuth " + text + " out of range, expected degrees in (-180, 180]");
    }
    return a;
  }

 private:
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }

  std::filesystem::path path_;
  std::ifstream in_;
  std::size_t line_ = 0;
  std::size_t header_ = 0;
};

}  // namespace

namespace {

// "a;b;c" -> its fields (none for "").
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  if (text.empty()) return items;
  std::size_t start = 0;
  while (true) {
    const std::size_t semicolon = text.find(';', start);
    items.push_back(text.substr(start, semicolon - start));
    if (semicolon == std::string::npos) break;
    start = semicolon + 1;
  }
  return items;
}

}  // namespace

namespace {

constexpr std::array<std::string_view, 2> kTruthHeaders{
    "clip,frame,n_sources,azimuths_deg", "clip,frame,n_sources,azimuths_deg,speaker_ids"};
constexpr std::array<std::string_view, 2> kPredictionHeaders{
    "clip,frame,azimuth_deg,score", "clip,frame,azimuth_deg,score,track_id"};

struct TruthRow {
  std::string clip;
  std::size_t frame = 0;
  std::vector<double> azimuths;
  std::vector<std::uint32_t> ids;  // with the speaker_ids column only
};

// The next row of a ground truth, checked; false at the end.
bool next_truth_row(CsvReader& csv, TruthRow& row) {
  const bool with_ids = csv.header() == 1;
  std::vector<std::string> f;
  if (!csv.next_row(f, with_ids ? 5 : 4)) return false;
  if (f[0].empty()) csv.fail("empty clip name");
  row.clip = f[0];
  row.frame = csv.to_index(f[1], "frame");
  const std::size_t n = csv.to_index(f[2], "n_sources");
  row.azimuths.clear();
  for (const std::string& a : split_list(f[3])) row.azimuths.push_back(csv.to_azimuth(a));
  if (row.azimuths.size() != n) {
    csv.fail("n_sources is " + std::to_string(n) + " but " + std::to_string(row.azimuths.size()) +
             " azimuth(s) are given");
  }
  row.ids.clear();
  if (with_ids) {
    for (const std::string& id : split_list(f[4])) {
      const std::size_t value = csv.to_index(id, "speaker_ids");
      if (value > 0xffffffffu) csv.fail("speaker id " + id + " beyond 4294967295");
      if (std::find(row.ids.begin(), row.ids.end(), value) != row.ids.end()) {
        csv.fail("speaker id " + id + " twice in one frame");
      }
      row.ids.push_back(static_cast<std::uint32_t>(value));
    }
    if (row.ids.size() != n) {
      csv.fail("n_sources is " + std::to_string(n) + " but " + std::to_string(row.ids.size()) +
               " speaker id(s) are given");
    }
  }
  return true;
}

struct PredictionRow {
  FrameKey key;
  TrackedPrediction prediction;  // track_id 0 in a file without the column
};

// The next row of a prediction file, checked on its own (not against a truth).
bool next_prediction_row(CsvReader& csv, PredictionRow& row) {
  const bool tracked = csv.header() == 1;
  std::vector<std::string> f;
  if (!csv.next_row(f, tracked ? 5 : 4)) return false;
  row.key = {f[0], csv.to_index(f[1], "frame")};
  row.prediction = {csv.to_azimuth(f[2]), csv.to_number(f[3], "score"), 0};
  if (tracked) {
    const std::size_t id = csv.to_index(f[4], "track_id");
    if (id > 0xffffffffu) csv.fail("track_id " + f[4] + " beyond 4294967295");
    row.prediction.track_id = static_cast<std::uint32_t>(id);
  }
  return true;
}

// One speaker cannot be two places in a frame: refused for the per-frame metrics too,
// which would otherwise count the copy as a detection.
void check_track_unique(const CsvReader& csv, const std::vector<TrackedPrediction>& frame,
                        const PredictionRow& row) {
  for (const TrackedPrediction& other : frame) {
    if (other.track_id == row.prediction.track_id) {
      csv.fail("track " + std::to_string(row.prediction.track_id) + " twice in frame " +
               std::to_string(row.key.second) + " of clip " + row.key.first);
    }
  }
}

void require_track_column(const CsvReader& csv) {
  if (csv.header() != 1) {
    csv.fail(
        "no track_id column: track metrics need `earshot localize --track`'s CSV "
        "(clip,frame,azimuth_deg,score,track_id)");
  }
}

}  // namespace

GroundTruth read_ground_truth(const std::filesystem::path& path) {
  CsvReader csv(path, kTruthHeaders);
  GroundTruth truth;
  std::set<std::string> clips;
  TruthRow row;
  while (next_truth_row(csv, row)) {
    const FrameKey key{row.clip, row.frame};
    if (csv.header() == 1) truth.speaker_ids.emplace(key, std::move(row.ids));
    if (!truth.frames.emplace(key, std::move(row.azimuths)).second) {
      csv.fail("clip " + row.clip + " frame " + std::to_string(row.frame) + " appears twice");
    }
    clips.insert(row.clip);
  }
  if (truth.frames.empty()) throw FileError(quoted(path) + ": no frames after the header");
  truth.clips = clips.size();
  return truth;
}

namespace {

// Every prediction row, with its track id (0 in a file without the column).
std::map<FrameKey, std::vector<TrackedPrediction>> read_prediction_rows(
    const std::filesystem::path& path, const GroundTruth& truth, bool require_tracks) {
  // `earshot localize --track` adds a track_id column; the per-frame metrics do not use
  // it, but it is checked like every other field.
  CsvReader csv(path, kPredictionHeaders);
  if (require_tracks) require_track_column(csv);
  std::set<std::string> known_clips;
  for (const auto& [key, azimuths] : truth.frames) known_clips.insert(key.first);
  std::map<FrameKey, std::vector<TrackedPrediction>> predictions;
  PredictionRow row;
  while (next_prediction_row(csv, row)) {
    const auto& [clip, frame] = row.key;
    if (known_clips.count(clip) == 0) csv.fail("clip '" + clip + "' is not in the ground truth");
    if (truth.frames.count(row.key) == 0) {
      csv.fail("clip " + clip + " has no frame " + std::to_string(frame) + " in the ground truth");
    }
    std::vector<TrackedPrediction>& rows = predictions[row.key];
    if (csv.header() == 1) check_track_unique(csv, rows, row);
    rows.push_back(row.prediction);
  }
  return predictions;
}

}  // namespace

std::map<FrameKey, std::vector<ScoredAzimuth>> read_predictions(const std::filesystem::path& path,
                                                                const GroundTruth& truth) {
  std::map<FrameKey, std::vector<TrackedPrediction>> rows =
      read_prediction_rows(path, truth, false);
  // Frame by frame, each frame's rows freed once converted: the file's predictions are in
  // memory once, not twice.
  std::map<FrameKey, std::vector<ScoredAzimuth>> predictions;
  while (!rows.empty()) {
    auto node = rows.extract(rows.begin());
    std::vector<ScoredAzimuth> out;
    out.reserve(node.mapped().size());
    for (const TrackedPrediction& p : node.mapped()) out.push_back({p.azimuth_deg, p.score});
    predictions.emplace_hint(predictions.end(), std::move(node.key()), std::move(out));
  }
  return predictions;
}

std::map<FrameKey, std::vector<TrackedPrediction>> read_tracked_predictions(
    const std::filesystem::path& path, const GroundTruth& truth) {
  return read_prediction_rows(path, truth, true);
}

struct FrameStream::State {
  State(const std::filesystem::path& truth_path, const std::filesystem::path& predictions_path)
      : truth_file(truth_path),
        truth(truth_path, kTruthHeaders),
        predictions(predictions_path, kPredictionHeaders) {}

  // The next prediction row, read ahead and kept until its frame comes.
  const PredictionRow* peek() {
    if (!has_pending && !predictions_done) {
      has_pending = next_prediction_row(predictions, pending);
      predictions_done = !has_pending;
    }
    return has_pending ? &pending : nullptr;
  }

  std::filesystem::path truth_file;
  CsvReader truth;
  CsvReader predictions;
  PredictionRow pending;
  bool has_pending = false;
  bool predictions_done = false;
  TruthRow row;
  std::set<std::string> finished_clips;  // one name per clip: the only state that grows
  std::string clip;
  std::size_t frame = 0;
  std::size_t frames = 0;
  std::vector<TrackedPrediction> frame_predictions;  // of the last frame
};

FrameStream::FrameStream(const std::filesystem::path& truth,
                         const std::filesystem::path& predictions)
    : state_(std::make_unique<State>(truth, predictions)) {}

FrameStream::~FrameStream() = default;

bool FrameStream::has_speaker_ids() const { return state_->truth.header() == 1; }
void FrameStream::require_track_ids() const { require_track_column(state_->predictions); }
const std::string& FrameStream::clip() const { return state_->clip; }
const std::vector<std::uint32_t>& FrameStream::speaker_ids() const { return state_->row.ids; }
const std::vector<TrackedPrediction>& FrameStream::tracked_predictions() const {
  return state_->frame_predictions;
}

std::size_t FrameStream::clips() const {
  return state_->finished_clips.size() + (state_->frames > 0 ? 1 : 0);
}

bool FrameStream::next(EvaluatedFrame& out) {
  State& s = *state_;
  if (!next_truth_row(s.truth, s.row)) {
    if (s.frames == 0) throw FileError(quoted(s.truth_file) + ": no frames after the header");
    if (s.peek() != nullptr) {
      throw NotInTruthOrder("a prediction after the truth's last frame");
    }
    return false;
  }
  if (s.frames == 0 || s.row.clip != s.clip) {
    if (s.frames > 0) s.finished_clips.insert(s.clip);
    if (s.finished_clips.count(s.row.clip) > 0) {
      throw NotInTruthOrder("the truth's clip " + s.row.clip + " comes back");
    }
    s.clip = s.row.clip;
  } else if (s.row.frame <= s.frame) {
    throw NotInTruthOrder("the truth's frames of clip " + s.clip + " do not increase");
  }
  s.frame = s.row.frame;
  ++s.frames;
  out.true_azimuths_deg = s.row.azimuths;
  out.predictions.clear();
  s.frame_predictions.clear();
  while (const PredictionRow* p = s.peek()) {
    const auto& [clip, index] = p->key;
    if (clip == s.clip && index == s.frame) {
      if (s.predictions.header() == 1) check_track_unique(s.predictions, s.frame_predictions, *p);
      s.frame_predictions.push_back(p->prediction);
      out.predictions.push_back({p->prediction.azimuth_deg, p->prediction.score});
      s.has_pending = false;
      continue;
    }
    const bool later = clip == s.clip ? index > s.frame : s.finished_clips.count(clip) == 0;
    if (!later) throw NotInTruthOrder("prediction of clip " + clip + " out of the truth's order");
    break;  // it belongs to a frame still to come
  }
  return true;
}

std::vector<JointStateRow> read_joint_states(const std::filesystem::path& path) {
  CsvReader csv(path, "time_s,HeadYaw,HeadPitch");
  std::vector<JointStateRow> rows;
  std::vector<std::string> fields;
  constexpr double kTurn = 2 * 3.14159265358979323846;
  while (csv.next_row(fields, 3)) {
    JointStateRow row;
    row.time_s = csv.to_number(fields[0], "time_s");
    row.pose.yaw_rad = csv.to_number(fields[1], "HeadYaw");
    row.pose.pitch_rad = csv.to_number(fields[2], "HeadPitch");
    if (std::abs(row.pose.yaw_rad) > kTurn || std::abs(row.pose.pitch_rad) > kTurn) {
      csv.fail("a joint angle beyond a full turn: radians expected");
    }
    if (!rows.empty() && row.time_s <= rows.back().time_s) {
      csv.fail("time_s " + fields[0] + " does not follow the previous row's");
    }
    rows.push_back(row);
  }
  if (rows.empty()) throw FileError(quoted(path) + ": no joint state, expected at least one row");
  return rows;
}

std::vector<EvaluatedFrame> join(const GroundTruth& truth,
                                 std::map<FrameKey, std::vector<ScoredAzimuth>>&& predictions) {
  std::vector<EvaluatedFrame> frames;
  frames.reserve(truth.frames.size());
  for (const auto& [key, azimuths] : truth.frames) {
    EvaluatedFrame frame{azimuths, {}};
    if (const auto it = predictions.find(key); it != predictions.end())
      frame.predictions = std::move(it->second);  // moved, not copied
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace earshot::io
