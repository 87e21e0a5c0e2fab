#include "earshot/core/stream_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace earshot {
namespace {

constexpr double kRate = 48000;
constexpr std::uint64_t kPeriod = 1024;

TEST(StreamClock, RecoversAJitteredLineWithDrift) {
  // A card running 50 ppm fast, stamped with +-300 us of scheduling jitter.
  StreamClock clock(kRate, 256);
  const double true_ns_per_frame = 1e9 / kRate * (1 - 50e-6);
  const std::int64_t t0 = 5'000'000'000'000;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-300e3, 300e3);
  double worst_late = 0;
  for (std::uint64_t p = 0; p < 1000; ++p) {
    const std::uint64_t index = 100 + p * kPeriod;
    const double truth = static_cast<double>(t0) + true_ns_per_frame * static_cast<double>(index);
    const auto fitted = clock.observe(index, static_cast<std::int64_t>(truth + jitter(rng)));
    if (p >= 256) worst_late = std::max(worst_late, std::abs(static_cast<double>(fitted) - truth));
  }
  // With 256 observations the fitted time is within a few percent of the jitter.
  EXPECT_LT(worst_late, 60e3);
  EXPECT_NEAR(clock.ns_per_frame(), true_ns_per_frame, true_ns_per_frame * 5e-6);
  EXPECT_EQ(clock.observations(), 256u);
}

TEST(StreamClock, SingleObservationUsesTheNominalRate) {
  StreamClock clock(kRate);
  EXPECT_EQ(clock.observe(4800, 1'000'000'000), 1'000'000'000);
  EXPECT_EQ(clock.time_of(4800 + 48000), 2'000'000'000);  // one second later
}

TEST(StreamClock, ResetForgetsTheOldLine) {
  StreamClock clock(kRate, 16);
  for (std::uint64_t p = 0; p < 16; ++p) {
    (void)clock.observe(p * kPeriod,
                        static_cast<std::int64_t>(static_cast<double>(p * kPeriod) * 1e9 / kRate));
  }
  clock.reset();
  EXPECT_EQ(clock.observations(), 0u);
  // After a 3-second jump the new line starts at the new stamp, not on the old line.
  const std::int64_t later = 3'000'000'000 + 16 * static_cast<std::int64_t>(kPeriod * 1e9 / kRate);
  EXPECT_EQ(clock.observe(16 * kPeriod, later), later);
}

TEST(StreamClock, MeaninglessStampsCannotBendTheRateBeyondTheDriftLimit) {
  // A device that stamps every period with the same time (ALSA's null plugin does).
  StreamClock clock(kRate, 64, 1e-3);
  for (std::uint64_t p = 0; p < 200; ++p) (void)clock.observe(p * kPeriod, 42);
  EXPECT_NEAR(clock.ns_per_frame(), 1e9 / kRate * (1 - 1e-3), 1e-9);
}

TEST(StreamClock, RefusesANonPositiveRate) {
  EXPECT_THROW(StreamClock(0), std::invalid_argument);
  EXPECT_THROW(StreamClock(kRate, 1), std::invalid_argument);
}

}  // namespace
}  // namespace earshot
