// The SIMD feature paths on the reference clips (another simulator's): every frame's
// GCCFB and GCC-PHAT within 1e-5 of the frame's largest value of the scalar reference's.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/framing.hpp"
#include "earshot/core/isa.hpp"
#include "earshot/io/audio_file.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

std::vector<float> all_frames(const io::AudioClip& clip, FeatureKind kind,
                              const FeatureKernels& k) {
  const FeatureConfig config;
  FeatureExtractor extractor(ArrayGeometry::pepper(), config, kind, k);
  const std::size_t frames = frame_count(clip.frames, config);
  std::vector<float> out(frames * extractor.output_size());
  for (std::size_t f = 0; f < frames; ++f) {
    extractor.compute(
        {clip.interleaved.data() + frame_start(f, config) * 4, extractor.input_size()},
        {out.data() + f * extractor.output_size(), extractor.output_size()});
  }
  return out;
}

TEST(SimdFeaturesOnRealInput, EveryPathMatchesTheScalarReference) {
  io::AudioRequirements required;
  required.sample_rate_hz = 48000;
  required.channels = 4;
  std::size_t compared = 0;
  for (const char* name : {"ref_one_speaker.wav", "ref_two_speakers.wav", "ref_noise_only.wav"}) {
    const io::AudioClip clip = io::read_audio_file(testing::test_data(name), required);
    for (FeatureKind kind : {FeatureKind::gccfb, FeatureKind::gcc_phat}) {
      const std::vector<float> reference = all_frames(clip, kind, scalar_feature_kernels());
      const std::size_t frame_size = kind == FeatureKind::gccfb ? 6 * 40 * 51 : 6 * 51;
      for (Isa isa : usable_isas()) {
        if (isa == Isa::scalar) continue;
        const testing::FrameComparison c = testing::compare_frames(
            all_frames(clip, kind, feature_kernels(isa)), reference, frame_size);
        EXPECT_LE(c.worst_relative_error, 1e-5)
            << name << " " << to_string(kind) << " on " << to_string(isa) << ": frame "
            << c.worst_frame << " index " << c.worst_index << " " << c.value << " vs "
            << c.reference;
        ++compared;
      }
    }
  }
  if (compared == 0) GTEST_SKIP() << "no SIMD path runs here";
}

}  // namespace
}  // namespace earshot
