// The external sort of evaluation outcomes: the same multiset, by non-increasing score,
// whether it fits in memory or spills to temporary files merged over several levels.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "earshot/io/outcome_sorter.hpp"

namespace earshot::io {
namespace {

std::vector<ScoredOutcome> random_outcomes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> grid(0, 500), kind(0, 2);  // many equal scores
  std::vector<ScoredOutcome> out(n);
  for (ScoredOutcome& o : out) {
    o.score = grid(rng) / 500.0 - 0.2;  // some below zero
    o.kind = static_cast<ScoredOutcome::Kind>(kind(rng));
  }
  return out;
}

// (score, kind) pairs sorted the same way, for comparing multisets.
std::vector<std::pair<double, int>> canonical(const std::vector<ScoredOutcome>& v) {
  std::vector<std::pair<double, int>> out;
  for (const ScoredOutcome& o : v) out.push_back({o.score, static_cast<int>(o.kind)});
  std::sort(out.begin(), out.end());
  return out;
}

void expect_sorted_copy(std::size_t n, std::size_t chunk, std::size_t least_runs) {
  const std::vector<ScoredOutcome> input = random_outcomes(n, static_cast<unsigned>(n + chunk));
  OutcomeSorter sorter(chunk);
  for (const ScoredOutcome& o : input) sorter.add(o);
  std::vector<ScoredOutcome> output;
  sorter.drain([&output](const ScoredOutcome& o) { output.push_back(o); });
  ASSERT_EQ(output.size(), input.size());
  for (std::size_t k = 1; k < output.size(); ++k) {
    ASSERT_LE(output[k].score, output[k - 1].score) << k;
  }
  EXPECT_EQ(canonical(output), canonical(input));
  EXPECT_GE(sorter.runs_written(), least_runs);
}

TEST(OutcomeSorter, InMemoryWhenItFits) { expect_sorted_copy(5000, 1 << 18, 0); }

TEST(OutcomeSorter, SpillsAndMergesOneLevel) { expect_sorted_copy(5000, 1000, 5); }

// 20,000 outcomes in runs of 7: 2,857 runs, merged 16 at a time over three levels.
TEST(OutcomeSorter, SpillsAndMergesSeveralLevels) {
  expect_sorted_copy(20000, 7, 2857 + 2857 / 16 + 2857 / 256);
}

TEST(OutcomeSorter, NothingAddedDrainsNothing) {
  OutcomeSorter sorter(3);
  std::size_t visited = 0;
  sorter.drain([&visited](const ScoredOutcome&) { ++visited; });
  EXPECT_EQ(visited, 0u);
}

}  // namespace
}  // namespace earshot::io
