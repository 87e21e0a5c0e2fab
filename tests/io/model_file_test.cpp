// Model files: the forward pass of every shipped network against PyTorch's on the
// golden frames train/ exported, the checksum, and each bad file refused by name.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/likelihood_average.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/io/model_file.hpp"
#include "earshot/io/npy_file.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::vector<unsigned char> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::filesystem::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

void put_u32(std::vector<unsigned char>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>(v >> (8 * i)));
}

void set_u32(std::vector<unsigned char>& b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}

// docs/MODEL_FORMAT.md written out independently of train/model_file.py.
std::vector<unsigned char> model_bytes(const std::string& metadata, const TensorMap& tensors,
                                       std::uint32_t version = 1) {
  std::vector<unsigned char> b = {'E', 'A', 'R', 'S', 'H', 'O', 'T', 'M'};
  put_u32(b, version);
  put_u32(b, 0);
  for (int i = 0; i < 8; ++i) b.push_back(0);  // size, set below
  put_u32(b, static_cast<std::uint32_t>(metadata.size()));
  b.insert(b.end(), metadata.begin(), metadata.end());
  put_u32(b, static_cast<std::uint32_t>(tensors.size()));
  for (const auto& [name, t] : tensors) {
    put_u32(b, static_cast<std::uint32_t>(name.size()));
    b.insert(b.end(), name.begin(), name.end());
    put_u32(b, 1);
    put_u32(b, static_cast<std::uint32_t>(t.shape.size()));
    for (std::size_t d : t.shape) put_u32(b, static_cast<std::uint32_t>(d));
    for (float v : t.values) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &v, 4);
      put_u32(b, bits);
    }
  }
  set_u32(b, 16, static_cast<std::uint32_t>(b.size() + 4));
  put_u32(b, io::crc32(b.data(), b.size()));
  return b;
}

std::string pepper_metadata(const std::string& architecture = "mlp-gcc",
                            const std::string& kind = "gcc", int mel_bands = 40,
                            double first_x = -0.0267) {
  return "architecture = \"" + architecture + "\"\n[features]\nkind = \"" + kind +
         "\"\nsample_rate_hz = 48000\nwindow = 8192\nhop = 4096\nmax_delay = 25\n"
         "mel_bands = " +
         std::to_string(mel_bands) +
         "\nmel_min_hz = 100.0\nmel_max_hz = 8000.0\n[array]\nname = \"pepper\"\n"
         "positions = [[" +
         std::to_string(first_x) +
         ", 0.0343, 0.0], [-0.0267, -0.0343, 0.0], "
         "[0.0313, 0.0343, 0.0], [0.0313, -0.0343, 0.0]]\n";
}

