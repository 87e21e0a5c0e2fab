// int8 quantization: the scheme on hand-computed cases, model files with int8 tensors
// written and read back, and every shipped model's int8 forward pass against its float
// one (within the bound docs/QUANTIZATION.md gives) and identical on every ISA.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "earshot/core/doa_coding.hpp"
#include "earshot/core/isa.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/core/quantization.hpp"
#include "earshot/core/quantized_networks.hpp"
#include "earshot/io/model_file.hpp"
#include "earshot/io/npy_file.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

using ::testing::HasSubstr;

TEST(Quantization, WeightsPerChannelAndInputSteps) {
  TensorMap t = testing::uniform_mlp(0.01f, 0.0f);
  // Row 0 of fc1: largest |w| 0.5 -> scale 0.5/127; -0.25 is -63.5 steps -> -64 (ties to
  // even); 0.01 is 2.54 steps -> 3. Row 1: all zero -> scale 1, weights 0.
  std::fill(t["fc1.weight"].values.begin(), t["fc1.weight"].values.begin() + 612, 0.0f);
  t["fc1.weight"].values[0] = 0.5f;
  t["fc1.weight"].values[1] = -0.25f;
  t["fc1.weight"].values[2] = 0.01f;
  const std::map<std::string, float> ranges = {
      {"fc1", 2.0f}, {"fc2", 3.0f}, {"fc3", 0.0f}, {"out", 1.0f}};
  const TensorMap q = quantize_tensors(NetworkArchitecture::mlp_gcc, t, ranges);
  const Tensor& w = q.at("fc1.weight_int8");
  EXPECT_EQ(w.type, TensorType::int8);
  EXPECT_EQ(w.shape, (std::vector<std::size_t>{3, 306}));
  EXPECT_EQ(w.int8s[0], 127);
  EXPECT_EQ(w.int8s[1], -64);
  EXPECT_EQ(w.int8s[2], 3);
  EXPECT_EQ(w.int8s[306], 0);
  EXPECT_FLOAT_EQ(q.at("fc1.weight_scale").values[0], 0.5f / 127.0f);
  EXPECT_FLOAT_EQ(q.at("fc1.weight_scale").values[1], 1.0f);
  EXPECT_FLOAT_EQ(q.at("fc1.weight_scale").values[2], 0.01f / 127.0f);
  // The network input has 63 steps each side of its zero point, a ReLU output 127; a
  // layer that only saw zeros gets 1/127.
  EXPECT_FLOAT_EQ(q.at("fc1.input_scale").values[0], 2.0f / 63.0f);
  EXPECT_FLOAT_EQ(q.at("fc2.input_scale").values[0], 3.0f / 127.0f);
  EXPECT_FLOAT_EQ(q.at("fc3.input_scale").values[0], 1.0f / 127.0f);
  EXPECT_TRUE(has_int8_tensors(NetworkArchitecture::mlp_gcc, q));
  EXPECT_FALSE(has_int8_tensors(NetworkArchitecture::mlp_gcc, t));
  EXPECT_THROW(quantize_tensors(NetworkArchitecture::mlp_gcc, t, {{"fc1", 1.0f}}),
               std::invalid_argument);
}

TEST(Quantization, CalibratedMlpReproducesTheHandComputedChain) {
  // Weights 0.01, biases 0.5, input 1: layer 1 = 306 * 0.01 + 0.5 = 3.56, layer 2 =
  // 3 * 0.01 * 3.56 + 0.5 = 0.6068, layer 3 = 0.518204, output 0.51554612 -> sigmoid.
  // Calibrated on this very input, every activation sits exactly on its largest step,
  // so int8 gives the float answer.
  TensorMap t = testing::uniform_mlp(0.01f, 0.5f);
  auto net = make_network(NetworkArchitecture::mlp_gcc, t);
  std::vector<float> x(306, 1.0f), y(360);
  {
    ActivationRanges ranges(*net);
    net->forward(x, y);
    EXPECT_FLOAT_EQ(ranges.largest().at("fc1"), 1.0f);
    EXPECT_NEAR(ranges.largest().at("fc2"), 3.56f, 1e-5f);
    EXPECT_NEAR(ranges.largest().at("fc3"), 0.6068f, 1e-5f);
    EXPECT_NEAR(ranges.largest().at("out"), 0.518204f, 1e-5f);
    EXPECT_EQ(ranges.observations(), 4u);
    for (auto& [name, tensor] :
         quantize_tensors(NetworkArchitecture::mlp_gcc, t, ranges.largest())) {
      t.emplace(name, std::move(tensor));
    }
  }
  const double expected = 1.0 / (1.0 + std::exp(-0.51554612));
  for (Isa isa : usable_isas()) {
    auto q = make_int8_network(NetworkArchitecture::mlp_gcc, t, {}, int8_kernels(isa));
    EXPECT_EQ(q->precision(), Precision::int8);
    q->forward(x, y);
    for (float v : y) ASSERT_NEAR(v, expected, 1e-6) << to_string(isa);
    // Half the range: 0.5 is 31.5 steps -> 32 (ties to even), i.e. 32/63; layer 1 =
    // 306 * 0.01 * 32/63 + 0.5 = 2.05429, then 3.56/127 steps: 73.28 -> 73 -> 2.04630;
    // layer 2 = 3 * 0.01 * 2.04630 + 0.5 = 0.561389, on 0.6068/127 steps: 117.49 -> 117 ->
    // 0.559021; layer 3 = 0.516771 on 0.518204/127: 126.65 -> 127 -> 0.518204;
    // output = 0.51554612 again.
    std::vector<float> half(306, 0.5f);
    q->forward(half, y);
    EXPECT_NEAR(y[0], expected, 1e-6) << to_string(isa);
  }
}

