#include "earshot/core/networks.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "earshot/core/doa_coding.hpp"
#include "network_tensors.hpp"

namespace earshot {

const char* to_string(NetworkArchitecture architecture) {
  switch (architecture) {
    case NetworkArchitecture::mlp_gcc: return "mlp-gcc";
    case NetworkArchitecture::cnn_gccfb: return "cnn-gccfb";
    case NetworkArchitecture::tsnn_gccfb: return "tsnn-gccfb";
  }
  return "?";
}

NetworkArchitecture architecture_from_string(const std::string& name) {
  for (NetworkArchitecture a : {NetworkArchitecture::mlp_gcc, NetworkArchitecture::cnn_gccfb,
                                NetworkArchitecture::tsnn_gccfb}) {
    if (name == to_string(a)) return a;
  }
  throw std::invalid_argument("unknown network architecture '" + name +
                              "': expected mlp-gcc, cnn-gccfb or tsnn-gccfb");
}

FeatureKind input_kind(NetworkArchitecture architecture) {
  return architecture == NetworkArchitecture::mlp_gcc ? FeatureKind::gcc_phat : FeatureKind::gccfb;
}

const char* to_string(Precision precision) {
  return precision == Precision::int8 ? "int8" : "float";
}

Precision precision_from_string(const std::string& name) {
  if (name == "float") return Precision::float32;
  if (name == "int8") return Precision::int8;
  throw std::invalid_argument("unknown precision '" + name + "': expected int8 or float");
}

const std::vector<std::string>& weight_layer_names(NetworkArchitecture architecture) {
  static const std::vector<std::string> mlp = {"fc1", "fc2", "fc3", "out"};
  static const std::vector<std::string> cnn = {"conv1", "conv2", "conv3", "conv4", "out"};
  static const std::vector<std::string> tsnn = {"stage1.conv", "stage1.fc1", "stage1.fc2",
                                                "stage2.conv", "stage2.out"};
  switch (architecture) {
    case NetworkArchitecture::mlp_gcc: return mlp;
    case NetworkArchitecture::cnn_gccfb: return cnn;
    case NetworkArchitecture::tsnn_gccfb: return tsnn;
  }
  return tsnn;
}

namespace {

using network_detail::check_size;
using network_detail::expect;
using network_detail::kPairs;
using network_detail::sigmoid;

// A layer y = W x + b over `columns` input columns: the fully connected layers, and the
// convolutions once their input is laid out as columns (im2col).
struct Dense {
  std::string name;
  std::size_t out = 0;
  std::size_t in = 0;
  std::vector<float> weight;  // [out][in]
  std::vector<float> bias;    // [out]
  const FloatKernels* kernels = nullptr;

  // weight shape [out, trailing...] with the trailing dims flattened into `in`.
  static Dense from(const TensorMap& tensors, const std::string& name,
                    const std::vector<std::size_t>& weight_shape, const FloatKernels& k) {
    const Tensor& w = expect(tensors, name + ".weight", weight_shape);
    Dense layer;
    layer.name = name;
    layer.kernels = &k;
    layer.out = w.shape[0];
    layer.in = w.values.size() / layer.out;
    layer.weight = w.values;
    layer.bias = expect(tensors, name + ".bias", {layer.out}).values;
    return layer;
  }

  std::size_t parameters() const { return weight.size() + bias.size(); }

