#include "earshot/core/quantized_networks.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "earshot/core/doa_coding.hpp"
#include "network_tensors.hpp"

namespace earshot {

namespace {

using network_detail::check_size;
using network_detail::expect;
using network_detail::kPairs;
using network_detail::sigmoid;

// Activation buffers carry this many spare bytes: the GEMM reads each column's depth
// rounded up to 4, past the last column's end.
constexpr std::size_t kSlack = 64;

std::vector<std::uint8_t> activation_buffer(std::size_t size) {
  return std::vector<std::uint8_t>(size + kSlack, 0);
}

// One quantized weight layer: y = W x + b with x in the layer's input steps. Weights may be
// reordered at load (`source_of(k)`: which column of the stored weight feeds column k) to
// match the layout the int8 forward keeps its activations in.
struct Int8Dense {
  std::size_t out = 0;
  std::size_t in = 0;
  float input_scale = 1.0f;
  std::vector<std::int8_t> packed;
  std::vector<std::int32_t> offset;  // zero point * row sum: the input's zero point undone
  std::vector<float> scale;          // input_scale * weight_scale[o]
  std::vector<float> bias;
  float output_inverse_scale = 1.0f;  // 1 / the next layer's input_scale
  const Int8Kernels* kernels = nullptr;

  static Int8Dense from(const TensorMap& tensors, const std::string& name,
                        const std::vector<std::size_t>& weight_shape, int zero_point,
                        const Int8Kernels& kernels_of_isa,
                        const std::function<std::size_t(std::size_t)>& source_of = {}) {
    const Tensor& wq = expect(tensors, name + ".weight_int8", weight_shape, TensorType::int8);
    Int8Dense layer;
    layer.kernels = &kernels_of_isa;
    layer.out = wq.shape[0];
    layer.in = wq.int8s.size() / layer.out;
    const Tensor& ws = expect(tensors, name + ".weight_scale", {layer.out});
    const Tensor& is = expect(tensors, name + ".input_scale", {1});
    layer.bias = expect(tensors, name + ".bias", {layer.out}).values;
    layer.input_scale = is.values[0];
    if (!(layer.input_scale > 0.0f) || !std::isfinite(layer.input_scale)) {
      throw std::invalid_argument("tensor '" + name + ".input_scale' must be positive and finite");
    }
    std::vector<std::int8_t> w(wq.int8s.size());
    layer.offset.resize(layer.out);
    layer.scale.resize(layer.out);
    for (std::size_t o = 0; o < layer.out; ++o) {
      std::int32_t sum = 0;
      for (std::size_t k = 0; k < layer.in; ++k) {
        const std::int8_t v = wq.int8s[o * layer.in + (source_of ? source_of(k) : k)];
        if (v == -128) {
          throw std::invalid_argument("tensor '" + name +
                                      ".weight_int8' holds -128: weights "
                                      "must lie in [-127, 127]");
        }
        w[o * layer.in + k] = v;
        sum += v;
      }
      layer.offset[o] = zero_point * sum;
      layer.scale[o] = layer.input_scale * ws.values[o];
    }
    layer.packed.resize(packed_weight_bytes(kernels_of_isa, layer.out, layer.in));
    kernels_of_isa.pack_weights(w.data(), layer.out, layer.in, layer.packed.data());
    return layer;
  }

  std::size_t parameters() const { return out * in + bias.size(); }

