#pragma once
// Linear convolution by FFT (FFTW, one transform of the padded length), for applying
// room impulse responses to whole clips.

#include <span>
#include <vector>

namespace earshot::sim {

// The full convolution: signal.size() + kernel.size() - 1 samples (empty if either is).
std::vector<float> fft_convolve(std::span<const float> signal, std::span<const float> kernel);

// The full convolution of `signal` with each kernel (the signal transformed once).
std::vector<std::vector<float>> fft_convolve_each(std::span<const float> signal,
                                                  const std::vector<std::vector<float>>& kernels);
// The smallest n >= minimum whose only prime factors are 2, 3, 5 and 7 (fast for FFTW).
std::size_t fft_friendly_size(std::size_t minimum);

}  // namespace earshot::sim
