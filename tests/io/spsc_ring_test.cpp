// The capture ring: single-threaded semantics at the boundaries, the drop-and-count
// policy, and a two-thread stress test with a checksum (also run under TSan in CI).

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

#include "earshot/io/spsc_ring.hpp"

namespace earshot::io {
namespace {

static_assert(alignof(SpscRing<float>) >= kCacheLine);

std::vector<int> iota(int first, std::size_t n) {
  std::vector<int> v(n);
  std::iota(v.begin(), v.end(), first);
  return v;
}

TEST(SpscRing, RejectsCapacitiesThatAreNotPowersOfTwo) {
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(1), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(12), std::invalid_argument);
  EXPECT_NO_THROW(SpscRing<int>(16));
}

TEST(SpscRing, EmptyFullAndExactFit) {
  SpscRing<int> ring(8);
  std::vector<int> out(1);
  EXPECT_FALSE(ring.try_read(out));         // empty
  EXPECT_TRUE(ring.try_write(iota(0, 8)));  // exactly full: no wasted slot
  EXPECT_EQ(ring.read_available(), 8u);
  EXPECT_FALSE(ring.try_write(iota(8, 1)));  // full: dropped, counted
  EXPECT_EQ(ring.dropped_writes(), 1u);
  EXPECT_EQ(ring.dropped_items(), 1u);
  std::vector<int> all(8);
  ASSERT_TRUE(ring.try_read(all));
  EXPECT_EQ(all, iota(0, 8));
  EXPECT_FALSE(ring.try_read(out));
}

TEST(SpscRing, BulkWritesAndReadsWrapAround) {
  SpscRing<int> ring(8);
  int next_write = 0, next_read = 0;
  // Chunk sizes that put the wrap point everywhere in the buffer.
  for (int round = 0; round < 50; ++round) {
    const std::size_t n = 1 + static_cast<std::size_t>(round % 7);
    ASSERT_TRUE(ring.try_write(iota(next_write, n)));
    next_write += static_cast<int>(n);
    std::vector<int> out(n);
    ASSERT_TRUE(ring.try_read(out));
    EXPECT_EQ(out, iota(next_read, n)) << "round " << round;
    next_read += static_cast<int>(n);
  }
  EXPECT_EQ(ring.dropped_writes(), 0u);
}

TEST(SpscRing, AWriteThatDoesNotFitIsDroppedWholeAndLeavesDataIntact) {
  SpscRing<int> ring(8);
  ASSERT_TRUE(ring.try_write(iota(0, 5)));
  EXPECT_FALSE(ring.try_write(iota(100, 4)));  // 3 free
  EXPECT_EQ(ring.dropped_items(), 4u);
  ASSERT_TRUE(ring.try_write(iota(5, 3)));
  std::vector<int> out(8);
  ASSERT_TRUE(ring.try_read(out));
  EXPECT_EQ(out, iota(0, 8));
}

TEST(SpscRing, ReadOfMoreThanIsWaitingReadsNothing) {
  SpscRing<int> ring(16);
  ASSERT_TRUE(ring.try_write(iota(0, 3)));
  std::vector<int> out(4);
  EXPECT_FALSE(ring.try_read(out));
  EXPECT_EQ(ring.read_available(), 3u);
}

TEST(SpscRing, DiscardSkipsToTheNewest) {
  SpscRing<int> ring(16);
  ASSERT_TRUE(ring.try_write(iota(0, 10)));
  EXPECT_EQ(ring.discard(6), 6u);
  std::vector<int> out(4);
  ASSERT_TRUE(ring.try_read(out));
  EXPECT_EQ(out, iota(6, 4));
  EXPECT_EQ(ring.discard(5), 0u);
}

// A producer writes a numbered sequence in random chunk sizes, the consumer reads in
// other random sizes; every value must arrive once, in order, unless its whole chunk
// was dropped (counted). The checksum of what was written equals what was read plus
// what was dropped.
TEST(SpscRing, TwoThreadStressKeepsOrderAndAccountsForEverySample) {
  constexpr std::uint32_t kTotal = 4'000'000;
  SpscRing<std::uint32_t> ring(1u << 12);
  std::uint64_t written_sum = 0, dropped_sum = 0;
  std::thread producer([&] {
    std::mt19937 rng(1);
    std::uniform_int_distribution<std::uint32_t> size(1, 700);
    std::vector<std::uint32_t> chunk;
    for (std::uint32_t next = 0; next < kTotal;) {
      const std::uint32_t n = std::min(size(rng), kTotal - next);
      chunk.resize(n);
      std::iota(chunk.begin(), chunk.end(), next);
      const std::uint64_t sum = std::accumulate(chunk.begin(), chunk.end(), std::uint64_t{0});
      written_sum += sum;
      if (!ring.try_write(chunk)) dropped_sum += sum;
      next += n;
      if (n % 5 == 0) std::this_thread::yield();
    }
  });
  std::uint64_t read_sum = 0;
  std::uint64_t read_count = 0;
  bool ordered = true;
  std::int64_t last = -1;
  {
    std::mt19937 rng(2);
    std::uniform_int_distribution<std::size_t> size(1, 900);
    std::vector<std::uint32_t> out;
    // Until every sample is accounted for, read or dropped by the producer.
    while (read_count + ring.dropped_items() < kTotal) {
      out.resize(size(rng));
      if (!ring.try_read(out)) {
        out.resize(1);  // fewer waiting than asked for: take what trickles in
        if (!ring.try_read(out)) {
          std::this_thread::yield();
          continue;
        }
      }
      for (std::uint32_t v : out) {
        ordered = ordered && static_cast<std::int64_t>(v) > last;
        last = v;
        read_sum += v;
      }
      read_count += out.size();
    }
  }
  producer.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(read_count + ring.dropped_items(), kTotal);
  EXPECT_EQ(read_sum + dropped_sum, written_sum);
}

}  // namespace
}  // namespace earshot::io
