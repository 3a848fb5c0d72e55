#include "surfsynth/base/random.hpp"

#include <numeric>
#include <utility>

namespace surfsynth {

std::vector<int32_t> Random::permutation(int32_t n) {
  std::vector<int32_t> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (int32_t i = n - 1; i > 0; --i) std::swap(p[i], p[below(uint64_t(i) + 1)]);
  return p;
}

}  // namespace surfsynth
