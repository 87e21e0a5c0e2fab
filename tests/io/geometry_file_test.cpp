#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "earshot/io/geometry_file.hpp"
#include "support/test_support.hpp"

namespace earshot::io {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& toml_text) {
  testing::TempDir dir;
  const auto path = dir / "array.toml";
  std::ofstream(path) << toml_text;
  try {
    load_geometry_file(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GeometryFile, ShippedPepperFileEqualsBuiltIn) {
  const ArrayGeometry file = load_geometry_file(testing::source_tree("data/arrays/pepper.toml"));
  const ArrayGeometry builtin = ArrayGeometry::pepper();
  EXPECT_EQ(file.name(), "pepper");
  ASSERT_EQ(file.size(), builtin.size());
  for (std::size_t m = 0; m < file.size(); ++m) {
    EXPECT_DOUBLE_EQ(file.microphone(m).position.x, builtin.microphone(m).position.x);
    EXPECT_DOUBLE_EQ(file.microphone(m).position.y, builtin.microphone(m).position.y);
    EXPECT_DOUBLE_EQ(file.microphone(m).position.z, builtin.microphone(m).position.z);
    ASSERT_TRUE(file.microphone(m).look.has_value());
    EXPECT_DOUBLE_EQ(file.microphone(m).look->x, 1.0);
  }
  // The head's fan: 5 cm behind the microphones' centre (x = +2.3 mm), in both.
  ASSERT_EQ(file.noise_sources().size(), 1u);
  ASSERT_EQ(builtin.noise_sources().size(), 1u);
  for (const ArrayGeometry* array : {&file, &builtin}) {
    const NoiseSource& fan = array->noise_sources()[0];
    EXPECT_EQ(fan.kind, "fan");
    EXPECT_NEAR(fan.position.x, array->centroid().x - 0.05, 1e-9);
    EXPECT_DOUBLE_EQ(fan.position.y, 0.0);
    EXPECT_DOUBLE_EQ(fan.position.z, 0.0);
    EXPECT_DOUBLE_EQ(fan.jitter_m, 0.005);
  }
}

TEST(GeometryFile, NoiseSourcesAreReadAndChecked) {
  const std::string mics =
      "[[microphones]]\nposition = [0.03, 0, 0]\n[[microphones]]\nposition = [-0.03, 0, 0]\n";
  testing::TempDir dir;
  const auto path = dir / "two.toml";
  std::ofstream(path)
      << mics
      << "[[noise_source]]\nkind = 'fan'\nposition = [0, 0.02, -0.01]\n"
         "[[noise_source]]\nkind = 'fan'\nposition = [-0.05, 0, 0]\njitter = 0.01\n";
  const ArrayGeometry array = load_geometry_file(path);
  ASSERT_EQ(array.noise_sources().size(), 2u);
  EXPECT_DOUBLE_EQ(array.noise_sources()[0].position.y, 0.02);
  EXPECT_DOUBLE_EQ(array.noise_sources()[0].jitter_m, 0.0);  // default: fixed
  EXPECT_DOUBLE_EQ(array.noise_sources()[1].jitter_m, 0.01);
  EXPECT_THAT(error_of(mics + "[[noise_source]]\nkind = 'motor'\nposition = [0, 0, 0]\n"),
              HasSubstr("noise source 0: kind 'motor', expected fan"));
  EXPECT_THAT(error_of(mics + "[[noise_source]]\nkind = 'fan'\n"),
              HasSubstr("key 'noise_source[0].position': missing"));
  EXPECT_THAT(error_of(mics + "[[noise_source]]\nposition = [0, 0, 0]\n"),
              HasSubstr("key 'noise_source[0].kind': expected a string"));
  EXPECT_THAT(
      error_of(mics + "[[noise_source]]\nkind = 'fan'\nposition = [0, 0, 0]\njitter = 0.2\n"),
      HasSubstr("key 'noise_source[0].jitter': expected metres from 0 to 0.05"));
  EXPECT_THAT(error_of(mics + "[[noise_source]]\nkind = 'fan'\nposition = [0, 0, 0]\nlevel = 3\n"),
              HasSubstr("key 'noise_source[0].level': unknown key"));
  EXPECT_THAT(error_of("noise_source = 3\n" + mics),
              HasSubstr("key 'noise_source': expected [[noise_source]] tables"));
}

TEST(GeometryFile, OmnidirectionalWhenLookIsOmitted) {
  testing::TempDir dir;
  const auto path = dir / "respeaker.toml";
  std::ofstream(path) << "[[microphones]]\nposition = [0.03, 0, 0]\n"
                         "[[microphones]]\nposition = [-0.03, 0, 0]\n";
  const ArrayGeometry array = load_geometry_file(path);
  EXPECT_EQ(array.name(), "respeaker");  // the file's stem without a name key
  EXPECT_FALSE(array.microphone(0).look.has_value());
  EXPECT_EQ(array.pairs().size(), 1u);
}

TEST(GeometryFile, ErrorsNameTheKeyAndTheExpectation) {
  EXPECT_THAT(error_of("name = 'x'\n"), HasSubstr("key 'microphones'"));
  EXPECT_THAT(error_of("[[microphones]]\nposition = [1, 2]\n[[microphones]]\nposition=[0,0,0]\n"),
              HasSubstr("array.toml':2: key 'microphones[0].position': expected an array of 3"));
  EXPECT_THAT(error_of("[[microphones]]\nlook = [1, 0, 0]\n"),
              HasSubstr("key 'microphones[0].position': missing"));
  EXPECT_THAT(error_of("[[microphones]]\nposition = [0, 0, 0]\ngain = 2\n"),
              HasSubstr("key 'microphones[0].gain': unknown key"));
  EXPECT_THAT(error_of("colour = 'red'\n"), HasSubstr("key 'colour': unknown key"));
  EXPECT_THAT(error_of("[[microphones]]\nposition = [0, 0, 0]\nlook = [2, 0, 0]\n"
                       "[[microphones]]\nposition = [1, 0, 0]\n"),
              HasSubstr("microphone 0: look direction has length 2"));
  EXPECT_THAT(error_of("[[microphones]]\nposition = [0, 0, 0]\n"),
              HasSubstr("1 microphone(s), expected at least 2"));
  EXPECT_THAT(error_of("[[microphones]\n"), HasSubstr("array.toml':1: "));
  // Millimetres written where metres belong: refused, naming the file and the distance.
  EXPECT_THAT(error_of("[[microphones]]\nposition = [0, 0, 0]\n"
                       "[[microphones]]\nposition = [69, 0, 0]\n"),
              HasSubstr("array.toml': array 'array': microphones 0 and 1 are 69 m apart, more "
                        "than 2 m"));
}

TEST(GeometryFile, ResolvesBuiltInNameOrPath) {
  EXPECT_EQ(resolve_array("pepper").size(), 4u);
  try {
    resolve_array("/no/such/array.toml");
    FAIL() << "expected an error";
  } catch (const FileError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("'/no/such/array.toml': no such geometry file"));
  }
}

}  // namespace
}  // namespace earshot::io
