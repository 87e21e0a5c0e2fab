// The shipped networks on the reference clips (made by another simulator, not ours):
// each must find the labelled speakers and stay quiet on noise.
//
// Criterion, at each model's own detection threshold xi and with its maps averaged over
// the frames xi was chosen for (earshotd's defaults; chosen on the model's validation
// split and stored in it, docs/DESIGN.md): of all (frame, true
// source) pairs of the speech clips, more than half have a prediction within 5 degrees;
// every frame of the noise-only clip has no prediction at all (no phantom speaker).

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/core/likelihood_average.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "earshot/io/model_file.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

struct ClipScore {
  std::size_t pairs = 0, found = 0;    // (frame, source) pairs; within 5 degrees
  std::size_t frames = 0, silent = 0;  // frames; frames with no prediction
};

ClipScore score_clip(Localizer& localizer, const std::string& clip, const io::GroundTruth& truth) {
  const FeatureConfig framing;
  const io::AudioClip audio =
      io::read_audio_file(testing::test_data(clip + ".wav"), io::AudioRequirements{});
  std::vector<float> scores(kAzimuthBins);
  std::array<Prediction, 10> found{};
  DecodeOptions decode;
  decode.threshold = localizer.detection_threshold().value_or(kDefaultDetectionThreshold);
  // Every frame in order, labelled or not, so that the average spans the frames before.
  LikelihoodAverage average(localizer.average_frames().value_or(1));
  ClipScore s;
  for (std::size_t f = 0; f < frame_count(audio.frames, framing); ++f) {
    localizer.localize({audio.interleaved.data() + frame_start(f, framing) * audio.channels,
                        localizer.input_size()},
                       scores);
    average.add(scores, std::nullopt);
    const auto t = truth.frames.find({clip, f});
    if (t == truth.frames.end()) continue;
    const std::size_t n = decode_likelihood(scores, decode, found);
    ++s.frames;
    s.silent += n == 0 ? 1 : 0;
    for (double azimuth : t->second) {
      ++s.pairs;
      for (std::size_t k = 0; k < n; ++k) {
        if (angular_distance_deg(found[k].azimuth_deg, azimuth) <= 5.0) {
          ++s.found;
          break;
        }
      }
    }
  }
  return s;
}

class ShippedModelOnReference : public ::testing::TestWithParam<NetworkArchitecture> {};

TEST_P(ShippedModelOnReference, FindsTheSpeakersAndIsQuietOnNoise) {
  const std::filesystem::path path = io::shipped_model_path(GetParam());
  auto localizer = io::load_network_localizer(path, ArrayGeometry::pepper());
  // Every shipped model carries its threshold, a likelihood that leaves room both ways.
  ASSERT_TRUE(localizer->detection_threshold().has_value());
  EXPECT_GT(*localizer->detection_threshold(), 0.2f);
  EXPECT_LT(*localizer->detection_threshold(), 0.8f);
  // ... and the frames it was chosen for (docs/TRAINING.md: three).
  EXPECT_EQ(localizer->average_frames(), std::optional<std::size_t>(3));
  const io::GroundTruth truth = io::read_ground_truth(testing::test_data("gt_frames.csv"));
  ClipScore speech;
  for (const char* clip : {"ref_one_speaker", "ref_two_speakers"}) {
    const ClipScore s = score_clip(*localizer, clip, truth);
    std::printf("%s on %s: %zu of %zu sources found, %zu of %zu frames silent\n",
                to_string(GetParam()), clip, s.found, s.pairs, s.silent, s.frames);
    speech.pairs += s.pairs;
    speech.found += s.found;
  }
  const ClipScore noise = score_clip(*localizer, "ref_noise_only", truth);
  std::printf("%s on ref_noise_only: %zu of %zu frames silent\n", to_string(GetParam()),
              noise.silent, noise.frames);
  ASSERT_GT(speech.pairs, 0u);
  ASSERT_GT(noise.frames, 0u);
  EXPECT_GT(2 * speech.found, speech.pairs);
  EXPECT_EQ(noise.silent, noise.frames);  // no phantom speaker at the default threshold
}

INSTANTIATE_TEST_SUITE_P(AllNetworks, ShippedModelOnReference,
                         ::testing::Values(NetworkArchitecture::tsnn_gccfb,
                                           NetworkArchitecture::cnn_gccfb,
                                           NetworkArchitecture::mlp_gcc),
                         [](const auto& param_info) {
                           return testing::test_name(to_string(param_info.param));
                         });

}  // namespace
}  // namespace earshot
