#include "earshot/core/stft.hpp"

#include "earshot/core/fftw_planner.hpp"

#include <fftw3.h>

#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace earshot {

std::mutex& detail::fftw_planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

namespace {

using detail::fftw_planner_mutex;

// FFTW_ESTIMATE: the plan depends only on the size, so results are the same bytes on
// every run (FFTW_MEASURE may pick a different algorithm each time).
constexpr unsigned kPlanFlags = FFTW_ESTIMATE | FFTW_DESTROY_INPUT;

using detail::fftw_alloc;
using detail::FftwBuffer;
using detail::Plan;

}  // namespace

void periodic_hamming(std::span<float> window) {
  const double n = static_cast<double>(window.size());
  for (std::size_t i = 0; i < window.size(); ++i) {
    window[i] = static_cast<float>(
        0.54 - 0.46 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / n));
  }
}

struct Stft::Impl {
  std::size_t window;
  std::size_t channels;
  std::size_t bins;
  // Channel spectra start on 64-byte boundaries: FFTW's new-array execute needs the
  // alignment of the planned arrays, and bins * 8 bytes is not a multiple of 16.
  std::size_t stride;
  std::unique_ptr<float[]> taper;
  FftwBuffer<float> input;           // one channel, windowed
  FftwBuffer<fftwf_complex> output;  // channels * stride
  Plan plan;
};

Stft::Stft(std::size_t window, std::size_t channels) : impl_(std::make_unique<Impl>()) {
  if (window < 2 || channels == 0) {
    throw std::invalid_argument("Stft: window must be >= 2 and channels >= 1");
  }
  Impl& s = *impl_;
  s.window = window;
  s.channels = channels;
  s.bins = window / 2 + 1;
  s.stride = (s.bins + 7) / 8 * 8;
  s.taper = std::make_unique<float[]>(window);
  periodic_hamming({s.taper.get(), window});
  s.input = fftw_alloc<float>(window);
  s.output = fftw_alloc<fftwf_complex>(channels * s.stride);
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  s.plan.reset(
      fftwf_plan_dft_r2c_1d(static_cast<int>(window), s.input.get(), s.output.get(), kPlanFlags));
  if (!s.plan)
    throw std::runtime_error("FFTW could not plan a real FFT of " + std::to_string(window) +
                             " points");
}

Stft::~Stft() = default;
Stft::Stft(Stft&&) noexcept = default;
Stft& Stft::operator=(Stft&&) noexcept = default;

std::size_t Stft::window() const { return impl_->window; }
std::size_t Stft::channels() const { return impl_->channels; }
std::size_t Stft::bins() const { return impl_->bins; }

void Stft::transform(std::span<const float> interleaved) {
  Impl& s = *impl_;
  if (interleaved.size() != s.window * s.channels) {
    throw std::invalid_argument("Stft::transform: got " + std::to_string(interleaved.size()) +
                                " samples, expected " + std::to_string(s.window * s.channels));
  }
  for (std::size_t c = 0; c < s.channels; ++c) {
    for (std::size_t n = 0; n < s.window; ++n) {
      s.input[n] = interleaved[n * s.channels + c] * s.taper[n];
    }
    // New-array execute: same sizes and alignment as the planned buffers.
    fftwf_execute_dft_r2c(s.plan.get(), s.input.get(), s.output.get() + c * s.stride);
  }
}

const std::complex<float>* Stft::spectrum(std::size_t c) const {
  // fftwf_complex is float[2], layout-compatible with std::complex<float>.
  return reinterpret_cast<const std::complex<float>*>(impl_->output.get() + c * impl_->stride);
}

struct InverseRealFft::Impl {
  std::size_t n;
  FftwBuffer<fftwf_complex> input;
  FftwBuffer<float> output;
  Plan plan;
};

InverseRealFft::InverseRealFft(std::size_t n) : impl_(std::make_unique<Impl>()) {
  if (n < 2) throw std::invalid_argument("InverseRealFft: size must be >= 2");
  Impl& s = *impl_;
  s.n = n;
  s.input = fftw_alloc<fftwf_complex>(n / 2 + 1);
  s.output = fftw_alloc<float>(n);
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  s.plan.reset(
      fftwf_plan_dft_c2r_1d(static_cast<int>(n), s.input.get(), s.output.get(), kPlanFlags));
  if (!s.plan)
    throw std::runtime_error("FFTW could not plan an inverse real FFT of " + std::to_string(n) +
                             " points");
}

InverseRealFft::~InverseRealFft() = default;
InverseRealFft::InverseRealFft(InverseRealFft&&) noexcept = default;
InverseRealFft& InverseRealFft::operator=(InverseRealFft&&) noexcept = default;

std::size_t InverseRealFft::size() const { return impl_->n; }
std::complex<float>* InverseRealFft::input() {
  return reinterpret_cast<std::complex<float>*>(impl_->input.get());
}
const float* InverseRealFft::execute() {
  fftwf_execute(impl_->plan.get());
  return impl_->output.get();
}

}  // namespace earshot