  // x: [in][columns], y: [out][columns]. `observer` (calibration) sees x first.
  void apply(const float* x, std::size_t columns, float* y, bool relu,
             const LayerInputObserver& observer) const {
    if (observer) observer(name, {x, in * columns});
    kernels->dense(weight.data(), bias.data(), out, in, x, columns, y, relu);
  }
};

class MlpGcc final : public Network {
 public:
  MlpGcc(const TensorMap& tensors, const FeatureConfig& features, const FloatKernels& k)
      : input_(kPairs * features.delay_count()) {
    layers_.push_back(Dense::from(tensors, "fc1", {0, input_}, k));
    for (const char* name : {"fc2", "fc3"}) {
      layers_.push_back(Dense::from(tensors, name, {0, layers_.back().out}, k));
    }
    layers_.push_back(Dense::from(tensors, "out", {kAzimuthBins, layers_.back().out}, k));
    for (const Dense& d : layers_) widest_ = std::max(widest_, d.out);
    a_.resize(widest_);
    b_.resize(widest_);
  }
  NetworkArchitecture architecture() const override { return NetworkArchitecture::mlp_gcc; }
  Precision precision() const override { return Precision::float32; }
  void observe_layer_inputs(LayerInputObserver observer) override {
    observer_ = std::move(observer);
  }
  std::size_t input_size() const override { return input_; }
  std::size_t parameter_count() const override {
    std::size_t n = 0;
    for (const Dense& d : layers_) n += d.parameters();
    return n;
  }
  std::size_t multiply_accumulates() const override {
    std::size_t n = 0;
    for (const Dense& d : layers_) n += d.weight.size();
    return n;
  }
  void forward(std::span<const float> features, std::span<float> likelihood) override {
    check_size(features.size(), input_, "mlp-gcc");
    const float* x = features.data();
    for (std::size_t l = 0; l + 1 < layers_.size(); ++l) {
      float* y = (l % 2 == 0 ? a_ : b_).data();
      layers_[l].apply(x, 1, y, true, observer_);
      x = y;
    }
    layers_.back().apply(x, 1, likelihood.data(), false, observer_);
    for (float& v : likelihood.first(kAzimuthBins)) v = sigmoid(v);
  }

 private:
  LayerInputObserver observer_;
  std::size_t input_;
  std::vector<Dense> layers_;
  std::size_t widest_ = 0;
  std::vector<float> a_, b_;
};

// A k x k convolution with stride and zero padding on a [channels][height][width] image,
// as im2col + Dense; output [out][out_height][out_width] (PyTorch's order).
struct Conv2d {
  Dense dense;
  std::size_t channels, height, width, kernel, stride, pad, out_height, out_width;

  Conv2d(const TensorMap& tensors, const std::string& name, const FloatKernels& kernels,
         std::size_t c, std::size_t h, std::size_t w, std::size_t k, std::size_t s, std::size_t p)
      : dense(Dense::from(tensors, name, {0, c, k, k}, kernels)),
        channels(c),
        height(h),
        width(w),
        kernel(k),
        stride(s),
        pad(p),
        out_height((h + 2 * p - k) / s + 1),
        out_width((w + 2 * p - k) / s + 1) {}

  std::size_t columns() const { return out_height * out_width; }

