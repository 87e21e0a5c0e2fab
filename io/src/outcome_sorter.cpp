#include "earshot/io/outcome_sorter.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <queue>
#include <utility>

#include "earshot/io/error.hpp"

namespace earshot::io {

namespace {

// A run's record on disk: the score's bytes and the kind (this process reads what it wrote).
struct Record {
  double score;
  std::uint8_t kind;
};

bool by_decreasing_score(const ScoredOutcome& a, const ScoredOutcome& b) {
  return a.score > b.score;
}

[[noreturn]] void temporary_file_failed(const char* what) {
  throw FileError(
      std::string("earshot eval: cannot ") + what +
      " a temporary file of sorted outcomes (std::tmpfile, in /tmp): " + std::strerror(errno));
}

void write_record(std::FILE* f, const ScoredOutcome& o) {
  Record r;
  std::memset(&r, 0, sizeof r);  // no uninitialised padding on disk
  r.score = o.score;
  r.kind = static_cast<std::uint8_t>(o.kind);
  if (std::fwrite(&r, sizeof r, 1, f) != 1) temporary_file_failed("write");
}

// The next record of a run; false at its end.
bool read_record(std::FILE* f, ScoredOutcome& o) {
  Record r{};
  if (std::fread(&r, sizeof r, 1, f) != 1) {
    if (std::ferror(f)) temporary_file_failed("read");
    return false;
  }
  o.score = r.score;
  o.kind = static_cast<ScoredOutcome::Kind>(r.kind);
  return true;
}

}  // namespace

OutcomeSorter::OutcomeSorter(std::size_t chunk) : chunk_(std::max<std::size_t>(chunk, 1)) {
  held_.reserve(std::min(chunk_, std::size_t{1} << 16));
}

OutcomeSorter::~OutcomeSorter() = default;

void OutcomeSorter::add(const ScoredOutcome& outcome) {
  held_.push_back(outcome);
  if (held_.size() >= chunk_) spill();
}

// The held outcomes, sorted, become a run at level 0; a level with kFanIn runs is merged
// into one run of the next (each outcome is rewritten once per level: log_16 of the runs).
void OutcomeSorter::spill() {
  std::sort(held_.begin(), held_.end(), by_decreasing_score);
  Run run(std::tmpfile());
  if (!run) temporary_file_failed("create");
  for (const ScoredOutcome& o : held_) write_record(run.get(), o);
  if (std::fflush(run.get()) != 0) temporary_file_failed("write");
  ++runs_written_;
  held_.clear();
  for (std::size_t level = 0;; ++level) {
    if (levels_.size() <= level) levels_.emplace_back();
    levels_[level].push_back(std::move(run));
    if (levels_[level].size() < kFanIn) break;
    run = merge(std::move(levels_[level]), nullptr, nullptr);
    levels_[level].clear();
  }
}

// Merges runs (and the sorted in-memory outcomes) by decreasing score: into a new run, or,
// with `visit`, into the visitor (then the result is empty).
OutcomeSorter::Run OutcomeSorter::merge(std::vector<Run> runs,
                                        const std::vector<ScoredOutcome>* in_memory,
                                        const std::function<void(const ScoredOutcome&)>* visit) {
  Run out;
  if (visit == nullptr) {
    out.reset(std::tmpfile());
    if (!out) temporary_file_failed("create");
  }
  for (Run& run : runs) {
    if (std::fseek(run.get(), 0, SEEK_SET) != 0) temporary_file_failed("read");
  }
  // (next outcome, source): source runs.size() is the in-memory vector.
  using Head = std::pair<ScoredOutcome, std::size_t>;
  const auto lower = [](const Head& a, const Head& b) { return a.first.score < b.first.score; };
  std::priority_queue<Head, std::vector<Head>, decltype(lower)> heads(lower);
  std::size_t memory_next = 0;
  const auto refill = [&](std::size_t source) {
    ScoredOutcome o;
    if (source < runs.size()) {
      if (read_record(runs[source].get(), o)) heads.push({o, source});
    } else if (in_memory != nullptr && memory_next < in_memory->size()) {
      heads.push({(*in_memory)[memory_next++], source});
    }
  };
  for (std::size_t s = 0; s <= runs.size(); ++s) refill(s);
  while (!heads.empty()) {
    const auto [outcome, source] = heads.top();
    heads.pop();
    if (visit != nullptr) {
      (*visit)(outcome);
    } else {
      write_record(out.get(), outcome);
    }
    refill(source);
  }
  if (out) {
    if (std::fflush(out.get()) != 0) temporary_file_failed("write");
    ++runs_written_;
  }
  return out;
}

void OutcomeSorter::drain(const std::function<void(const ScoredOutcome&)>& visit) {
  std::sort(held_.begin(), held_.end(), by_decreasing_score);
  std::vector<Run> runs;
  for (std::vector<Run>& level : levels_) {
    for (Run& run : level) runs.push_back(std::move(run));
  }
  levels_.clear();
  if (runs.empty()) {
    for (const ScoredOutcome& o : held_) visit(o);
  } else {
    merge(std::move(runs), &held_, &visit);
  }
  held_.clear();
  held_.shrink_to_fit();
}

}  // namespace earshot::io
