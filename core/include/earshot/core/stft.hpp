#pragma once
// Windowed real FFT of one multichannel frame (FFTW, single precision). Plans and
// buffers are made once at construction; transform() allocates nothing.

#include <complex>
#include <cstddef>
#include <memory>
#include <span>

namespace earshot {

class Stft {
 public:
  // Periodic Hamming window of `window` samples, `window`-point FFT per channel.
  Stft(std::size_t window, std::size_t channels);
  ~Stft();
  Stft(const Stft&) = delete;
  Stft& operator=(const Stft&) = delete;
  Stft(Stft&&) noexcept;
  Stft& operator=(Stft&&) noexcept;

  std::size_t window() const;
  std::size_t channels() const;
  std::size_t bins() const;  // window / 2 + 1

  // `interleaved` holds window * channels samples, frame-major (sample 0 of every
  // channel, then sample 1, ...). Throws std::invalid_argument on a wrong size.
  void transform(std::span<const float> interleaved);

  // Spectrum of channel c from the last transform(): bins() values.
  const std::complex<float>* spectrum(std::size_t c) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// w[n] = 0.54 - 0.46 cos(2 pi n / N), n = 0..N-1 (numpy's hamming(N+1)[:N]).
void periodic_hamming(std::span<float> window);

// Inverse real FFT helper for GCC-PHAT: r[n] = sum over the full Hermitian spectrum
// of Y[k] e^{+2 pi i k n / N}, from the N/2+1 non-negative bins (unnormalized).
class InverseRealFft {
 public:
  explicit InverseRealFft(std::size_t n);
  ~InverseRealFft();
  InverseRealFft(const InverseRealFft&) = delete;
  InverseRealFft& operator=(const InverseRealFft&) = delete;
  InverseRealFft(InverseRealFft&&) noexcept;
  InverseRealFft& operator=(InverseRealFft&&) noexcept;

  std::size_t size() const;
  std::complex<float>* input();  // N/2+1 bins; overwritten by execute()
  const float* execute();        // N samples

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace earshot