  void im2col(const float* x, float* col) const {
    for (std::size_t c = 0; c < channels; ++c) {
      for (std::size_t i = 0; i < kernel; ++i) {
        for (std::size_t j = 0; j < kernel; ++j) {
          float* row = col + ((c * kernel + i) * kernel + j) * columns();
          for (std::size_t oh = 0; oh < out_height; ++oh) {
            // Signed: the padded border lies before index 0.
            const long long ih =
                static_cast<long long>(oh * stride + i) - static_cast<long long>(pad);
            for (std::size_t ow = 0; ow < out_width; ++ow) {
              const long long iw =
                  static_cast<long long>(ow * stride + j) - static_cast<long long>(pad);
              const bool inside = ih >= 0 && iw >= 0 && ih < static_cast<long long>(height) &&
                                  iw < static_cast<long long>(width);
              row[oh * out_width + ow] =
                  inside ? x[(c * height + static_cast<std::size_t>(ih)) * width +
                             static_cast<std::size_t>(iw)]
                         : 0.0f;
            }
          }
        }
      }
    }
  }
};

class CnnGccfb final : public Network {
 public:
  CnnGccfb(const TensorMap& tensors, const FeatureConfig& features, const FloatKernels& k) {
    std::size_t c = kPairs, h = features.mel_bands, w = features.delay_count();
    input_ = c * h * w;
    for (const char* name : {"conv1", "conv2", "conv3", "conv4"}) {
      convs_.emplace_back(tensors, name, k, c, h, w, 5, 2, 2);
      c = convs_.back().dense.out;
      h = convs_.back().out_height;
      w = convs_.back().out_width;
    }
    out_ = Dense::from(tensors, "out", {kAzimuthBins, c * h * w}, k);
    std::size_t col = 0, act = 0;
    for (const Conv2d& conv : convs_) {
      col = std::max(col, conv.dense.in * conv.columns());
      act = std::max(act, conv.dense.out * conv.columns());
    }
    col_.resize(col);
    a_.resize(act);
    b_.resize(act);
  }
  NetworkArchitecture architecture() const override { return NetworkArchitecture::cnn_gccfb; }
  Precision precision() const override { return Precision::float32; }
  void observe_layer_inputs(LayerInputObserver observer) override {
    observer_ = std::move(observer);
  }
  std::size_t input_size() const override { return input_; }
  std::size_t parameter_count() const override {
    std::size_t n = out_.parameters();
    for (const Conv2d& conv : convs_) n += conv.dense.parameters();
    return n;
  }
  std::size_t multiply_accumulates() const override {
    std::size_t n = out_.weight.size();
    for (const Conv2d& conv : convs_) n += conv.dense.weight.size() * conv.columns();
    return n;
  }
  void forward(std::span<const float> features, std::span<float> likelihood) override {
    check_size(features.size(), input_, "cnn-gccfb");
    const float* x = features.data();
    for (std::size_t l = 0; l < convs_.size(); ++l) {
      float* y = (l % 2 == 0 ? a_ : b_).data();
      convs_[l].im2col(x, col_.data());
      convs_[l].dense.apply(col_.data(), convs_[l].columns(), y, true, observer_);
      x = y;
    }
    out_.apply(x, 1, likelihood.data(), false, observer_);
    for (float& v : likelihood.first(kAzimuthBins)) v = sigmoid(v);
  }

