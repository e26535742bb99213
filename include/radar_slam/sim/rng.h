// A small, portable random number generator for the simulator: xoshiro256**
// seeded through splitmix64, with its own uniform, normal, exponential and
// Poisson draws. The standard library's distributions are implementation
// defined, so they are not used: the same seed gives the same numbers with
// any compiler. Each component draws from its own stream (seed, stream id),
// so a change in one component does not shift the numbers of another.
#pragma once

#include <cmath>
#include <cstdint>

namespace radar_slam {
namespace sim {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0, uint64_t stream = 0) {
    uint64_t z = seed ^ (0x9E3779B97F4A7C15ull * (stream + 1));
    for (auto& w : s_) w = splitmix(z);
  }

  uint64_t next() {
    const uint64_t r = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return r;
  }

  // [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

  // Standard normal by the Box-Muller transform (the second value is kept).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double m = std::sqrt(-2.0 * std::log(u1));
    spare_ = m * std::sin(2.0 * 3.14159265358979323846 * u2);
    has_spare_ = true;
    return m * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

  // Exponential with mean 1 (the power fading of a Swerling-1 target).
  double exponential() { return -std::log1p(-uniform()); }

  // Poisson: Knuth's product method for small means, a rounded normal above 30.
  int poisson(double lambda) {
    if (!(lambda > 0.0)) return 0;
    if (lambda > 30.0) {
      const double v = std::floor(normal(lambda, std::sqrt(lambda)) + 0.5);
      return v < 0.0 ? 0 : static_cast<int>(v);
    }
    const double limit = std::exp(-lambda);
    double p = uniform();
    int k = 0;
    while (p > limit) {
      p *= uniform();
      ++k;
    }
    return k;
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t splitmix(uint64_t& z) {
    uint64_t r = (z += 0x9E3779B97F4A7C15ull);
    r = (r ^ (r >> 30)) * 0xBF58476D1CE4E5B9ull;
    r = (r ^ (r >> 27)) * 0x94D049BB133111EBull;
    return r ^ (r >> 31);
  }
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace sim
}  // namespace radar_slam