TEST(QuantizedModelFile, WritesAndReadsBackEveryTensor) {
  testing::TempDir dir;
  const std::filesystem::path shipped = testing::source_tree("models/mlp-gcc.eshm");
  io::ModelFile model = io::read_model_file(shipped);
  model.metadata += "\n[notes]\ntext = \"round trip\"\n";
  io::write_model_file(dir / "copy.eshm", model);
  const io::ModelFile back = io::read_model_file(dir / "copy.eshm");
  EXPECT_EQ(back.metadata, model.metadata);
  ASSERT_EQ(back.tensors.size(), model.tensors.size());
  for (const auto& [name, tensor] : model.tensors) {
    const Tensor& t = back.tensors.at(name);
    EXPECT_EQ(t.type, tensor.type) << name;
    EXPECT_EQ(t.shape, tensor.shape) << name;
    EXPECT_EQ(t.values, tensor.values) << name;
    EXPECT_EQ(t.int8s, tensor.int8s) << name;
  }
}

// What a daemon keeps of a model file: only the tensors its network reads (an int8
// TSNN-GCCFB without its 5.6 MB of float weights), each exactly as `all` reads it, and a
// network from them that computes the same; the skipped tensors are still checksummed.
TEST(QuantizedModelFile, ReadingForOneNetworkKeepsOnlyItsTensors) {
  for (const std::string arch : {"mlp-gcc", "tsnn-gccfb"}) {
    const std::filesystem::path shipped = testing::source_tree("models/" + arch + ".eshm");
    const io::ModelFile all = io::read_model_file(shipped);
    const io::ModelFile int8 = io::read_model_file(shipped, io::TensorSelection::int8_network);
    const io::ModelFile fp32 = io::read_model_file(shipped, io::TensorSelection::float_network);
    EXPECT_EQ(int8.metadata, all.metadata);
    std::size_t float_weights = 0, quantization = 0;
    for (const auto& [name, tensor] : all.tensors) {
      const bool float_weight = tensor.type == TensorType::float32 && name.ends_with(".weight");
      float_weights += float_weight;
      quantization += is_quantization_tensor(name);
      EXPECT_EQ(int8.tensors.contains(name), !float_weight) << arch << " " << name;
      EXPECT_EQ(fp32.tensors.contains(name), !is_quantization_tensor(name)) << arch << " " << name;
      for (const io::ModelFile* kept : {&int8, &fp32}) {
        if (!kept->tensors.contains(name)) continue;
        const Tensor& t = kept->tensors.at(name);
        EXPECT_EQ(t.shape, tensor.shape) << name;
        EXPECT_EQ(t.values, tensor.values) << name;
        EXPECT_EQ(t.int8s, tensor.int8s) << name;
      }
    }
    EXPECT_GT(float_weights, 0u);
    EXPECT_GT(quantization, 0u);
    const std::unique_ptr<Network> reference = make_int8_network(all.architecture, all.tensors);
    std::vector<float> x(reference->input_size()), from_all(360), from_kept(360);
    std::mt19937 rng = testing::seeded_rng(7);
    std::uniform_real_distribution<float> uniform(-0.3f, 0.3f);
    for (float& v : x) v = uniform(rng);
    reference->forward(x, from_all);
    make_int8_network(int8.architecture, int8.tensors)->forward(x, from_kept);
    EXPECT_EQ(from_kept, from_all) << arch;
    make_network(all.architecture, all.tensors)->forward(x, from_all);
    make_network(fp32.architecture, fp32.tensors)->forward(x, from_kept);
    EXPECT_EQ(from_kept, from_all) << arch;
  }
  // A flipped byte in a float weight, which an int8 network never reads.
  testing::TempDir dir;
  const std::filesystem::path shipped = testing::source_tree("models/mlp-gcc.eshm");
  io::ModelFile model = io::read_model_file(shipped);
  io::write_model_file(dir / "m.eshm", model);
  {
    std::fstream f(dir / "m.eshm", std::ios::in | std::ios::out | std::ios::binary);
    const auto size = static_cast<std::streamoff>(std::filesystem::file_size(dir / "m.eshm"));
    // A third into the file is inside fc2.weight (tensors are written in name order:
    // fc1's four take 1.5 of the 13.4 MB, fc2.weight the next 4 MB).
    f.seekg(size / 3);
    char byte = 0;
    f.read(&byte, 1);
    byte = static_cast<char>(byte ^ 0x10);
    f.seekp(size / 3);
    f.write(&byte, 1);
  }
  try {
    io::read_model_file(dir / "m.eshm", io::TensorSelection::int8_network);
    FAIL() << "a corrupt skipped tensor was accepted";
  } catch (const io::FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.eshm': corrupt model file: checksum mismatch"));
  }
}

