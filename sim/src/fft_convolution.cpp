#include "earshot/sim/fft_convolution.hpp"

#include <fftw3.h>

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

// Forward r2c of `data` zero-padded to n.
void forward(std::span<const float> data, std::size_t n, float* real, fftwf_complex* spectrum) {
  std::copy(data.begin(), data.end(), real);
  std::fill(real + data.size(), real + n, 0.0f);
  const Plan plan = make_plan(
      [&] { return fftwf_plan_dft_r2c_1d(static_cast<int>(n), real, spectrum, FFTW_ESTIMATE); });
  fftwf_execute(plan.get());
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

std::vector<float> fft_convolve(std::span<const float> signal, std::span<const float> kernel) {
  if (signal.empty() || kernel.empty()) return {};
  const std::size_t out_size = signal.size() + kernel.size() - 1;
  const std::size_t n = fft_friendly_size(out_size);
  const std::size_t bins = n / 2 + 1;
  auto real = fftw_alloc<float>(n);
  auto a = fftw_alloc<fftwf_complex>(bins);
  auto b = fftw_alloc<fftwf_complex>(bins);
  forward(signal, n, real.get(), a.get());
  forward(kernel, n, real.get(), b.get());
  const float scale = 1.0f / static_cast<float>(n);
  for (std::size_t k = 0; k < bins; ++k) {
    const std::complex<float> x(a[k][0], a[k][1]), y(b[k][0], b[k][1]);
    const std::complex<float> z = x * y * scale;
    a[k][0] = z.real();
    a[k][1] = z.imag();
  }
  const Plan plan = make_plan([&] {
    return fftwf_plan_dft_c2r_1d(static_cast<int>(n), a.get(), real.get(), FFTW_ESTIMATE);
  });
  fftwf_execute(plan.get());
  return std::vector<float>(real.get(), real.get() + out_size);
}

}  // namespace earshot::sim