  // c[n * out + o] for `columns` columns of x (column n at x + n * ldx).
  void gemm(const std::uint8_t* x, std::size_t ldx, std::size_t columns, std::int32_t* c) const {
    kernels->gemm(packed.data(), out, in, x, ldx, columns, c, out);
  }
  // ReLU + requantization of `columns` columns of c into q (same layout).
  void requantize(const std::int32_t* c, std::size_t columns, std::uint8_t* q) const {
    for (std::size_t n = 0; n < columns; ++n) {
      kernels->requantize(c + n * out, offset.data(), scale.data(), bias.data(), out,
                          output_inverse_scale, q + n * out);
    }
  }
};

void chain(std::vector<Int8Dense*> layers) {
  for (std::size_t l = 0; l + 1 < layers.size(); ++l) {
    layers[l]->output_inverse_scale = 1.0f / layers[l + 1]->input_scale;
  }
}

class Int8MlpGcc final : public Network {
 public:
  Int8MlpGcc(const TensorMap& tensors, const FeatureConfig& features, const Int8Kernels& k)
      : kernels_(&k), input_(kPairs * features.delay_count()) {
    layers_.push_back(Int8Dense::from(tensors, "fc1", {0, input_}, kInputZeroPoint, k));
    for (const char* name : {"fc2", "fc3"}) {
      layers_.push_back(Int8Dense::from(tensors, name, {0, layers_.back().out}, 0, k));
    }
    layers_.push_back(Int8Dense::from(tensors, "out", {kAzimuthBins, layers_.back().out}, 0, k));
    chain({&layers_[0], &layers_[1], &layers_[2], &layers_[3]});
    // fc1 sums its coarse and fine input columns itself (fine_sum), in a step 126 times
    // finer.
    const Int8Dense& fc1 = layers_[0];
    fine_scale_.resize(fc1.out);
    for (std::size_t o = 0; o < fc1.out; ++o) {
      fine_scale_[o] = fc1.scale[o] / static_cast<float>(kFineInputSteps);
    }
    column_ = round_up(input_, 4);
    std::size_t widest = 2 * column_;
    for (const Int8Dense& d : layers_) widest = std::max(widest, 2 * d.out);
    a_ = activation_buffer(widest);
    b_ = activation_buffer(widest);
    c_.resize(widest);
  }
  NetworkArchitecture architecture() const override { return NetworkArchitecture::mlp_gcc; }
  Precision precision() const override { return Precision::int8; }
  std::size_t input_size() const override { return input_; }
  std::size_t parameter_count() const override {
    std::size_t n = 0;
    for (const Int8Dense& d : layers_) n += d.parameters();
    return n;
  }
  std::size_t multiply_accumulates() const override {
    std::size_t n = layers_[0].out * layers_[0].in;  // fc1 runs on two input columns
    for (const Int8Dense& d : layers_) n += d.out * d.in;
    return n;
  }
  void forward(std::span<const float> features, std::span<float> likelihood) override {
    check_size(features.size(), input_, "mlp-gcc");
    const Int8Dense& fc1 = layers_[0];
    quantize_input_two_steps(features.data(), input_, 1.0f / fc1.input_scale, a_.data(),
                             a_.data() + column_);
    fc1.gemm(a_.data(), column_, 2, c_.data());
    fine_sum(c_.data(), fc1.offset.data(), fc1.out);
    kernels_->requantize(c_.data(), fc1.offset.data(), fine_scale_.data(), fc1.bias.data(), fc1.out,
                         fc1.output_inverse_scale, b_.data());
    std::uint8_t* x = b_.data();
    for (std::size_t l = 1; l + 1 < layers_.size(); ++l) {
      std::uint8_t* y = (l % 2 == 0 ? b_ : a_).data();
      layers_[l].gemm(x, layers_[l].in, 1, c_.data());
      layers_[l].requantize(c_.data(), 1, y);
      x = y;
    }
    const Int8Dense& out = layers_.back();
    out.gemm(x, out.in, 1, c_.data());
    kernels_->dequantize(c_.data(), out.offset.data(), out.scale.data(), out.bias.data(),
                         kAzimuthBins, likelihood.data());
    for (float& v : likelihood.first(kAzimuthBins)) v = sigmoid(v);
  }

 private:
  // c[o] = 126 * (coarse sum - offset) + fine sum: requantize then takes the offset off
  // once more, leaving x W in fine steps, exact in int32 (|coarse sum - offset| <=
  // 306 * 63 * 127, times 126: 3.1e8).
  static void fine_sum(std::int32_t* c, const std::int32_t* offset, std::size_t out) {
    for (std::size_t o = 0; o < out; ++o) c[o] = kFineInputSteps * (c[o] - offset[o]) + c[out + o];
  }

  const Int8Kernels* kernels_;
  std::size_t input_;
  std::size_t column_ = 0;  // the fine column's start: the input rounded up to 4 bytes
  std::vector<Int8Dense> layers_;
  std::vector<float> fine_scale_;  // fc1's scale in fine input steps
  std::vector<std::uint8_t> a_, b_;
  std::vector<std::int32_t> c_;
};

// A 5 x 5 stride-2 convolution on an image kept [height][width][channel] (so that each
// output position's input is kernel rows of contiguous channels); the output comes out in
// the same layout. Weights reordered from PyTorch's [out][channel][i][j] to [out][i][j][channel].
struct Int8Conv2d {
  Int8Dense dense;
  std::size_t channels, height, width, kernel, stride, pad, out_height, out_width;
  std::uint8_t pad_value;  // the zero point of the input: a real 0

