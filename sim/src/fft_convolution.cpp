#include "earshot/sim/fft_convolution.hpp"

#include <fftw3.h>

#include <algorithm>
#include <complex>
#include <memory>
#include <mutex>
#include <new>

#include "earshot/core/fftw_planner.hpp"

namespace earshot::sim {

namespace {

using detail::fftw_alloc;
using detail::Plan;

// Makes a plan under the planner lock; it is destroyed under the lock too.
template <typename Make>
Plan make_plan(Make make) {
  std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
  return Plan(make());
}

}  // namespace

std::size_t fft_friendly_size(std::size_t minimum) {
  for (std::size_t n = std::max<std::size_t>(minimum, 1);; ++n) {
    std::size_t m = n;
    for (const std::size_t p : {2u, 3u, 5u, 7u}) {
      while (m % p == 0) m /= p;
    }
    if (m == 1) return n;
  }
}

std::vector<std::vector<float>> fft_convolve_each(std::span<const float> signal,
                                                  const std::vector<std::vector<float>>& kernels) {
  std::vector<std::vector<float>> out(kernels.size());
  std::size_t longest = 0;
  for (const std::vector<float>& k : kernels) longest = std::max(longest, k.size());
  if (signal.empty() || longest == 0) return out;
  // One transform size for all, so the signal is transformed once.
  const std::size_t n = fft_friendly_size(signal.size() + longest - 1);
  const std::size_t bins = n / 2 + 1;
  auto real = fftw_alloc<float>(n);
  auto a = fftw_alloc<fftwf_complex>(bins);
  auto b = fftw_alloc<fftwf_complex>(bins);
  const Plan r2c = make_plan([&] {
    return fftwf_plan_dft_r2c_1d(static_cast<int>(n), real.get(), b.get(), FFTW_ESTIMATE);
  });
  const Plan c2r = make_plan([&] {
    return fftwf_plan_dft_c2r_1d(static_cast<int>(n), b.get(), real.get(), FFTW_ESTIMATE);
  });
  auto forward = [&](std::span<const float> data, fftwf_complex* spectrum) {
    std::copy(data.begin(), data.end(), real.get());
    std::fill(real.get() + data.size(), real.get() + n, 0.0f);
    fftwf_execute_dft_r2c(r2c.get(), real.get(), spectrum);
  };
  forward(signal, a.get());
  const float scale = 1.0f / static_cast<float>(n);
  for (std::size_t m = 0; m < kernels.size(); ++m) {
    if (kernels[m].empty()) continue;
    forward(kernels[m], b.get());
    for (std::size_t k = 0; k < bins; ++k) {
      const std::complex<float> x(a[k][0], a[k][1]), y(b[k][0], b[k][1]);
      const std::complex<float> z = x * y * scale;
      b[k][0] = z.real();
      b[k][1] = z.imag();
    }
    fftwf_execute_dft_c2r(c2r.get(), b.get(), real.get());
    out[m].assign(real.get(), real.get() + signal.size() + kernels[m].size() - 1);
  }
  return out;
}

std::vector<float> fft_convolve(std::span<const float> signal, std::span<const float> kernel) {
  if (signal.empty() || kernel.empty()) return {};
  return std::move(
      fft_convolve_each(signal, {std::vector<float>(kernel.begin(), kernel.end())}).front());
}

}  // namespace earshot::sim
