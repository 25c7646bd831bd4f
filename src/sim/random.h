// Portable random numbers for the simulator: std::mt19937_64 with our own
// uniform/normal transforms (std::*_distribution differ between standard
// libraries), and splitmix64 to derive independent streams from one seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace wc::sim {

// splitmix64 of (seed, stream): a well-mixed seed for an independent stream.
inline uint64_t MixSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0.
  int Index(int n) {
    const int i = static_cast<int>(Uniform() * n);
    return i < n ? i : n - 1;
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  // +1 or -1 with equal probability.
  double Sign() { return Uniform() < 0.5 ? -1.0 : 1.0; }

  // Standard normal by Box-Muller; the pair's second value is kept for the
  // next call (so the stream depends only on the sequence of calls).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  // Normal clamped to [lo, hi] (for anthropometric spreads with hard limits).
  double ClampedNormal(double mean, double sigma, double lo, double hi) {
    const double v = Normal(mean, sigma);
    return v < lo ? lo : (v > hi ? hi : v);
  }
  // Log-normal with the given median and log-sigma.
  double LogNormal(double median, double log_sigma) {
    return median * std::exp(log_sigma * Normal());
  }
  // Exponential with the given mean.
  double Exponential(double mean) { return -mean * std::log(1.0 - Uniform()); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

// A stationary AR(1) / discretised Ornstein-Uhlenbeck process with standard
// deviation `sigma` and correlation time `tau` seconds, stepped by dt.
class OuProcess {
 public:
  OuProcess() = default;
  OuProcess(double sigma, double tau, Rng* rng)
      : sigma_(sigma), tau_(tau), x_(sigma * rng->Normal()) {}
  double value() const { return x_; }
  double Step(double dt, Rng* rng) {
    const double rho = std::exp(-dt / tau_);
    x_ = rho * x_ + sigma_ * std::sqrt(1.0 - rho * rho) * rng->Normal();
    return x_;
  }

 private:
  double sigma_ = 0, tau_ = 1, x_ = 0;
};

}  // namespace wc::sim
