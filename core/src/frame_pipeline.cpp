#include "earshot/core/frame_pipeline.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace earshot {

FramePipeline::FramePipeline(std::unique_ptr<Localizer> localizer, std::size_t channels,
                             const FeatureConfig& framing, const DecodeOptions& decode)
    : localizer_(std::move(localizer)),
      channels_(channels),
      framing_(framing),
      decode_(decode),
      window_(framing.window * channels) {
  framing_.validate();
  if (framing_.window % framing_.hop != 0) {
    throw std::invalid_argument("frame pipeline: the window must be a whole number of hops");
  }
  if (!localizer_ || localizer_->input_size() != window_.size()) {
    throw std::invalid_argument("frame pipeline: the method expects " +
                                std::to_string(localizer_ ? localizer_->input_size() : 0) +
                                " samples per frame, the framing gives " +
                                std::to_string(window_.size()));
  }
}

bool FramePipeline::push_hop(std::span<const float> hop, std::uint64_t first_sample_index,
                             FrameResult& out) {
  const std::size_t hop_size = hop_samples();
  if (hop.size() != hop_size || first_sample_index % framing_.hop != 0) {
    throw std::invalid_argument("frame pipeline: a hop is " + std::to_string(hop_size) +
                                " samples starting at a multiple of " +
                                std::to_string(framing_.hop));
  }
  if (first_sample_index != next_sample_index_) filled_hops_ = 0;  // a gap: start again
  next_sample_index_ = first_sample_index + framing_.hop;

  // Slide the window by one hop and append (window/hop is 2 by default: one move).
  std::move(window_.begin() + static_cast<std::ptrdiff_t>(hop_size), window_.end(),
            window_.begin());
  std::copy(hop.begin(), hop.end(), window_.end() - static_cast<std::ptrdiff_t>(hop_size));
  const std::size_t hops_per_window = framing_.window / framing_.hop;
  filled_hops_ = std::min(filled_hops_ + 1, hops_per_window);
  if (filled_hops_ < hops_per_window) return false;

  const std::uint64_t last = first_sample_index + framing_.hop - 1;
  out.last_sample_index = last;
  out.frame_index = (last + 1 - framing_.window) / framing_.hop;
  localizer_->localize(window_, out.likelihood);
  out.count = decode_likelihood(out.likelihood, decode_, out.predictions);
  return true;
}

}  // namespace earshot
