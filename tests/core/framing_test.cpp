#include <gtest/gtest.h>

#include "earshot/core/framing.hpp"

namespace earshot {
namespace {

TEST(Framing, CountsWholeFramesOnly) {
  const FeatureConfig config;
  EXPECT_EQ(frame_count(0, config), 0u);
  EXPECT_EQ(frame_count(8191, config), 0u);
  EXPECT_EQ(frame_count(8192, config), 1u);
  EXPECT_EQ(frame_count(12287, config), 1u);
  EXPECT_EQ(frame_count(12288, config), 2u);
  // The reference clips: 3 s at 48 kHz give 34 frames.
  EXPECT_EQ(frame_count(144000, config), 34u);
}

TEST(Framing, FrameTimeIsItsLastSample) {
  const FeatureConfig config;
  EXPECT_EQ(frame_start(3, config), 3u * 4096u);
  EXPECT_DOUBLE_EQ(frame_time_s(0, config), 8191.0 / 48000.0);
  EXPECT_DOUBLE_EQ(frame_time_s(2, config), (2.0 * 4096.0 + 8191.0) / 48000.0);
  // The middle of the window: halfway between its first and last samples.
  EXPECT_DOUBLE_EQ(frame_middle_s(0, config), 4095.5 / 48000.0);
  EXPECT_DOUBLE_EQ(frame_middle_s(2, config), (2.0 * 4096.0 + 4095.5) / 48000.0);
}

TEST(FeatureConfig, BinsAndValidation) {
  FeatureConfig config;
  EXPECT_EQ(config.gccfb_bins(), 1365u);  // bins below 8 kHz: 8000 * 8192 / 48000 = 1365.3
  EXPECT_EQ(config.spectrum_bins(), 4097u);
  EXPECT_EQ(config.delay_count(), 51u);
  EXPECT_NO_THROW(config.validate());
  config.window = 6000;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = {};
  config.mel_max_hz = 30000.0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace earshot
