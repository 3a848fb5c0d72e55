#pragma once
// Exact accelerated search for the penalised argmin of the sampler: filter and refine (docs/design.md
// "Exact fast search").
// Every candidate enters the index three times, once per block rotation, so that a query is compared
// unrotated and each (candidate, rotation) point is pruned on its own. Points are projected on their
// principal directions (PCA, the thesis's "eigenvector transform");
// LB^2 = |y_q - y_j|^2 + (r_q - r_j)^2, r the norm of the part outside the kept directions, bounds the
// squared distance from below, and the count penalty only scales it up. Points are grouped into leaves
// of 32 by median splits over the first 8 coordinates; a leaf is skipped when the bound of its box times
// its smallest penalty cannot beat the threshold, a point when its 16-coordinate bound cannot, then its
// 32-coordinate bound, and only the rest get the exact distance. A small slack makes float rounding
// unable to drop the true winner, so the result is exactly the exhaustive scan's (score, candidate,
// rotation).
#include <array>
#include <cstdint>
#include <vector>

#include "surfsynth/synthesis/sampler.hpp"

namespace surfsynth {

inline constexpr int kBoxDims = 8;       // leaf boxes and splits: the first 8 coordinates
inline constexpr int kCoarseDims = 16;   // first bound per point
inline constexpr int kFineDims = 32;     // second bound per point
inline constexpr int kLeafSize = 32;     // points per leaf; the last leaf is padded
inline constexpr int kBoxRows = kBoxDims + 1;        // the box coordinates and the norm outside them
inline constexpr int kCoarseRows = kCoarseDims + 1;  // the coarse coordinates and the norm outside them
inline constexpr int kMaxTop = 4;      // longest ranked list a search can return

// A node of the median-split tree: inner nodes split on `axis` at `value` (children 2n, 2n + 1); leaf
// nodes (axis -1) name their leaf.
struct SplitNode {
  int8_t axis = -1;
  float value = 0;
  int32_t leaf = -1;
};

struct SearchIndex {
  int stride = 0;
  // Points per candidate: 3 (one per rotation, the sampler's) or 1 (unrotated; each query is then
  // searched in its three rotations, for a few queries over a large sample: a third of the build).
  int rotations = 3;
  // Empty for complete queries; else the entries (per float, rotation-0 layout) the index keeps: it
  // serves queries with wildcards that have all of them, whose masked distances it bounds from below.
  std::vector<uint8_t> present;
  int32_t leaf_count = 0;
  std::vector<double> mean;                 // stride
  std::vector<double> basis;                // kFineDims x stride, orthonormal rows, by decreasing variance
  // Slots: point s = (candidate point_candidate[s], rotation point_rotation[s]) in leaf order; leaf l is
  // slots [32 l, 32 l + 32). Padding slots have candidate -1 and an infinite residual.
  std::vector<int32_t> point_candidate;
  std::vector<int8_t> point_rotation;
  std::vector<std::array<int32_t, 3>> slot_of;  // candidate -> slot of each rotation
  std::vector<float> coarse;                // per leaf, kCoarseRows rows of kLeafSize lanes (last: residual)
  std::vector<float> fine;                  // per slot, kFineDims coordinates
  std::vector<float> residual_fine;         // per slot: norm outside the first 32 directions
  std::vector<float> leaf_lo, leaf_hi;      // leaf boxes by row (kBoxRows): leaf_lo[k * leaf_count + l]
  std::vector<SplitNode> splits;            // root at 1
  double max_norm2 = 0;                     // largest |a - mean|^2, for the rounding slack
  // Penalties per slot (rounded down) and each leaf's smallest; kept current by update_factors.
  std::vector<float> factor;
  std::vector<float> leaf_factor;
};

// PCA of the rotated candidate vectors, their projections and the leaves (the same for any thread count).
// With `present`, the index keeps only those entries and serves the wildcard queries that have them.
SearchIndex build_search_index(const CandidateSet& candidates, const std::vector<uint8_t>& present = {},
                               int rotations = 3);

// Whether the bounds of `index` hold for q: q is complete and the index is not masked, or q has every
// entry the masked index keeps.
bool serves(const SearchIndex& index, const Query& q);

// Refreshes the penalties after candidate `changed` was picked, or all of them when changed < 0.
// factor_lower[m] <= the exact factor of candidate m.
void update_factors(SearchIndex& index, const std::vector<float>& factor_lower, int32_t changed);

// Per-query statistics.
struct SearchStats {
  int64_t queries = 0;
  int64_t leaves_visited = 0;
  int64_t coarse_evaluations = 0;
  int64_t fine_evaluations = 0;
  int64_t exact_evaluations = 0;
  void add(const SearchStats& o);
};

// The best few distinct candidates in the order of Choice, each with its best rotation and the raw
// squared distance behind its score, so that a caller can rescore them under changed penalties.
struct Ranked {
  Choice choice;
  float distance = 0;
};
struct RankedList {
  int size = 0;
  std::array<Ranked, kMaxTop> entries;
};

// The `top` (1..kMaxTop) best distinct candidates for q, exactly as an exhaustive scan would rank them:
// every candidate missing from the list scores no better than the last entry. Queries the index does not
// serve fall back to the exhaustive scan and get a list of one.
RankedList fast_top_candidates(const CandidateSet& candidates, const SearchIndex& index, const Query& q,
                               const std::vector<double>& factor, int top, SearchStats& stats);

// fast_top_candidates for several queries at once, out[b] for queries[b]; each leaf's data is read once
// for all of them (a window's queries share one pass over the candidates). Queries the index does not
// serve get an empty list. With an index of unrotated candidates, each query's three rotations are
// searched in one batch and merged.
void fast_top_candidates_batch(const CandidateSet& candidates, const SearchIndex& index,
                               const Query* const* queries, int count, const std::vector<double>& factor, int top,
                               RankedList* out, SearchStats& stats);

// The same Choice as best_candidate(candidates, q, factor), faster.
Choice fast_best_candidate(const CandidateSet& candidates, const SearchIndex& index, const Query& q,
                           const std::vector<double>& factor, SearchStats& stats);

}  // namespace surfsynth