  Int8Conv2d(const TensorMap& tensors, const std::string& name, std::size_t c, std::size_t h,
             std::size_t w, std::size_t k, std::size_t s, std::size_t p, int zero_point,
             const Int8Kernels& kernels)
      : channels(c),
        height(h),
        width(w),
        kernel(k),
        stride(s),
        pad(p),
        out_height((h + 2 * p - k) / s + 1),
        out_width((w + 2 * p - k) / s + 1),
        pad_value(static_cast<std::uint8_t>(zero_point)) {
    dense =
        Int8Dense::from(tensors, name, {0, c, k, k}, zero_point, kernels, [c, k](std::size_t dest) {
          const std::size_t ch = dest % c, ij = dest / c;  // [i][j][ch]
          return ch * k * k + ij;                          // [ch][i][j]
        });
  }
  std::size_t columns() const { return out_height * out_width; }

  void im2col(const std::uint8_t* x, std::uint8_t* col) const {
    const std::size_t depth = dense.in;
    for (std::size_t oh = 0; oh < out_height; ++oh) {
      for (std::size_t ow = 0; ow < out_width; ++ow) {
        std::uint8_t* column = col + (oh * out_width + ow) * depth;
        for (std::size_t i = 0; i < kernel; ++i) {
          const long long ih =
              static_cast<long long>(oh * stride + i) - static_cast<long long>(pad);
          for (std::size_t j = 0; j < kernel; ++j) {
            const long long iw =
                static_cast<long long>(ow * stride + j) - static_cast<long long>(pad);
            std::uint8_t* dst = column + (i * kernel + j) * channels;
            if (ih < 0 || iw < 0 || ih >= static_cast<long long>(height) ||
                iw >= static_cast<long long>(width)) {
              std::fill(dst, dst + channels, pad_value);
            } else {
              const std::uint8_t* src =
                  x +
                  (static_cast<std::size_t>(ih) * width + static_cast<std::size_t>(iw)) * channels;
              std::copy(src, src + channels, dst);
            }
          }
        }
      }
    }
  }
};

class Int8CnnGccfb final : public Network {
 public:
  Int8CnnGccfb(const TensorMap& tensors, const FeatureConfig& features, const Int8Kernels& k)
      : kernels_(&k), bands_(features.mel_bands), delays_(features.delay_count()) {
    std::size_t c = kPairs, h = bands_, w = delays_;
    input_ = c * h * w;
    int zero_point = kInputZeroPoint;
    for (const char* name : {"conv1", "conv2", "conv3", "conv4"}) {
      convs_.emplace_back(tensors, name, c, h, w, 5, 2, 2, zero_point, k);
      zero_point = 0;
      c = convs_.back().dense.out;
      h = convs_.back().out_height;
      w = convs_.back().out_width;
    }
    // PyTorch flattens [channel][h][w]; the activations here are [h][w][channel].
    out_ = Int8Dense::from(tensors, "out", {kAzimuthBins, c * h * w}, 0, k,
                           [c, hw = h * w](std::size_t dest) {
                             const std::size_t ch = dest % c, pos = dest / c;
                             return ch * hw + pos;
                           });
    chain({&convs_[0].dense, &convs_[1].dense, &convs_[2].dense, &convs_[3].dense, &out_});
    std::size_t col = 0, act = input_;
    for (const Int8Conv2d& conv : convs_) {
      col = std::max(col, conv.dense.in * conv.columns());
      act = std::max(act, conv.dense.out * conv.columns());
    }
    chw_ = activation_buffer(input_);
    col_ = activation_buffer(col);
    a_ = activation_buffer(act);
    b_ = activation_buffer(act);
    c_.resize(std::max(act, kAzimuthBins));
  }
  NetworkArchitecture architecture() const override { return NetworkArchitecture::cnn_gccfb; }
  Precision precision() const override { return Precision::int8; }
  std::size_t input_size() const override { return input_; }
  std::size_t parameter_count() const override {
    std::size_t n = out_.parameters();
    for (const Int8Conv2d& conv : convs_) n += conv.dense.parameters();
    return n;
  }
  std::size_t multiply_accumulates() const override {
    std::size_t n = out_.out * out_.in;
    for (const Int8Conv2d& conv : convs_) n += conv.dense.out * conv.dense.in * conv.columns();
    return n;
  }
  void forward(std::span<const float> features, std::span<float> likelihood) override {
    check_size(features.size(), input_, "cnn-gccfb");
    kernels_->quantize_input(features.data(), input_, 1.0f / convs_[0].dense.input_scale,
                             chw_.data());
    // [pair][band][delay] -> [band][delay][pair]
    for (std::size_t p = 0; p < kPairs; ++p) {
      for (std::size_t i = 0; i < bands_ * delays_; ++i)
        a_[i * kPairs + p] = chw_[p * bands_ * delays_ + i];
    }
    std::uint8_t* x = a_.data();
    for (std::size_t l = 0; l < convs_.size(); ++l) {
      const Int8Conv2d& conv = convs_[l];
      std::uint8_t* y = (l % 2 == 0 ? b_ : a_).data();
      conv.im2col(x, col_.data());
      conv.dense.gemm(col_.data(), conv.dense.in, conv.columns(), c_.data());
      conv.dense.requantize(c_.data(), conv.columns(), y);
      x = y;
    }
    out_.gemm(x, out_.in, 1, c_.data());
    kernels_->dequantize(c_.data(), out_.offset.data(), out_.scale.data(), out_.bias.data(),
                         kAzimuthBins, likelihood.data());
    for (float& v : likelihood.first(kAzimuthBins)) v = sigmoid(v);
  }

