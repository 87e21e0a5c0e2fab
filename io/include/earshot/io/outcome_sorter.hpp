#pragma once
// The outcomes of a whole evaluation set by decreasing score, in bounded memory: up to
// `chunk` outcomes are held and sorted; beyond, sorted runs go to anonymous temporary
// files (std::tmpfile, in /tmp: removed when closed, or when the process dies) and merged on
// the way out, at most kFanIn at a time. `earshot eval` sorts every prediction of a set
// by score, which for a long recording no longer fits in memory.

#include <cstddef>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

#include "earshot/core/evaluation.hpp"

namespace earshot::io {

class OutcomeSorter {
 public:
  static constexpr std::size_t kDefaultChunk = std::size_t{1} << 18;  // 4 MiB of outcomes
  static constexpr std::size_t kFanIn = 16;                           // runs merged at once

  explicit OutcomeSorter(std::size_t chunk = kDefaultChunk);
  ~OutcomeSorter();
  OutcomeSorter(const OutcomeSorter&) = delete;
  OutcomeSorter& operator=(const OutcomeSorter&) = delete;

  // Throws FileError when a temporary file cannot be made or written (a full disk).
  void add(const ScoredOutcome& outcome);
  // Every outcome added, by non-increasing score (equal scores in no particular order);
  // once, after the last add.
  void drain(const std::function<void(const ScoredOutcome&)>& visit);

  std::size_t runs_written() const { return runs_written_; }  // for tests: did it spill?

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  using Run = std::unique_ptr<std::FILE, FileCloser>;

  void spill();
  Run merge(std::vector<Run> runs, const std::vector<ScoredOutcome>* in_memory,
            const std::function<void(const ScoredOutcome&)>* visit);

  std::size_t chunk_;
  std::vector<ScoredOutcome> held_;
  std::vector<std::vector<Run>> levels_;  // levels_[k]: runs of about chunk * kFanIn^k
  std::size_t runs_written_ = 0;
};

}  // namespace earshot::io
