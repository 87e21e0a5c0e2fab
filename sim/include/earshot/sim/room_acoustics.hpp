#pragma once
// Room impulse responses of shoebox rooms by the image-source method (Allen & Berkley,
// 1979), for the simulator. Each image arrives at its exact, fractional delay through
// a Hann-windowed sinc, attenuated by 1/r (gain 1 at 1 m), by the walls it bounced off
// and by the microphone's first-order directivity toward its direction of arrival.
// Wall absorption comes from a target RT60 through Sabine's formula: the decay this
// image model produces, measured by Schroeder integration, follows Sabine's prediction
// (with Eyring's, the measured decay came out about 30 % longer than requested at
// RT60 0.2-0.4 s in the tests' room).

#include <array>
#include <cstddef>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include "earshot/core/array_geometry.hpp"

namespace earshot::sim {

struct Room {
  Vec3 size;  // metres along x, y, z; the room spans [0, size] on each axis
  // Energy absorption coefficient of each wall: x = 0, x = Lx, y = 0, y = Ly, z = 0, z = Lz.
  std::array<double, 6> absorption{};
};

// The uniform absorption that gives `rt60_s` by Sabine: RT60 = 0.161 V / (S a). Throws
// std::invalid_argument for a non-positive RT60 or room dimension, or an RT60 too short
// for the room (a >= 1).
double sabine_absorption(const Vec3& size, double rt60_s);
// Sabine's RT60 of a room: 0.161 V / sum(S_w a_w).
double sabine_rt60(const Room& room);

// First-order directivity g(theta) = a + (1 - a) cos(theta), theta from the look axis.
struct Directivity {
  double a = 1.0;  // 1 omni, 0.75 subcardioid, 0.5 cardioid, 0.37 supercardioid,
                   // 0.25 hypercardioid, 0 figure-of-eight
  static Directivity omni() { return {1.0}; }
  static Directivity cardioid() { return {0.5}; }
  static Directivity supercardioid() { return {0.37}; }
  double gain(double cos_theta) const { return a + (1.0 - a) * cos_theta; }
};
// "omni", "subcardioid", "cardioid", "supercardioid", "hypercardioid", "figure8";
// throws std::invalid_argument naming the accepted ones.
Directivity directivity_from_string(const std::string& name);

struct RirOptions {
  double sample_rate_hz = 48000.0;
  double speed_of_sound = 343.0;
  std::size_t length = 0;     // samples; 0: RT60 (Sabine) of the room plus the direct delay
  int sinc_half_width = 32;   // taps on each side of an image's delay
  double highpass_hz = 50.0;  // removes the image model's DC (0: none)
  // room_impulse_responses: exact images until the reverberation has decayed by this
  // much and for at least late_tail_min_s after the direct sound, then the statistical
  // tail; 0: images throughout.
  double late_tail_after_db = 20.0;
  double late_tail_min_s = 0.08;
};

// One microphone's impulse response from `source` (both inside the room). The look
// axis of `mic` (if any) orients `pattern`; an omni microphone ignores it.
std::vector<float> image_source_rir(const Room& room, const Vec3& source, const Microphone& mic,
                                    const Directivity& pattern, const RirOptions& options = {});

// The impulse responses at every microphone of `mics` from `source`: exact images (as
// image_source_rir) until the reverberation has decayed by options.late_tail_after_db
// (Sabine; at least late_tail_min_s after the direct sound), then a statistical late
// tail, as fast room simulators do (gpuRIR, Diaz-Guerra et al. 2021): diffuse noise at
// the microphones, with exactly the coherence sin(kd)/(kd) between them, under the
// exponential decay of the room's Sabine RT60, at the energy per sample the images have
// (above 50 Hz) over the 40 ms before it. Late reflections are dense and arrive from
// every direction, so the tail keeps the level, decay and coherence at a fraction of
// the cost: in a 90 m3 room at RT60 0.6 s a microphone has about 400 thousand images,
// 15 thousand before 20 dB. Past the transition a specular shoebox decays ever more
// slowly (its axial images bounce least), the tail at Sabine's rate, as rooms with
// scattering walls do. The microphones' directivity shapes the tail's level (through
// the images it is matched to), not its coherence. One length for all microphones:
// the farthest one's.
std::vector<std::vector<float>> room_impulse_responses(const Room& room, const Vec3& source,
                                                       std::span<const Microphone> mics,
                                                       const Directivity& pattern,
                                                       const RirOptions& options,
                                                       std::mt19937_64& rng);

// RT60 measured from an impulse response: Schroeder backward integration, a line fitted
// to the decay between -5 and -25 dB (T20), extrapolated to 60 dB. Throws when the
// response does not decay by 25 dB.
double schroeder_rt60(std::span<const float> rir, double sample_rate_hz);

// In-place second-order Butterworth high-pass (bilinear transform), causal.
void highpass(std::span<float> signal, double cutoff_hz, double sample_rate_hz);

}  // namespace earshot::sim