 private:
  LayerInputObserver observer_;
  std::size_t input_ = 0;
  std::vector<Conv2d> convs_;
  Dense out_;
  std::vector<float> col_, a_, b_;
};

class TsnnGccfb final : public Network {
 public:
  TsnnGccfb(const TensorMap& tensors, const FeatureConfig& features, const FloatKernels& k)
      : bands_(features.mel_bands), delays_(features.delay_count()) {
    input_ = kPairs * bands_ * delays_;
    const Tensor& w = expect(tensors, "stage1.conv.weight", {0, kPairs, 0, delays_});
    band_window_ = w.shape[2];
    if (band_window_ == 0 || band_window_ > bands_) {
      throw std::invalid_argument("tensor 'stage1.conv.weight': a band window of " +
                                  std::to_string(band_window_) + " does not fit " +
                                  std::to_string(bands_) + " bands");
    }
    positions_ = bands_ - band_window_ + 1;
    conv1_ = Dense::from(tensors, "stage1.conv", {0, kPairs, band_window_, delays_}, k);
    fc1_ = Dense::from(tensors, "stage1.fc1", {0, conv1_.out}, k);
    fc2_ = Dense::from(tensors, "stage1.fc2", {kAzimuthBins, fc1_.out}, k);
    const Tensor& w2 = expect(tensors, "stage2.conv.weight", {0, positions_, 0});
    azimuth_window_ = w2.shape[2];
    if (azimuth_window_ % 2 == 0 || azimuth_window_ > kAzimuthBins) {
      throw std::invalid_argument(
          "tensor 'stage2.conv.weight': the azimuth window must be "
          "odd and at most 360, not " +
          std::to_string(azimuth_window_));
    }
    conv2_ = Dense::from(tensors, "stage2.conv", {0, positions_, azimuth_window_}, k);
    out_ = Dense::from(tensors, "stage2.out", {1, conv2_.out}, k);
    col1_.resize(conv1_.in * positions_);
    h1_.resize(conv1_.out * positions_);
    h2_.resize(fc1_.out * positions_);
    latent_.resize(kAzimuthBins * positions_);
    col2_.resize(conv2_.in * kAzimuthBins);
    h3_.resize(conv2_.out * kAzimuthBins);
  }
  NetworkArchitecture architecture() const override { return NetworkArchitecture::tsnn_gccfb; }
  Precision precision() const override { return Precision::float32; }
  void observe_layer_inputs(LayerInputObserver observer) override {
    observer_ = std::move(observer);
  }
  std::size_t input_size() const override { return input_; }
  std::size_t parameter_count() const override {
    return conv1_.parameters() + fc1_.parameters() + fc2_.parameters() + conv2_.parameters() +
           out_.parameters();
  }
  std::size_t multiply_accumulates() const override {
    return (conv1_.weight.size() + fc1_.weight.size() + fc2_.weight.size()) * positions_ +
           (conv2_.weight.size() + out_.weight.size()) * kAzimuthBins;
  }
  void forward(std::span<const float> features, std::span<float> likelihood) override {
    check_size(features.size(), input_, "tsnn-gccfb");
    // Stage 1, one subnet per band position p: column p holds bands p..p+window-1 of
    // every pair and delay, in the weight's [pair][band][delay] order.
    const float* x = features.data();
    for (std::size_t c = 0; c < kPairs; ++c) {
      for (std::size_t b = 0; b < band_window_; ++b) {
        for (std::size_t d = 0; d < delays_; ++d) {
          float* row = col1_.data() + ((c * band_window_ + b) * delays_ + d) * positions_;
          for (std::size_t p = 0; p < positions_; ++p) {
            row[p] = x[(c * bands_ + p + b) * delays_ + d];
          }
        }
      }
    }
    conv1_.apply(col1_.data(), positions_, h1_.data(), true, observer_);
    fc1_.apply(h1_.data(), positions_, h2_.data(), true, observer_);
    fc2_.apply(h2_.data(), positions_, latent_.data(), true, observer_);  // [azimuth][position]
    // Stage 2, one subnet per azimuth a over azimuths a-half..a+half (circular) of every
    // band position, in the weight's [position][offset] order.
    const std::size_t half = azimuth_window_ / 2;
    for (std::size_t p = 0; p < positions_; ++p) {
      for (std::size_t k = 0; k < azimuth_window_; ++k) {
        float* row = col2_.data() + (p * azimuth_window_ + k) * kAzimuthBins;
        for (std::size_t a = 0; a < kAzimuthBins; ++a) {
          const std::size_t source = (a + kAzimuthBins + k - half) % kAzimuthBins;
          row[a] = latent_[source * positions_ + p];
        }
      }
    }
    conv2_.apply(col2_.data(), kAzimuthBins, h3_.data(), true, observer_);
    out_.apply(h3_.data(), kAzimuthBins, likelihood.data(), false, observer_);
    for (float& v : likelihood.first(kAzimuthBins)) v = sigmoid(v);
  }

 private:
  LayerInputObserver observer_;
  std::size_t bands_, delays_, input_ = 0, band_window_ = 0, positions_ = 0, azimuth_window_ = 0;
  Dense conv1_, fc1_, fc2_, conv2_, out_;
  std::vector<float> col1_, h1_, h2_, latent_, col2_, h3_;
};

}  // namespace

std::unique_ptr<Network> make_network(NetworkArchitecture architecture, const TensorMap& tensors,
                                      const FeatureConfig& features, const FloatKernels& kernels) {
  switch (architecture) {
    case NetworkArchitecture::mlp_gcc: return std::make_unique<MlpGcc>(tensors, features, kernels);
    case NetworkArchitecture::cnn_gccfb:
      return std::make_unique<CnnGccfb>(tensors, features, kernels);
    case NetworkArchitecture::tsnn_gccfb:
      return std::make_unique<TsnnGccfb>(tensors, features, kernels);
  }
  throw std::invalid_argument("unknown network architecture");
}

}  // namespace earshot
