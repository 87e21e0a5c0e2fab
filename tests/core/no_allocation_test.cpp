// No heap allocation per frame in steady state: every network method, features
// included, runs frames under a counting global operator new (this binary only).

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <optional>
#include <random>
#include <vector>

#include "earshot/core/baselines.hpp"
#include "earshot/core/doa_coding.hpp"
#include "earshot/core/isa.hpp"
#include "earshot/core/likelihood_average.hpp"
#include "earshot/core/speaker_tracker.hpp"
#include "earshot/io/model_file.hpp"
#include "support/test_support.hpp"

// g++ 12 sees the free() in our replacement delete as mismatched with the new it inlined.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace earshot {
namespace {

// Allocations during three frames after a warm-up one.
std::size_t allocations_per_three_frames(Localizer& localizer) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> dist(-0.3f, 0.3f);
  std::vector<float> window(localizer.input_size());
  std::vector<float> scores(kAzimuthBins);
  for (float& s : window) s = dist(rng);
  localizer.localize(window, scores);  // warm-up: anything made lazily happens here
  const std::size_t before = g_allocations.load();
  for (int frame = 0; frame < 3; ++frame) {
    for (float& s : window) s = dist(rng);
    localizer.localize(window, scores);
  }
  return g_allocations.load() - before;
}

TEST(NoAllocation, PerFrameOfEachBaselineWithWhiteNoise) {
  for (BaselineMethod m : {BaselineMethod::srp_phat, BaselineMethod::srp_nonlin,
                           BaselineMethod::mvdr_snr, BaselineMethod::sevd_music}) {
    auto localizer = make_baseline(m, ArrayGeometry::pepper());
    EXPECT_EQ(allocations_per_three_frames(*localizer), 0u) << to_string(m);
  }
}

class NoAllocation : public ::testing::TestWithParam<NetworkArchitecture> {};

TEST_P(NoAllocation, PerFrameOfANetworkMethodInInt8AndFloatOnEveryIsa) {
  for (Precision precision : {Precision::int8, Precision::float32}) {
    for (Isa isa : usable_isas()) {
      io::NetworkOptions options;
      options.precision = precision;
      options.isa = isa;
      auto localizer = io::load_network_localizer(io::shipped_model_path(GetParam()),
                                                  ArrayGeometry::pepper(), options);
      EXPECT_EQ(allocations_per_three_frames(*localizer), 0u)
          << to_string(precision) << " on " << to_string(isa);
    }
  }
}

TEST(NoAllocation, PerFrameOfTheSpeakerTracker) {
  // Births, confirmations, coasting and deaths, all inside the tracker's fixed arrays.
  SpeakerTracker tracker;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> anywhere(-180.0, 180.0);
  std::array<Prediction, 10> peaks{};
  const std::size_t before = g_allocations.load();
  for (int f = 0; f < 500; ++f) {
    const std::size_t n = static_cast<std::size_t>(f % 11) % 4;
    for (std::size_t k = 0; k < n; ++k) {
      peaks[k] = {k == 0 ? 30.0 : anywhere(rng), 0.9f, 0};
    }
    tracker.update({peaks.data(), n}, f * 0.085);
  }
  EXPECT_EQ(g_allocations.load() - before, 0u);
}

TEST(NoAllocation, PerFrameOfTheLikelihoodAverage) {
  // Filling the ring, wrapping it, turning by a pose, a change of frame and a clear.
  LikelihoodAverage average(5);
  std::vector<float> map(kAzimuthBins, 0.5f);
  const std::size_t before = g_allocations.load();
  for (int f = 0; f < 20; ++f) {
    std::optional<HeadPose> pose;
    if (f >= 10) pose = HeadPose{0.01 * f, 0.02};
    if (f == 15) average.clear();
    average.add(map, pose);
  }
  EXPECT_EQ(g_allocations.load() - before, 0u);
}

TEST(NoAllocation, TheCounterSeesAnAllocation) {
  const std::size_t before = g_allocations.load();
  auto probe = std::make_unique<std::vector<float>>(10);
  EXPECT_EQ(g_allocations.load() - before, 2u);  // the vector object and its buffer
}

INSTANTIATE_TEST_SUITE_P(Shipped, NoAllocation,
                         ::testing::Values(NetworkArchitecture::mlp_gcc,
                                           NetworkArchitecture::cnn_gccfb,
                                           NetworkArchitecture::tsnn_gccfb),
                         [](const auto& param_info) {
                           return testing::test_name(to_string(param_info.param));
                         });

}  // namespace
}  // namespace earshot
