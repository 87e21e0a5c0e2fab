#pragma once
// One frame of audio in, one feature tensor out: GCC-PHAT [pair][delay] or GCCFB
// [pair][band][delay] (docs/DESIGN.md). All buffers are made at construction; compute()
// does not allocate.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/feature_kernels.hpp"
#include "earshot/core/mel_filterbank.hpp"
#include "earshot/core/steering_table.hpp"
#include "earshot/core/stft.hpp"

namespace earshot {

class FeatureExtractor {
 public:
  FeatureExtractor(const ArrayGeometry& array, const FeatureConfig& config, FeatureKind kind,
                   const FeatureKernels& kernels = feature_kernels(default_isa()));

  FeatureKind kind() const { return kind_; }
  const FeatureConfig& config() const { return config_; }
  const FeatureKernels& kernels() const { return *kernels_; }
  std::size_t channels() const { return channels_; }
  std::size_t pair_count() const { return pairs_.size(); }
  const std::vector<MicPair>& pairs() const { return pairs_; }

  // Samples one frame needs: window * channels, interleaved.
  std::size_t input_size() const { return config_.window * channels_; }
  // Shape of one frame's features: {pairs, delays} or {pairs, bands, delays}.
  std::vector<std::size_t> frame_shape() const;
  std::size_t output_size() const;

  // Throws std::invalid_argument when the spans have the wrong size.
  void compute(std::span<const float> interleaved_window, std::span<float> out);

 private:
  void compute_gcc_phat(std::span<float> out);
  void compute_gccfb(std::span<float> out);

  FeatureConfig config_;
  FeatureKind kind_;
  const FeatureKernels* kernels_;
  std::size_t channels_;
  std::vector<MicPair> pairs_;
  Stft stft_;
  // Only what the kind needs is built: the filters and steering table for GCCFB, the
  // inverse FFT for GCC-PHAT.
  std::optional<MelFilterbank> mel_;
  std::optional<SteeringTable> steering_;
  std::optional<InverseRealFft> inverse_;
  std::vector<float> p_re_;
  std::vector<float> p_im_;
};

}  // namespace earshot
