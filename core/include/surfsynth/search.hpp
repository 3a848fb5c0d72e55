#pragma once
// Exact accelerated search for the penalised argmin of the sampler (issue 6): filter and refine.
// Candidate vectors are projected on their principal directions (PCA, the thesis's "eigenvector
// transform"); LB^2 = |y_q - y_j|^2 + (r_q - r_j)^2, r the norm of the part outside the kept
// directions, bounds the squared distance from below, and the count penalty only scales it up.
// Candidates are grouped into leaves of a median-split tree over the first 8 coordinates; a leaf is
// skipped when the bound of its bounding box times its smallest penalty cannot beat the best score so
// far, a candidate when its 8-coordinate bound cannot, then its 32-coordinate bound, and only the rest
// get the exact distance. A small slack makes float rounding unable to drop the true winner, so the
// result is exactly the exhaustive scan's (score, candidate, rotation).
#include <array>
#include <cstdint>
#include <vector>

#include "surfsynth/sampler.hpp"

namespace surfsynth {

inline constexpr int kCoarseDims = 8;
inline constexpr int kFineDims = 32;

struct SearchLeaf {
  int32_t begin = 0, end = 0;  // positions in the leaf order
};

struct SearchIndex {
  int stride = 0;
  std::vector<double> mean;                    // stride
  std::vector<double> basis;                   // kFineDims x stride, orthonormal rows, by decreasing variance
  std::vector<int32_t> order;                  // leaf position -> candidate
  std::vector<int32_t> position;               // candidate -> leaf position
  std::vector<int32_t> leaf_of;                // leaf position -> leaf
  std::vector<SearchLeaf> leaves;
  // The leaves' boxes over the first 8 coordinates by coordinate, leaf_lo[k * #leaves + l] (k = 8:
  // the range of the coarse residual norm), so that all leaves are bounded in SIMD lanes.
  std::vector<float> leaf_lo, leaf_hi;
  std::array<std::vector<float>, kCoarseDims> coarse;  // coarse[k][position]
  std::vector<float> residual_coarse;          // per position: norm outside the first 8 directions
  std::vector<float> fine;                     // per position x kFineDims
  std::vector<float> residual_fine;            // per position: norm outside the first 32 directions
  double max_norm2 = 0;                        // largest |a - mean|^2, for the rounding slack
  // Penalties in leaf order (rounded down) and each leaf's smallest; kept current by update_factors.
  std::vector<float> factor;
  std::vector<float> leaf_factor;
};

// PCA of the candidate vectors, their projections and the leaves (the same for any thread count).
SearchIndex build_search_index(const CandidateSet& candidates);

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
};

// The same Choice as best_candidate(candidates, q, factor), faster. Queries with wildcards fall
// back to the exhaustive scan (the bounds do not hold for masked distances).
Choice fast_best_candidate(const CandidateSet& candidates, const SearchIndex& index, const Query& q,
                           const std::vector<double>& factor, SearchStats& stats);

}  // namespace surfsynth