 private:
  const Int8Kernels* kernels_;
  std::size_t bands_, delays_, input_ = 0;
  std::vector<Int8Conv2d> convs_;
  Int8Dense out_;
  std::vector<std::uint8_t> chw_, col_, a_, b_;
  std::vector<std::int32_t> c_;
};

class Int8TsnnGccfb final : public Network {
 public:
  Int8TsnnGccfb(const TensorMap& tensors, const FeatureConfig& features, const Int8Kernels& k)
      : kernels_(&k), bands_(features.mel_bands), delays_(features.delay_count()) {
    input_ = kPairs * bands_ * delays_;
    const Tensor& w1 =
        expect(tensors, "stage1.conv.weight_int8", {0, kPairs, 0, delays_}, TensorType::int8);
    window_ = w1.shape[2];
    if (window_ == 0 || window_ > bands_) {
      throw std::invalid_argument("tensor 'stage1.conv.weight_int8': a band window of " +
                                  std::to_string(window_) + " does not fit " +
                                  std::to_string(bands_) + " bands");
    }
    positions_ = bands_ - window_ + 1;
    // Stored [out][pair][band][delay]; used [out][band][pair][delay], the input's layout.
    const std::size_t pairs = kPairs, window = window_, delays = delays_;
    conv1_ = Int8Dense::from(tensors, "stage1.conv", {0, kPairs, window_, delays_}, kInputZeroPoint,
                             k, [=](std::size_t dest) {
                               const std::size_t d = dest % delays, bp = dest / delays;
                               const std::size_t pair = bp % pairs, band = bp / pairs;
                               return (pair * window + band) * delays + d;
                             });
    fc1_ = Int8Dense::from(tensors, "stage1.fc1", {0, conv1_.out}, 0, k);
    fc2_ = Int8Dense::from(tensors, "stage1.fc2", {kAzimuthBins, fc1_.out}, 0, k);
    const Tensor& w2 =
        expect(tensors, "stage2.conv.weight_int8", {0, positions_, 0}, TensorType::int8);
    azimuth_window_ = w2.shape[2];
    if (azimuth_window_ % 2 == 0 || azimuth_window_ > kAzimuthBins) {
      throw std::invalid_argument(
          "tensor 'stage2.conv.weight_int8': the azimuth window must "
          "be odd and at most 360, not " +
          std::to_string(azimuth_window_));
    }
    // Stored [out][position][offset]; used [out][offset][position], the padded latent's layout.
    const std::size_t positions = positions_, offsets = azimuth_window_;
    conv2_ = Int8Dense::from(tensors, "stage2.conv", {0, positions_, azimuth_window_}, 0, k,
                             [=](std::size_t dest) {
                               const std::size_t p = dest % positions, o = dest / positions;
                               return p * offsets + o;
                             });
    out_ = Int8Dense::from(tensors, "stage2.out", {1, conv2_.out}, 0, k);
    chain({&conv1_, &fc1_, &fc2_, &conv2_, &out_});
    // The final layer has one row for every azimuth: its per-row terms, repeated.
    out_offset_.assign(kAzimuthBins, out_.offset[0]);
    out_scale_.assign(kAzimuthBins, out_.scale[0]);
    out_bias_.assign(kAzimuthBins, out_.bias[0]);
    input_q_ = activation_buffer(input_);
    h1_ = activation_buffer(conv1_.out * positions_);
    h2_ = activation_buffer(fc1_.out * positions_);
    latent_by_position_ = activation_buffer(kAzimuthBins * positions_);
    padded_latent_ = activation_buffer((kAzimuthBins + azimuth_window_ - 1) * positions_);
    h3_ = activation_buffer(conv2_.out * kAzimuthBins);
    c_.resize(std::max({conv1_.out, fc1_.out, fc2_.out}) * positions_ + conv2_.out * kAzimuthBins);
  }
  NetworkArchitecture architecture() const override { return NetworkArchitecture::tsnn_gccfb; }
  Precision precision() const override { return Precision::int8; }
  std::size_t input_size() const override { return input_; }
  std::size_t parameter_count() const override {
    return conv1_.parameters() + fc1_.parameters() + fc2_.parameters() + conv2_.parameters() +
           out_.parameters();
  }
  std::size_t multiply_accumulates() const override {
    return (conv1_.out * conv1_.in + fc1_.out * fc1_.in + fc2_.out * fc2_.in) * positions_ +
           (conv2_.out * conv2_.in + out_.in) * kAzimuthBins;
  }
  void forward(std::span<const float> features, std::span<float> likelihood) override {
    check_size(features.size(), input_, "tsnn-gccfb");
    // [pair][band][delay] floats -> [band][pair][delay] steps: band position p's column
    // is then the window_ * 306 bytes from p * 306 on.
    const float inverse = 1.0f / conv1_.input_scale;
    for (std::size_t pair = 0; pair < kPairs; ++pair) {
      for (std::size_t band = 0; band < bands_; ++band) {
        kernels_->quantize_input(features.data() + (pair * bands_ + band) * delays_, delays_,
                                 inverse, input_q_.data() + (band * kPairs + pair) * delays_);
      }
    }
    const std::size_t band_row = kPairs * delays_;
    conv1_.gemm(input_q_.data(), band_row, positions_, c_.data());
    conv1_.requantize(c_.data(), positions_, h1_.data());
    fc1_.gemm(h1_.data(), fc1_.in, positions_, c_.data());
    fc1_.requantize(c_.data(), positions_, h2_.data());
    fc2_.gemm(h2_.data(), fc2_.in, positions_, c_.data());
    fc2_.requantize(c_.data(), positions_, latent_by_position_.data());  // [position][azimuth]
    // Stage 2 reads azimuth a's window as one run of bytes: the latent laid out
    // [azimuth][position], with half a window copied circularly before and after.
    const std::size_t half = azimuth_window_ / 2;
    for (std::size_t row = 0; row < kAzimuthBins + 2 * half; ++row) {
      const std::size_t azimuth = (row + kAzimuthBins - half) % kAzimuthBins;
      std::uint8_t* dst = padded_latent_.data() + row * positions_;
      for (std::size_t p = 0; p < positions_; ++p)
        dst[p] = latent_by_position_[p * kAzimuthBins + azimuth];
    }
    conv2_.gemm(padded_latent_.data(), positions_, kAzimuthBins, c_.data());
    conv2_.requantize(c_.data(), kAzimuthBins, h3_.data());
    kernels_->gemm(out_.packed.data(), 1, out_.in, h3_.data(), out_.in, kAzimuthBins, c_.data(), 1);
    kernels_->dequantize(c_.data(), out_offset_.data(), out_scale_.data(), out_bias_.data(),
                         kAzimuthBins, likelihood.data());
    for (float& v : likelihood.first(kAzimuthBins)) v = sigmoid(v);
  }

 private:
  const Int8Kernels* kernels_;
  std::size_t bands_, delays_, input_ = 0, window_ = 0, positions_ = 0, azimuth_window_ = 0;
  Int8Dense conv1_, fc1_, fc2_, conv2_, out_;
  std::vector<std::int32_t> out_offset_;
  std::vector<float> out_scale_, out_bias_;
  std::vector<std::uint8_t> input_q_, h1_, h2_, latent_by_position_, padded_latent_, h3_;
  std::vector<std::int32_t> c_;
};

}  // namespace

std::unique_ptr<Network> make_int8_network(NetworkArchitecture architecture,
                                           const TensorMap& tensors, const FeatureConfig& features,
                                           const Int8Kernels& kernels) {
  switch (architecture) {
    case NetworkArchitecture::mlp_gcc:
      return std::make_unique<Int8MlpGcc>(tensors, features, kernels);
    case NetworkArchitecture::cnn_gccfb:
      return std::make_unique<Int8CnnGccfb>(tensors, features, kernels);
    case NetworkArchitecture::tsnn_gccfb:
      return std::make_unique<Int8TsnnGccfb>(tensors, features, kernels);
  }
  throw std::invalid_argument("unknown network architecture");
}

}  // namespace earshot
