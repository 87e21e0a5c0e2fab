#include "earshot/core/channel_health.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "earshot/core/signal_gate.hpp"

namespace earshot {

namespace {

constexpr float kMinusInf = -std::numeric_limits<float>::infinity();
// Correlation sums take every kCorrelationStride-th sample: an eighth of the work, and
// still some 1,500 products per lag in a block of 0.25 s at 48 kHz.
constexpr std::size_t kCorrelationStride = 8;

float dbfs_of_power(double power) {
  return power > 0 ? static_cast<float>(10.0 * std::log10(power)) : kMinusInf;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("channel health: " + what);
}

void validate(const ChannelHealthOptions& o) {
  require(o.channels >= 1 && o.channels <= kHealthMaxChannels,
          "channels is " + std::to_string(o.channels) + ", expected 1 to " +
              std::to_string(kHealthMaxChannels));
  require(o.sample_rate_hz > 0, "sample_rate_hz must be positive");
  const auto finite = [](double v) { return std::isfinite(v); };
  require(finite(o.block_seconds) && o.block_seconds > 0, "block_seconds must be positive");
  require(finite(o.dead_channel_db) && o.dead_channel_db >= 0, "dead_channel_db must be >= 0");
  require(!std::isnan(o.silent_level_dbfs), "silent_level_dbfs is NaN");
  require(finite(o.stuck_dc_dbfs), "stuck_dc_dbfs must be finite");
  require(finite(o.clip_level) && o.clip_level > 0 && o.clip_level <= 1,
          "clip_level must be in (0, 1]");
  require(finite(o.clip_fraction) && o.clip_fraction > 0 && o.clip_fraction <= 1,
          "clip_fraction must be in (0, 1]");
  require(finite(o.uncorrelated_below) && finite(o.correlated_above) &&
              o.uncorrelated_below < o.correlated_above,
          "uncorrelated_below must be below correlated_above");
  require(finite(o.onset_seconds) && o.onset_seconds >= 0, "onset_seconds must be >= 0");
  require(finite(o.release_seconds) && o.release_seconds >= 0, "release_seconds must be >= 0");
}

std::uint32_t blocks_for(double seconds, double block_seconds) {
  return std::max<std::uint32_t>(1,
                                 static_cast<std::uint32_t>(std::lround(seconds / block_seconds)));
}

}  // namespace

const char* channel_fault_name(std::uint8_t fault) {
  switch (fault) {
    case kChannelDead: return "dead";
    case kChannelStuck: return "stuck";
    case kChannelClipping: return "clipping";
    case kChannelUncorrelated: return "uncorrelated";
  }
  return "?";
}

bool ChannelHealth::Hysteresis::update(bool condition, std::uint32_t onset, std::uint32_t release) {
  run = condition == active ? 0 : run + 1;
  if (run >= (active ? release : onset)) {
    active = !active;
    run = 0;
  }
  return active;
}

ChannelHealth::ChannelHealth(const ChannelHealthOptions& options) : options_(options) {
  validate(options_);
  block_frames_ = static_cast<std::size_t>(
      std::lround(options_.block_seconds * static_cast<double>(options_.sample_rate_hz)));
  require(block_frames_ >= 8 * (2 * options_.max_lag_frames + 1),
          "a block of " + std::to_string(block_frames_) + " frames is too short for lags up to " +
              std::to_string(options_.max_lag_frames));
  onset_blocks_ = blocks_for(options_.onset_seconds, options_.block_seconds);
  release_blocks_ = blocks_for(options_.release_seconds, options_.block_seconds);
  block_.resize(block_frames_ * options_.channels);
  ab_.resize(2 * options_.max_lag_frames + 1);
  bb_.resize(2 * options_.max_lag_frames + 1);
  measured_.resize(options_.channels);
  faults_.resize(options_.channels);
  states_.resize(options_.channels * std::size(kChannelFaultBits));
}

bool ChannelHealth::any_fault() const {
  return silent_.active ||
         std::any_of(faults_.begin(), faults_.end(), [](std::uint8_t f) { return f != 0; });
}

bool ChannelHealth::observe(std::span<const float> interleaved, std::uint64_t first_frame) {
  const std::size_t channels = options_.channels;
  if (interleaved.size() % channels != 0) {
    throw std::invalid_argument("channel health: " + std::to_string(interleaved.size()) +
                                " samples are not whole frames of " + std::to_string(channels) +
                                " channels");
  }
  if (!started_ || first_frame != next_frame_) filled_ = 0;  // a gap: start the block again
  started_ = true;
  const std::size_t frames = interleaved.size() / channels;
  next_frame_ = first_frame + frames;
  bool finished = false;
  for (std::size_t k = 0; k < frames; ++k) {
    for (std::size_t c = 0; c < channels; ++c) {
      block_[c * block_frames_ + filled_] = interleaved[k * channels + c];
    }
    if (++filled_ == block_frames_) {
      block_end_frame_ = first_frame + k + 1;
      finish_block();
      filled_ = 0;
      finished = true;
    }
  }
  return finished;
}

void ChannelHealth::finish_block() {
  ++blocks_;
  measure_levels();
  measure_correlations();
  const bool silent =
      options_.silent_level_dbfs > kGateNeverDbfs && input_level_dbfs_ < options_.silent_level_dbfs;
  silent_.update(silent, onset_blocks_, release_blocks_);
  loudest_dbfs_ = kMinusInf;
  for (const ChannelMeasurement& m : measured_)
    loudest_dbfs_ = std::max(loudest_dbfs_, m.level_dbfs);
  if (silent) return;  // nothing to judge a channel by: its faults keep their state
  for (std::size_t c = 0; c < options_.channels; ++c) {
    const std::uint8_t now = conditions(c, loudest_dbfs_);
    std::uint8_t active = 0;
    for (std::size_t b = 0; b < std::size(kChannelFaultBits); ++b) {
      const std::uint8_t bit = kChannelFaultBits[b];
      if (states_[c * std::size(kChannelFaultBits) + b].update((now & bit) != 0, onset_blocks_,
                                                               release_blocks_)) {
        active |= bit;
      }
    }
    faults_[c] = active;
  }
}

void ChannelHealth::measure_levels() {
  const double n = static_cast<double>(block_frames_);
  double total_power = 0;
  for (std::size_t c = 0; c < options_.channels; ++c) {
    float* x = block_.data() + c * block_frames_;
    double sum = 0;
    std::size_t clipped = 0;
    for (std::size_t k = 0; k < block_frames_; ++k) {
      sum += x[k];
      if (std::fabs(x[k]) >= options_.clip_level) ++clipped;
    }
    const double mean = sum / n;
    double ac = 0;
    for (std::size_t k = 0; k < block_frames_; ++k) {
      const double v = x[k] - mean;
      ac += v * v;
    }
    total_power += ac + n * mean * mean;
    ChannelMeasurement& m = measured_[c];
    m.level_dbfs = dbfs_of_power(ac / n);
    m.dc = static_cast<float>(mean);
    m.clip_fraction = static_cast<float>(static_cast<double>(clipped) / n);
    // The correlations want the signal about its mean.
    const auto mean_f = static_cast<float>(mean);
    for (std::size_t k = 0; k < block_frames_; ++k) x[k] -= mean_f;
  }
  input_level_dbfs_ = dbfs_of_power(total_power / (n * static_cast<double>(options_.channels)));
}

void ChannelHealth::measure_correlations() {
  const std::size_t channels = options_.channels;
  for (ChannelMeasurement& m : measured_) m.correlation = -1;
  if (channels < 2 || channels > kHealthMaxCorrelatedChannels) return;
  const std::size_t lag = options_.max_lag_frames;
  for (std::size_t i = 0; i < channels; ++i) {
    for (std::size_t j = i + 1; j < channels; ++j) {
      const float* a = block_.data() + i * block_frames_;
      const float* b = block_.data() + j * block_frames_;
      // The lags are the inner loop: independent sums the compiler vectorizes, where a
      // sum over samples would be one serial chain.
      std::fill(ab_.begin(), ab_.end(), 0.0f);
      std::fill(bb_.begin(), bb_.end(), 0.0f);
      float aa = 0;
      const std::size_t lags = 2 * lag + 1;
      for (std::size_t k = lag; k + lag < block_frames_; k += kCorrelationStride) {
        const float u = a[k];
        const float* v = b + k - lag;  // v[shift]: b delayed by shift - lag
        aa += u * u;
        for (std::size_t shift = 0; shift < lags; ++shift) {
          ab_[shift] += u * v[shift];
          bb_[shift] += v[shift] * v[shift];
        }
      }
      float best = 0;
      for (std::size_t shift = 0; shift < lags; ++shift) {
        if (aa > 0 && bb_[shift] > 0) {
          best =
              std::max(best, static_cast<float>(ab_[shift] / std::sqrt(double{aa} * bb_[shift])));
        }
      }
      measured_[i].correlation = std::max(measured_[i].correlation, best);
      measured_[j].correlation = std::max(measured_[j].correlation, best);
      pair_correlation_[i * kHealthMaxCorrelatedChannels + j] = best;
    }
  }
}

std::uint8_t ChannelHealth::conditions(std::size_t channel, float loudest_dbfs) const {
  const ChannelMeasurement& m = measured_[channel];
  std::uint8_t now = 0;
  const bool dc_present = std::fabs(m.dc) >= std::pow(10.0, options_.stuck_dc_dbfs / 20.0);
  const bool others_louder =
      options_.dead_channel_db > 0 && m.level_dbfs < loudest_dbfs - options_.dead_channel_db;
  // Stuck: a constant far from zero, beside louder channels or none with any sound.
  if (dc_present && (others_louder || m.level_dbfs < options_.silent_level_dbfs)) {
    now |= kChannelStuck;
  } else if (others_louder && loudest_dbfs >= options_.silent_level_dbfs) {
    now |= kChannelDead;
  }
  if (m.clip_fraction >= options_.clip_fraction) now |= kChannelClipping;
  const std::size_t channels = options_.channels;
  if ((now & (kChannelDead | kChannelStuck)) == 0 && channels >= 3 &&
      channels <= kHealthMaxCorrelatedChannels && m.correlation < options_.uncorrelated_below) {
    bool others_agree = false;
    for (std::size_t i = 0; i < channels; ++i) {
      for (std::size_t j = i + 1; j < channels; ++j) {
        if (i != channel && j != channel &&
            pair_correlation_[i * kHealthMaxCorrelatedChannels + j] >= options_.correlated_above) {
          others_agree = true;
        }
      }
    }
    if (others_agree) now |= kChannelUncorrelated;
  }
  return now;
}

std::string describe_health(bool input_silent, std::span<const std::uint8_t> channel_faults) {
  std::string text = input_silent ? "input silent" : "";
  for (std::size_t c = 0; c < channel_faults.size(); ++c) {
    for (const std::uint8_t bit : kChannelFaultBits) {
      if ((channel_faults[c] & bit) == 0) continue;
      if (!text.empty()) text += ", ";
      text += "channel " + std::to_string(c) + " " + channel_fault_name(bit);
    }
  }
  return text.empty() ? "ok" : text;
}

}  // namespace earshot
