// The fast search returns exactly the exhaustive scan's choice (docs/design.md "Exact fast search"), on
// random and on clustered, near-duplicate data where rounding and ties matter most.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "surfsynth/synthesis/search.hpp"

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

// With the candidates held in their three rotations (the sampler's index) or unrotated (the metric's:
// the query is then searched in its three rotations).
TEST(Search, FastEqualsExhaustiveWithPenalties) {
  for (int rotations : {3, 1})
  for (bool clustered : {false, true}) {
    for (int size : {12, 36}) {
      const CandidateSet set = random_candidates(3000, size, 11 + size, clustered);
      SearchIndex index = build_search_index(set, {}, rotations);
      std::mt19937 rng(5);
      std::vector<double> factor(set.count(), 1.0);
      std::vector<float> lower(set.count(), 1.0f);
      SearchStats stats;
      for (int trial = 0; trial < 300; ++trial) {
        const Query q = query_near(set, int32_t(rng() % set.count()), trial);
        const Choice slow = best_candidate(set, q, factor);
        const Choice fast = fast_best_candidate(set, index, q, factor, stats);
        ASSERT_EQ(fast.candidate, slow.candidate) << "trial " << trial << " clustered " << clustered
                                                  << " rotations " << rotations;
        ASSERT_EQ(fast.rotation, slow.rotation);
        ASSERT_EQ(fast.score, slow.score);
        // Penalise the winner the way the sampler does (powers of 4 and a non-power base).
        factor[slow.candidate] *= (trial % 2 ? 4.0 : 1.5625);
        float lo = float(factor[slow.candidate]);
        if (double(lo) > factor[slow.candidate]) lo = std::nextafter(lo, 0.0f);
        lower[slow.candidate] = lo;
        update_factors(index, lower, slow.candidate);
      }
      // Uniform noise in 108 dimensions has no structure to prune by; texture-like clusters do.
      if (clustered || size == 12) EXPECT_LT(stats.exact_evaluations, int64_t(300) * set.count() / 10) << size;
    }
  }
}

// The ranked lists hold exactly the exhaustive scan's best distinct candidates, with their raw distances,
// and a batch of queries gets the same lists as each query alone; with the candidates held in three
// rotations or unrotated.
TEST(Search, RankedListsAndBatchesMatchTheExhaustiveRanking) {
  for (int rotations : {3, 1})
  for (bool clustered : {false, true}) {
    const CandidateSet set = random_candidates(2000, 36, 23, clustered);
    SearchIndex index = build_search_index(set, {}, rotations);
    std::vector<double> factor(set.count(), 1.0);
    std::vector<float> lower(set.count(), 1.0f);
    std::mt19937 rng(8);
    for (int32_t m = 0; m < set.count(); m += 3) {  // some candidates already penalised
      factor[m] = 1.5625;
      lower[m] = 1.5625f;
    }
    update_factors(index, lower, -1);
    std::vector<Query> queries;
    for (int b = 0; b < 45; ++b) queries.push_back(query_near(set, int32_t(rng() % set.count()), 100 + b));
    std::vector<const Query*> pointers;
    for (const Query& q : queries) pointers.push_back(&q);
    for (int top : {1, 3}) {
      std::vector<RankedList> batch(queries.size());
      SearchStats stats;
      fast_top_candidates_batch(set, index, pointers.data(), int(queries.size()), factor, top, batch.data(), stats);
      for (size_t b = 0; b < queries.size(); ++b) {
        // Exhaustive ranking: each candidate's best rotation, sorted by (score, candidate, rotation).
        std::vector<Ranked> all;
        for (int32_t m = 0; m < set.count(); ++m) {
          float d[3];
          distances(queries[b], set.vectors.data() + size_t(m) * set.stride, d);
          Ranked best{{std::numeric_limits<double>::infinity(), m, 0}, 0};
          for (int rho = 0; rho < 3; ++rho) {
            const Ranked r{{double(d[rho]) * factor[m], m, rho}, d[rho]};
            if (r.choice < best.choice) best = r;
          }
          all.push_back(best);
        }
        std::sort(all.begin(), all.end(), [](const Ranked& a, const Ranked& b) { return a.choice < b.choice; });
        const RankedList single = fast_top_candidates(set, index, queries[b], factor, top, stats);
        ASSERT_EQ(single.size, top);
        ASSERT_EQ(batch[b].size, top);
        for (int e = 0; e < top; ++e) {
          EXPECT_EQ(single.entries[e].choice.candidate, all[e].choice.candidate)
              << "query " << b << " entry " << e << " rotations " << rotations;
          EXPECT_EQ(single.entries[e].choice.rotation, all[e].choice.rotation);
          EXPECT_EQ(single.entries[e].choice.score, all[e].choice.score);
          EXPECT_EQ(single.entries[e].distance, all[e].distance);
          EXPECT_EQ(batch[b].entries[e].choice.candidate, all[e].choice.candidate);
          EXPECT_EQ(batch[b].entries[e].choice.rotation, all[e].choice.rotation);
          EXPECT_EQ(batch[b].entries[e].distance, all[e].distance);
        }
      }
    }
  }
}

// Each candidate is in the index once per rotation, in full leaves except the last.
TEST(Search, IndexHoldsEveryRotationOnce) {
  const CandidateSet set = random_candidates(1000, 12, 4, false);
  const SearchIndex index = build_search_index(set);
  EXPECT_EQ(index.leaf_count, (3 * set.count() + kLeafSize - 1) / kLeafSize);
  std::vector<int> seen(3 * set.count(), 0);
  for (size_t s = 0; s < index.point_candidate.size(); ++s) {
    const int32_t m = index.point_candidate[s];
    if (m < 0) {
      EXPECT_GE(s, size_t(3 * set.count())) << "padding only at the end";
      continue;
    }
    ++seen[3 * m + index.point_rotation[s]];
    EXPECT_EQ(index.slot_of[m][index.point_rotation[s]], int32_t(s));
  }
  for (int v : seen) EXPECT_EQ(v, 1);
}
