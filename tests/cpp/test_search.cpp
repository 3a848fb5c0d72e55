// The fast search returns exactly the exhaustive scan's choice (issue 6), on random and on clustered,
// near-duplicate data where rounding and ties matter most.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "surfsynth/search.hpp"

using namespace surfsynth;

namespace {

CandidateSet random_candidates(int32_t count, int size, uint32_t seed, bool clustered) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::normal_distribution<float> noise(0, 0.01f);
  CandidateSet set;
  set.size = size;
  set.stride = (size * 3 + 7) / 8 * 8;
  set.vectors.assign(size_t(count) * set.stride, 0.0f);
  std::vector<float> centre(size * 3);
  for (int32_t m = 0; m < count; ++m) {
    if (!clustered || m % 50 == 0)
      for (float& c : centre) c = u(rng);
    for (int x = 0; x < size * 3; ++x)
      set.vectors[size_t(m) * set.stride + x] = clustered ? centre[x] + (m % 7 == 0 ? 0.0f : noise(rng)) : u(rng);
    set.ids.push_back(m);
    set.values.push_back({0, 0, 0});
  }
  return set;
}

Query query_near(const CandidateSet& set, int32_t m, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0, 0.05f);
  Query q;
  q.stride = set.stride;
  const int p = set.size / 3;
  for (int rho = 0; rho < 3; ++rho) {
    q.rotated[rho].assign(set.stride, 0.0f);
    q.weight[rho].assign(set.stride, 0.0f);
  }
  std::vector<float> raw(set.size * 3);
  for (int x = 0; x < set.size * 3; ++x) raw[x] = set.vectors[size_t(m) * set.stride + x] + noise(rng);
  for (int rho = 0; rho < 3; ++rho)
    for (int t = 0; t < 3; ++t)
      for (int i = 0; i < 3 * p; ++i) {
        q.rotated[rho][3 * t * p + i] = raw[3 * ((t + rho) % 3) * p + i];
        q.weight[rho][3 * t * p + i] = 1.0f;
      }
  return q;
}

}  // namespace

TEST(Search, FastEqualsExhaustiveWithPenalties) {
  for (bool clustered : {false, true}) {
    for (int size : {12, 36}) {
      const CandidateSet set = random_candidates(3000, size, 11 + size, clustered);
      SearchIndex index = build_search_index(set);
      std::mt19937 rng(5);
      std::vector<double> factor(set.count(), 1.0);
      std::vector<float> lower(set.count(), 1.0f);
      SearchStats stats;
      for (int trial = 0; trial < 300; ++trial) {
        const Query q = query_near(set, int32_t(rng() % set.count()), trial);
        const Choice slow = best_candidate(set, q, factor);
        const Choice fast = fast_best_candidate(set, index, q, factor, stats);
        ASSERT_EQ(fast.candidate, slow.candidate) << "trial " << trial << " clustered " << clustered;
        ASSERT_EQ(fast.rotation, slow.rotation);
        ASSERT_EQ(fast.score, slow.score);
        // Penalise the winner the way the sampler does (powers of 4 and a non-power base).
        factor[slow.candidate] *= (trial % 2 ? 4.0 : 1.5625);
        float lo = float(factor[slow.candidate]);
        if (double(lo) > factor[slow.candidate]) lo = std::nextafter(lo, 0.0f);
        lower[slow.candidate] = lo;
        update_factors(index, lower, slow.candidate);
      }
      EXPECT_LT(stats.exact_evaluations, int64_t(300) * set.count() / 10) << "the bounds prune";
    }
  }
}
