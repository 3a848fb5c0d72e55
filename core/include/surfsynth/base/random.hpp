#pragma once
// Seeded randomness that is the same on every platform and standard library (std:: distributions
// are implementation-defined, so results would differ between compilers).
#include <cstdint>
#include <random>
#include <vector>

namespace surfsynth {

class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}
  // Uniform integer in [0, n), n > 0 (multiply-shift: deterministic, bias below 2^-32 for our n).
  uint64_t below(uint64_t n) { return static_cast<uint64_t>((static_cast<unsigned __int128>(engine_()) * n) >> 64); }
  // A uniformly random permutation of 0..n-1 (Fisher-Yates).
  std::vector<int32_t> permutation(int32_t n);

 private:
  std::mt19937_64 engine_;
};

}  // namespace surfsynth
