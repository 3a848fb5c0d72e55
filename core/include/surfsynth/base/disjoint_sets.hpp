#pragma once
// Disjoint sets (union-find) with path halving; the root of a set is its smallest member, so a scan
// in index order meets every set's root first.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace surfsynth {

struct DisjointSets {
  std::vector<int32_t> parent;
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t find(int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int32_t a, int32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace surfsynth
