// The one random generator of brickkit: a seeded 64-bit Mersenne Twister with its own
// distributions, so that the same seed gives the same draws on every standard library.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace brickkit {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double Unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  // Uniform whole number in [lo, hi].
  int UniformInt(int lo, int hi) {
    return lo + static_cast<int>(Unit() * static_cast<double>(hi - lo + 1));
  }
  bool Bernoulli(double p) { return Unit() < p; }
  // Standard normal (Box-Muller; one draw per call, for simplicity).
  double Normal() {
    const double u1 = 1.0 - Unit();  // (0, 1]
    const double u2 = Unit();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  // A fresh generator for a sub-task, so that adding draws in one part of a world does not
  // shift every draw after it.
  Rng Fork() { return Rng(engine_()); }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace brickkit
