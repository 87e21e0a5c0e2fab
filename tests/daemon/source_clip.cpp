#include "daemon/source_clip.hpp"

#include <gtest/gtest.h>
#include <sndfile.h>

#include <numbers>
#include <vector>

#include "earshot/core/array_geometry.hpp"

namespace earshot::testing {

std::filesystem::path write_source_clip(const TempDir& dir, std::size_t samples,
                                        const std::string& name) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const std::vector<float> clip =
      plane_wave(pepper, direction_from_angles(kSourceAzimuth * std::numbers::pi / 180.0, 0.2), 8u,
                 samples, -1, 2e-3f);
  const auto path = dir / name;
  SF_INFO info{};
  info.samplerate = 48000;
  info.channels = 4;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  EXPECT_NE(f, nullptr) << path;
  sf_writef_float(f, clip.data(), static_cast<sf_count_t>(samples));
  sf_close(f);
  return path;
}

}  // namespace earshot::testing
