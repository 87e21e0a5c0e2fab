// Our features against the ones the seed authors' own code (apkit) computes for the
// reference clips: every frame within 1e-4 of that frame's largest reference value.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/core/mel_filterbank.hpp"
#include "earshot/io/audio_file.hpp"
#include "earshot/io/npy_file.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

struct ReferenceCase {
  std::string clip;
  FeatureKind kind;
};

void PrintTo(const ReferenceCase& c, std::ostream* os) {
  *os << c.clip << " " << to_string(c.kind);
}

std::string case_name(const ::testing::TestParamInfo<ReferenceCase>& info) {
  return info.param.clip + "_" + to_string(info.param.kind);
}

class ReferenceFeatures : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(ReferenceFeatures, MatchAuthorsCodeOnEveryFrame) {
  const ReferenceCase& c = GetParam();
  const FeatureConfig config;
  const io::AudioClip clip =
      io::read_audio_file(testing::test_data(c.clip + ".wav"), io::AudioRequirements{});
  const io::NpyArray reference =
      io::read_npy(testing::test_data(c.clip + "_" + to_string(c.kind) + ".npy"));

  FeatureExtractor extractor(ArrayGeometry::pepper(), config, c.kind);
  const std::size_t frames = frame_count(clip.frames, config);
  std::vector<std::size_t> shape{frames};
  for (std::size_t d : extractor.frame_shape()) shape.push_back(d);
  ASSERT_EQ(reference.shape, shape);

  const std::size_t per_frame = extractor.output_size();
  std::vector<float> features(frames * per_frame);
  for (std::size_t f = 0; f < frames; ++f) {
    extractor.compute({clip.interleaved.data() + frame_start(f, config) * 4, 4 * config.window},
                      {features.data() + f * per_frame, per_frame});
  }
  const testing::FrameComparison worst =
      testing::compare_frames(features, reference.values, per_frame);
  EXPECT_LE(worst.worst_relative_error, 1e-4)
      << "frame " << worst.worst_frame << " value " << worst.worst_index << ": " << worst.value
      << " vs reference " << worst.reference;
  RecordProperty("worst_relative_error", std::to_string(worst.worst_relative_error));
}

INSTANTIATE_TEST_SUITE_P(AllClips, ReferenceFeatures,
                         ::testing::Values(ReferenceCase{"ref_one_speaker", FeatureKind::gccfb},
                                           ReferenceCase{"ref_one_speaker", FeatureKind::gcc_phat},
                                           ReferenceCase{"ref_two_speakers", FeatureKind::gccfb},
                                           ReferenceCase{"ref_two_speakers", FeatureKind::gcc_phat},
                                           ReferenceCase{"ref_noise_only", FeatureKind::gccfb},
                                           ReferenceCase{"ref_noise_only", FeatureKind::gcc_phat}),
                         case_name);

TEST(ReferenceMelWeights, MatchAuthorsTriangles) {
  const io::NpyArray reference = io::read_npy(testing::test_data("mel_fbank_weights.npy"));
  ASSERT_EQ(reference.shape, (std::vector<std::size_t>{40, 1365}));
  const std::vector<double> ours = MelFilterbank(FeatureConfig{}).unnormalized_dense();
  ASSERT_EQ(ours.size(), reference.values.size());
  for (std::size_t i = 0; i < ours.size(); ++i) {
    ASSERT_NEAR(ours[i], reference.values[i], 1e-6) << "band " << i / 1365 << " bin " << i % 1365;
  }
}

}  // namespace
}  // namespace earshot