TEST(QuantizedModelFile, Crc32ContinuesOverMoreData) {
  const std::string text = "earshot model files are checksummed in blocks";
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  for (std::size_t split : {std::size_t{0}, std::size_t{1}, std::size_t{17}, text.size()}) {
    EXPECT_EQ(io::crc32_update(io::crc32(bytes, split), bytes + split, text.size() - split),
              io::crc32(bytes, text.size()))
        << split;
  }
}

TEST(QuantizedModelFile, Int8NeedsAQuantizedModel) {
  testing::TempDir dir;
  io::ModelFile model = io::read_model_file(testing::source_tree("models/mlp-gcc.eshm"));
  for (auto it = model.tensors.begin(); it != model.tensors.end();) {
    it = is_quantization_tensor(it->first) ? model.tensors.erase(it) : std::next(it);
  }
  io::write_model_file(dir / "float.eshm", model);
  try {
    io::load_network_localizer(dir / "float.eshm", ArrayGeometry::pepper());
    FAIL() << "an unquantized model loaded as int8";
  } catch (const io::FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("float.eshm': the model has no int8 tensors: quantize it "
                                    "with `earshot quantize` or choose --precision float"));
  }
  io::NetworkOptions as_float;
  as_float.precision = Precision::float32;
  EXPECT_NO_THROW(
      io::load_network_localizer(dir / "float.eshm", ArrayGeometry::pepper(), as_float));
  // A wrong int8 tensor is named with what was expected.
  io::ModelFile bad = io::read_model_file(testing::source_tree("models/mlp-gcc.eshm"));
  bad.tensors.at("fc2.weight_int8").type = TensorType::float32;
  EXPECT_THAT(
      [&] {
        try {
          make_int8_network(NetworkArchitecture::mlp_gcc, bad.tensors);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("tensor 'fc2.weight_int8' is float32, expected int8"));
}

// Documented in docs/QUANTIZATION.md: the largest |int8 - float| likelihood on the 16
// golden frames of each shipped model, 0.06 for all three (measured 0.0368 TSNN-GCCFB,
// 0.0386 CNN-GCCFB, 0.0207 MLP-GCC). MLP-GCC's bound was 0.30 (measured 0.138) until its
// heavy-tailed GCC-PHAT input took two bytes (int8_kernels.hpp, quantize_input_two_steps):
// one 6-bit byte, about the median |x|, moved single bins by up to a quarter.
constexpr double kInt8Bound = 0.06;

class ShippedInt8 : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedInt8, AgreesWithFloatAndIsTheSameOnEveryIsa) {
  const std::string arch = GetParam();
  const io::ModelFile model = io::read_model_file(testing::source_tree("models/" + arch + ".eshm"));
  ASSERT_TRUE(has_int8_tensors(model.architecture, model.tensors)) << arch << " is not quantized";
  auto reference = make_network(model.architecture, model.tensors, {}, scalar_float_kernels());
  auto scalar = make_int8_network(model.architecture, model.tensors, {}, scalar_int8_kernels());
  const io::NpyArray input =
      io::read_npy(testing::test_data("models/" + arch + "-golden-input.npy"));
  const std::size_t frames = input.shape[0], n = reference->input_size();
  std::vector<float> y_float(kAzimuthBins), y_scalar(kAzimuthBins), y(kAzimuthBins);
  double worst = 0.0;
  for (std::size_t f = 0; f < frames; ++f) {
    const std::span<const float> x{input.values.data() + f * n, n};
    reference->forward(x, y_float);
    scalar->forward(x, y_scalar);
    for (std::size_t i = 0; i < kAzimuthBins; ++i) {
      worst = std::max(worst, std::abs(static_cast<double>(y_scalar[i]) - y_float[i]));
    }
    for (Isa isa : usable_isas()) {
      auto simd = make_int8_network(model.architecture, model.tensors, {}, int8_kernels(isa));
      simd->forward(x, y);
      ASSERT_EQ(y, y_scalar) << arch << " frame " << f << ": int8 on " << to_string(isa)
                             << " differs from the scalar int8 path";
    }
  }
  EXPECT_LE(worst, kInt8Bound) << arch;
  RecordProperty("largest_int8_float_difference", std::to_string(worst));
  std::printf("%s: largest |int8 - float| on %zu golden frames: %.4f\n", arch.c_str(), frames,
              worst);
}

INSTANTIATE_TEST_SUITE_P(Architectures, ShippedInt8,
                         ::testing::Values("mlp-gcc", "cnn-gccfb", "tsnn-gccfb"),
                         [](const auto& param_info) {
                           return testing::test_name(param_info.param);
                         });

}  // namespace
}  // namespace earshot
