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
