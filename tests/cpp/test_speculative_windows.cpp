// The speculate-and-validate scheduler (speculative_windows.hpp) gives exactly the one-by-one result
// for any window and thread count, on a toy sampler whose every visit reads its neighbours and a
// global scale that some commits change (as a rise of cmin does).
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <numeric>
#include <vector>

#include "surfsynth/base/random.hpp"
#include "surfsynth/synthesis/speculative_windows.hpp"

namespace surfsynth {
namespace {

constexpr int32_t kFaces = 6000;

Neighbourhoods ring_neighbourhoods() {  // face i reads i-3..i+3 on a ring, one entry left off the mesh
  Neighbourhoods n;
  n.size = 7;
  n.faces.resize(size_t(kFaces) * n.size);
  for (int32_t i = 0; i < kFaces; ++i)
    for (int q = 0; q < n.size; ++q) n.faces[size_t(i) * n.size + q] = q == 6 ? kNone : (i + q - 3 + kFaces) % kFaces;
  return n;
}

struct ToySampler {
  const Neighbourhoods& n;
  std::vector<int64_t> value = std::vector<int64_t>(kFaces, 1);
  int64_t scale = 1;
  int64_t evaluations = 0;
  int64_t evaluate(int32_t i) const {
    int64_t sum = 7 * i;
    for (int q = 0; q < n.size; ++q)
      if (n.of(i)[q] != kNone) sum += value[n.of(i)[q]] * (q + 1);
    return (sum * scale) % 1000003;
  }
  bool commit(int32_t i, int64_t v) {  // true: every speculation is stale
    value[i] = v;
    if (v % 61 != 0) return false;
    ++scale;
    return true;
  }
};

std::vector<int64_t> one_by_one(const Neighbourhoods& n, const std::vector<int32_t>& order) {
  ToySampler s{n};
  for (int32_t i : order) s.commit(i, s.evaluate(i));
  return s.value;
}

std::vector<int64_t> in_windows(const Neighbourhoods& n, const std::vector<int32_t>& order, int32_t window,
                                int64_t* evaluated_again) {
  ToySampler s{n};
  SpeculativeWindows windows(n, kFaces, window);
  std::vector<int64_t> slots(windows.size());
  *evaluated_again = 0;
  windows.run(
      order, 0,
      [&](int32_t first, int32_t end) {
        tbb::parallel_for(first, end, [&](int32_t t) { slots[t - first] = s.evaluate(order[t]); });
      },
      [&](int32_t t, int32_t slot, int32_t, bool unchanged) {
        int64_t v = slots[slot];
        if (!unchanged) v = s.evaluate(order[t]), ++*evaluated_again;
        return s.commit(order[t], v);
      });
  return s.value;
}

TEST(SpeculativeWindows, AnyWindowAndThreadCountGiveTheOneByOneResult) {
  const Neighbourhoods n = ring_neighbourhoods();
  Random random(3);
  const std::vector<int32_t> order = random.permutation(kFaces);
  const std::vector<int64_t> reference = one_by_one(n, order);
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    for (int32_t window : {1, 32, 100, 512}) {
      int64_t again = 0;
      EXPECT_EQ(in_windows(n, order, window, &again), reference) << "window " << window << ", threads " << threads;
      if (window > 1) EXPECT_GT(again, 0) << "window " << window;  // the validation ran
    }
  }
  EXPECT_EQ(SpeculativeWindows::window_for(1000), 32);
  EXPECT_EQ(SpeculativeWindows::window_for(1 << 20), 512);
}

TEST(SpeculativeWindows, AStaleSpeculationNotCaughtWouldShow) {
  // The check has teeth: committing every speculation as it was (no re-evaluation) differs.
  const Neighbourhoods n = ring_neighbourhoods();
  Random random(3);
  const std::vector<int32_t> order = random.permutation(kFaces);
  ToySampler s{n};
  SpeculativeWindows windows(n, kFaces, 64);
  std::vector<int64_t> slots(64);
  windows.run(
      order, 0, [&](int32_t first, int32_t end) { for (int32_t t = first; t < end; ++t) slots[t - first] = s.evaluate(order[t]); },
      [&](int32_t t, int32_t slot, int32_t, bool) { return s.commit(order[t], slots[slot]); });
  EXPECT_NE(s.value, one_by_one(n, order));
}

}  // namespace
}  // namespace surfsynth
