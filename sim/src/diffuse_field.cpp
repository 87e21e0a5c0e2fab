#include "earshot/sim/diffuse_field.hpp"

#include <cmath>
#include <complex>
#include <numbers>

#include "earshot/core/stft.hpp"
#include "earshot/sim/fft_convolution.hpp"
#include "earshot/sim/normal_noise.hpp"

namespace earshot::sim {

namespace {

// L with L L^T = C for the coherence matrix C (lower triangle, row-major, channels x
// channels) of bin k: C_ij = sin(x) / x with x = k step_ij, sin(x) the imaginary part of
// phasor_ij = exp(i k step_ij), which the call advances to bin k + 1.
void coherence_cholesky(std::size_t k, std::span<const double> step,
                        std::span<std::complex<double>> phasor,
                        std::span<const std::complex<double>> turn, std::size_t channels,
                        std::vector<double>& lower) {
  for (std::size_t i = 0; i < channels; ++i) {
    for (std::size_t j = 0; j <= i; ++j) {
      const std::size_t ij = i * channels + j;
      const double x = static_cast<double>(k) * step[ij];
      // A hair of diagonal loading: at low frequencies the matrix is nearly all ones.
      double sum = (i == j ? 1.0 + 1e-9 : phasor[ij].imag() / x);
      phasor[ij] *= turn[ij];
      for (std::size_t m = 0; m < j; ++m) sum -= lower[i * channels + m] * lower[j * channels + m];
      if (i == j) {
        lower[i * channels + i] = std::sqrt(std::max(sum, 0.0));
      } else {
        const double pivot = lower[j * channels + j];
        lower[i * channels + j] = pivot > 0 ? sum / pivot : 0.0;
      }
    }
  }
}

}  // namespace

std::vector<float> diffuse_field(std::span<const Vec3> points, std::size_t length, double fs,
                                 std::mt19937_64& rng, double c) {
  const std::size_t channels = points.size();
  if (length == 0 || channels == 0) return {};
  // One period of n samples made in the frequency domain: every bin mixes independent
  // complex Gaussians through the Cholesky factor of the coherence matrix.
  const std::size_t n = fft_friendly_size(length);
  const std::size_t bins = n / 2 + 1;
  // Per pair, the phase k d w_1 / c advances by `step` from bin to bin.
  std::vector<double> step(channels * channels);
  std::vector<std::complex<double>> phasor(channels * channels), turn(channels * channels);
  for (std::size_t i = 0; i < channels; ++i) {
    for (std::size_t j = 0; j < channels; ++j) {
      const Vec3 d = points[i] - points[j];
      const std::size_t ij = i * channels + j;
      step[ij] = 2 * std::numbers::pi * fs / static_cast<double>(n) * std::sqrt(dot(d, d)) / c;
      turn[ij] = std::polar(1.0, step[ij]);
      phasor[ij] = turn[ij];  // bin 1
    }
  }
  std::vector<std::vector<std::complex<double>>> spectra(channels,
                                                         std::vector<std::complex<double>>(bins));
  NormalNoise gauss(rng());
  std::vector<double> lower(channels * channels);
  std::vector<std::complex<double>> g(channels);
  for (std::size_t k = 1; k + 1 < bins; ++k) {
    coherence_cholesky(k, step, phasor, turn, channels, lower);
    for (std::size_t m = 0; m < channels; ++m) g[m] = {gauss(), gauss()};
    for (std::size_t i = 0; i < channels; ++i) {
      std::complex<double> x = 0;
      for (std::size_t j = 0; j <= i; ++j) x += lower[i * channels + j] * g[j];
      spectra[i][k] = x;
    }
  }
  // Unit variance per channel: each bin holds a power of 2 (the coherence's diagonal is
  // 1, real and imaginary parts), and FFTW's unnormalized c2r sums every bin twice (with
  // its conjugate), so the samples' variance is 2 n before scaling.
  const double scale = 1.0 / std::sqrt(2.0 * static_cast<double>(n));
  std::vector<float> out(channels * length);
  InverseRealFft inverse(n);
  for (std::size_t m = 0; m < channels; ++m) {
    std::complex<float>* in = inverse.input();
    for (std::size_t k = 0; k < bins; ++k) in[k] = std::complex<float>(spectra[m][k] * scale);
    const float* samples = inverse.execute();
    for (std::size_t t = 0; t < length; ++t) out[t * channels + m] = samples[t];
  }
  return out;
}

}  // namespace earshot::sim