std::string error_of(const std::filesystem::path& path) {
  try {
    const io::ModelFile model = io::read_model_file(path);
    io::check_model_matches(model, path, ArrayGeometry::pepper(), FeatureConfig{});
    make_network(model.architecture, model.tensors);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFile, Crc32IsZlibs) {
  const std::string check = "123456789";
  EXPECT_EQ(io::crc32(reinterpret_cast<const unsigned char*>(check.data()), check.size()),
            0xCBF43926u);
}

TEST(ModelFile, HandMadeMlpGivesTheHandComputedLikelihood) {
  testing::TempDir dir;
  write_bytes(dir / "m.eshm", model_bytes(pepper_metadata(), testing::uniform_mlp(0.01f, -0.5f)));
  const io::ModelFile model = io::read_model_file(dir / "m.eshm");
  EXPECT_EQ(model.architecture, NetworkArchitecture::mlp_gcc);
  EXPECT_EQ(model.array_name, "pepper");
  auto net = make_network(model.architecture, model.tensors);
  std::vector<float> x(306, 1.0f), y(360);
  net->forward(x, y);
  // Layer 1: 306 * 0.01 - 0.5 = 2.56; layer 2: 3 * 0.0256 - 0.5 < 0 -> 0; layer 3: relu(-0.5)
  // = 0; output: sigmoid(-0.5).
  for (float v : y) EXPECT_NEAR(v, 1.0 / (1.0 + std::exp(0.5)), 1e-6);
  std::vector<float> x2(306, 10.0f);  // layer 1 30.1, layer 2 0.403, layer 3 0 again
  net->forward(x2, y);
  EXPECT_NEAR(y[17], 1.0 / (1.0 + std::exp(0.5)), 1e-6);
  EXPECT_EQ(net->parameter_count(), 3u * 306 + 3 + 12 + 12 + 360 * 3 + 360);
}

TEST(ModelFile, RefusesEachBadFileByName) {
  testing::TempDir dir;
  const std::vector<unsigned char> good =
      model_bytes(pepper_metadata(), testing::uniform_mlp(0.01f, 0.0f));
  write_bytes(dir / "good.eshm", good);
  EXPECT_EQ(error_of(dir / "good.eshm"), "");

  std::vector<unsigned char> cut(good.begin(), good.end() - 100);
  write_bytes(dir / "cut.eshm", cut);
  EXPECT_THAT(error_of(dir / "cut.eshm"), HasSubstr("cut.eshm': truncated model file"));

  std::vector<unsigned char> flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  write_bytes(dir / "flipped.eshm", flipped);
  EXPECT_THAT(error_of(dir / "flipped.eshm"), HasSubstr("corrupt model file: checksum mismatch"));

  write_bytes(dir / "v3.eshm",
              model_bytes(pepper_metadata(), testing::uniform_mlp(0.01f, 0.0f), 3));
  EXPECT_THAT(error_of(dir / "v3.eshm"),
              HasSubstr("model format version 3, this earshot reads versions 1 to 2"));
  // int8 tensors came with version 2: a version-1 file holding one is refused.
  std::vector<unsigned char> int8_in_v1 = good;
  const std::string first = "fc1.bias";  // tensors are written in name order
  const auto at = std::search(int8_in_v1.begin(), int8_in_v1.end(), first.begin(), first.end());
  ASSERT_NE(at, int8_in_v1.end());
  set_u32(int8_in_v1, static_cast<std::size_t>(at - int8_in_v1.begin()) + first.size(), 2);
  set_u32(int8_in_v1, int8_in_v1.size() - 4, io::crc32(int8_in_v1.data(), int8_in_v1.size() - 4));
  write_bytes(dir / "int8v1.eshm", int8_in_v1);
  EXPECT_THAT(error_of(dir / "int8v1.eshm"),
              HasSubstr("tensor 'fc1.bias' has type 2, expected 1 (float32)"));

  write_bytes(dir / "wav.eshm", file_bytes(testing::test_data("ref_noise_only.wav")));
  EXPECT_THAT(error_of(dir / "wav.eshm"), HasSubstr("not an earshot model file"));

  write_bytes(dir / "array.eshm", model_bytes(pepper_metadata("mlp-gcc", "gcc", 40, -0.03),
                                              testing::uniform_mlp(0.01f, 0.0f)));
  EXPECT_THAT(
      error_of(dir / "array.eshm"),
      HasSubstr("made for the array 'pepper' (microphone 0 at (-0.0300, 0.0343, 0.0000) m)"));

  write_bytes(dir / "bands.eshm", model_bytes(pepper_metadata("mlp-gcc", "gcc", 32),
                                              testing::uniform_mlp(0.01f, 0.0f)));
  EXPECT_THAT(error_of(dir / "bands.eshm"),
              HasSubstr("features.mel_bands = 32, this earshot computes 40"));

  write_bytes(dir / "kind.eshm",
              model_bytes(pepper_metadata("mlp-gcc", "gccfb"), testing::uniform_mlp(0.01f, 0.0f)));
  EXPECT_THAT(error_of(dir / "kind.eshm"),
              HasSubstr("made for gccfb features, but mlp-gcc takes gcc"));

  TensorMap missing = testing::uniform_mlp(0.01f, 0.0f);
  missing.erase("fc3.bias");
  write_bytes(dir / "missing.eshm", model_bytes(pepper_metadata(), missing));
  EXPECT_THAT(error_of(dir / "missing.eshm"), HasSubstr("tensor 'fc3.bias' is missing"));

  TensorMap wrong = testing::uniform_mlp(0.01f, 0.0f);
  wrong["fc1.weight"] = testing::filled_tensor({3, 300}, 0.0f);
  write_bytes(dir / "wrong.eshm", model_bytes(pepper_metadata(), wrong));
  EXPECT_THAT(error_of(dir / "wrong.eshm"),
              HasSubstr("tensor 'fc1.weight' has shape [3, 300], expected [any, 306]"));

  std::string no_arch = pepper_metadata();
  no_arch.replace(0, no_arch.find('\n'), "architecture = \"rnn\"");
  write_bytes(dir / "arch.eshm", model_bytes(no_arch, testing::uniform_mlp(0.01f, 0.0f)));
  EXPECT_THAT(error_of(dir / "arch.eshm"), HasSubstr("unknown network architecture 'rnn'"));
}

// One table out, from its header to the next table, whatever its place; the other lines
// stay byte for byte (comments, spacing), and only trailing blank lines go.
TEST(ModelFile, MetadataWithoutATableKeepsEveryOtherLine) {
  const std::string metadata =
      "[training]\nepochs = 8  # kept\n\n[quantization]\nscheme = \"x\"\n\n"
      "  [detection]\nthreshold = 0.3\n\n[quantization_notes]\nsee = 1\n\n\n";
  EXPECT_EQ(io::metadata_without_table(metadata, "[quantization]"),
            "[training]\nepochs = 8  # kept\n\n  [detection]\nthreshold = 0.3\n\n"
            "[quantization_notes]\nsee = 1");
  EXPECT_EQ(io::metadata_without_table(metadata, "[detection]"),
            "[training]\nepochs = 8  # kept\n\n[quantization]\nscheme = \"x\"\n\n"
            "[quantization_notes]\nsee = 1");
  EXPECT_EQ(io::metadata_without_table(metadata, "[absent]"),
            metadata.substr(0, metadata.size() - 3));
  EXPECT_EQ(io::metadata_without_table("", "[detection]"), "");
}

TEST(ModelFile, TheDetectionThresholdIsStoredReadAndReplaced) {
  testing::TempDir dir;
  write_bytes(dir / "m.eshm", model_bytes(pepper_metadata(), testing::uniform_mlp(0.01f, 0.0f)));
  io::ModelFile model = io::read_model_file(dir / "m.eshm");
  EXPECT_FALSE(model.detection_threshold.has_value());  // made before [detection]
  io::set_detection_threshold(model, 0.41, "valid-mixed-noise");
  io::set_detection_threshold(model, 0.43, "valid");  // replaces: one [detection] table
  io::write_model_file(dir / "t.eshm", model);
  const io::ModelFile back = io::read_model_file(dir / "t.eshm");
  EXPECT_EQ(back.detection_threshold, std::optional<double>(0.43));
  EXPECT_EQ(back.threshold_chosen_on, "valid");
  EXPECT_EQ(back.architecture, NetworkArchitecture::mlp_gcc);  // the rest kept
  EXPECT_EQ(back.positions.size(), 4u);
  // The rest of the text as it was, one [detection] table, its number as given.
  EXPECT_EQ(back.metadata.rfind(pepper_metadata(), 0), 0u) << back.metadata;
  EXPECT_EQ(back.metadata.substr(pepper_metadata().size()),
            "\n[detection]\nthreshold = 0.43\nchosen_on = 'valid'\n");
  EXPECT_DOUBLE_EQ(back.positions[0].x, -0.0267);
  EXPECT_THROW(io::set_detection_threshold(model, 1.0, "valid"), std::invalid_argument);
  EXPECT_THROW(io::set_detection_threshold(model, 0.0, "valid"), std::invalid_argument);
  // The network a daemon builds from the file carries it.
  const auto localizer = io::load_network_localizer(dir / "t.eshm", ArrayGeometry::pepper(),
                                                    io::NetworkOptions{Precision::float32});
  EXPECT_EQ(localizer->detection_threshold(), std::optional<float>(0.43f));

  write_bytes(dir / "high.eshm", model_bytes(pepper_metadata() + "[detection]\nthreshold = 1.5\n",
                                             testing::uniform_mlp(0.01f, 0.0f)));
  EXPECT_THAT(
      error_of(dir / "high.eshm"),
      HasSubstr("'detection.threshold' is 1.500000, expected a likelihood between 0 and 1"));
  write_bytes(dir / "text.eshm",
              model_bytes(pepper_metadata() + "[detection]\nthreshold = \"low\"\n",
                          testing::uniform_mlp(0.01f, 0.0f)));
  EXPECT_THAT(error_of(dir / "text.eshm"),
              HasSubstr("'detection.threshold' is missing or not a number"));
  write_bytes(dir / "flat.eshm", model_bytes("detection = 0.5\n" + pepper_metadata(),
                                             testing::uniform_mlp(0.01f, 0.0f)));
  EXPECT_THAT(error_of(dir / "flat.eshm"), HasSubstr("'detection' is not a table"));
}

TEST(ModelFile, TheThresholdsAverageFramesAreStoredReadAndDroppedWithIt) {
  testing::TempDir dir;
  write_bytes(dir / "m.eshm", model_bytes(pepper_metadata(), testing::uniform_mlp(0.01f, 0.0f)));
  io::ModelFile model = io::read_model_file(dir / "m.eshm");
  EXPECT_FALSE(model.average_frames.has_value());
  io::set_detection_threshold(model, 0.3, "valid", 3);
  io::write_model_file(dir / "a.eshm", model);
  const io::ModelFile back = io::read_model_file(dir / "a.eshm");
  EXPECT_EQ(back.average_frames, std::optional<std::size_t>(3));
  EXPECT_EQ(back.metadata.substr(pepper_metadata().size()),
            "\n[detection]\nthreshold = 0.3\nchosen_on = 'valid'\naverage_frames = 3\n");
  const auto localizer = io::load_network_localizer(dir / "a.eshm", ArrayGeometry::pepper(),
                                                    io::NetworkOptions{Precision::float32});
  EXPECT_EQ(localizer->average_frames(), std::optional<std::size_t>(3));
  // A threshold chosen again without frames was chosen for single frames: K goes with it.
  io::set_detection_threshold(model, 0.4, "valid");
  EXPECT_FALSE(model.average_frames.has_value());
  EXPECT_EQ(model.metadata.find("average_frames"), std::string::npos);
  EXPECT_THROW(io::set_detection_threshold(model, 0.3, "valid", 0), std::invalid_argument);
  EXPECT_THROW(io::set_detection_threshold(model, 0.3, "valid", kMaxAverageFrames + 1),
               std::invalid_argument);
  EXPECT_EQ(model.detection_threshold,
            std::optional<double>(0.4));  // a refused call changes nothing
  io::set_detection_threshold(model, 0.3, "valid", kMaxAverageFrames);
  EXPECT_EQ(model.average_frames, std::optional<std::size_t>(kMaxAverageFrames));

  for (const char* bad : {"0", "17", "2.5", "\"3\"", "-1"}) {
    write_bytes(dir / "bad.eshm",
                model_bytes(pepper_metadata() +
                                "[detection]\nthreshold = 0.3\naverage_frames = " + bad + "\n",
                            testing::uniform_mlp(0.01f, 0.0f)));
    EXPECT_THAT(error_of(dir / "bad.eshm"),
                AllOf(HasSubstr("bad.eshm"), HasSubstr("'detection.average_frames' is "),
                      HasSubstr("expected a whole number of frames from 1 to 16")))
        << bad;
  }
}

// The shipped models against PyTorch's eval-mode output for the same frames, exported
// by train/train.py --golden (tests/data/models/). 1e-4: float32 sums in another order.
class ShippedModelGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedModelGolden, ForwardEqualsPyTorchWithin1e4) {
  const std::string arch = GetParam();
  const std::filesystem::path path = testing::source_tree("models/" + arch + ".eshm");
  const io::ModelFile model = io::read_model_file(path);
  io::check_model_matches(model, path, ArrayGeometry::pepper(), FeatureConfig{});
  auto net = make_network(model.architecture, model.tensors);
  const io::NpyArray input =
      io::read_npy(testing::test_data("models/" + arch + "-golden-input.npy"));
  const io::NpyArray output =
      io::read_npy(testing::test_data("models/" + arch + "-golden-output.npy"));
  ASSERT_EQ(input.shape[0], output.shape[0]);
  ASSERT_EQ(output.shape[1], kAzimuthBins);
  const std::size_t frames = input.shape[0];
  ASSERT_EQ(input.values.size(), frames * net->input_size());
  std::vector<float> y(kAzimuthBins);
  double worst = 0.0;
  for (std::size_t f = 0; f < frames; ++f) {
    net->forward({input.values.data() + f * net->input_size(), net->input_size()}, y);
    for (std::size_t i = 0; i < kAzimuthBins; ++i) {
      const double diff = std::abs(y[i] - output.values[f * kAzimuthBins + i]);
      worst = std::max(worst, diff);
      ASSERT_LE(diff, 1e-4) << arch << " frame " << f << " bin " << i << ": C++ " << y[i]
                            << ", PyTorch " << output.values[f * kAzimuthBins + i];
    }
  }
  RecordProperty("largest_difference", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Architectures, ShippedModelGolden,
                         ::testing::Values("mlp-gcc", "cnn-gccfb", "tsnn-gccfb"),
                         [](const auto& param_info) {
                           return testing::test_name(param_info.param);
                         });

}  // namespace
}  // namespace earshot
