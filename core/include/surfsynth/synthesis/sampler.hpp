#pragma once
// The penalised non-parametric sampling of one level (§3.2, §5.1, Algorithm 2).
// For synthesis face i, the analysis face j (over both grids, eligible only) and rotation rho that
// minimise distance(i, j) * base^(c(j) - cmin), distance the Euclidean norm over the ordered
// neighbourhood with wildcards dropped, c(j) the times j was chosen at this level. Ties break by
// (score, candidate, rotation), so no thread count or scan order changes a result.
#include <array>
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"

namespace surfsynth {

// The analysis candidates of one level, both grids together.
struct CandidateSet {
  int size = 0;                          // neighbourhood faces, 3p (12 or 36)
  int stride = 0;                        // floats per candidate vector: 9p padded to a multiple of 8
  std::vector<float> vectors;            // #M x stride: neighbourhood RGB values, blocks a, b, c
  std::vector<int32_t> ids;              // #M: grid * F_k + analysis face
  std::vector<Rgb> values;               // #M: G_A(k) of the candidate
  std::vector<std::array<Rgb, 4>> children;  // #M: L_A(k+1) of its children {centre, @v0, @v1, @v2};
                                             // empty at the finest level

  int32_t count() const { return static_cast<int32_t>(ids.size()); }
};

// Gathers the candidates of lattice level k (shared by both grids). gaussian[g] and laplacian_next[g]
// are grid g's G(k) and L(k+1) (nullptr at the finest level). Only eligible faces are candidates,
// unless include_ineligible (tests: then candidate j of grid 0 is face j).
CandidateSet gather_candidates(int k, const Level& level, const std::array<const FaceValues*, 2>& gaussian,
                               const std::array<const FaceValues*, 2>& laplacian_next,
                               bool include_ineligible = false);

// One synthesis neighbourhood, rotated three ways, ready to be compared with candidate vectors.
struct Query {
  int stride = 0;
  bool complete = true;                  // no wildcard
  std::array<std::vector<float>, 3> rotated;  // per rotation rho: blocks (rho, rho+1, rho+2)
  std::array<std::vector<float>, 3> weight;   // 1 where the entry exists, 0 for wildcards / padding
};

// Fills q from the current values of face i's neighbourhood.
void gather_query(const Neighbourhoods& n, int32_t face, const FaceValues& values, int stride, Query& q);

struct Choice {
  double score = 0;      // penalised squared distance
  int32_t candidate = -1;
  int rotation = 0;
  bool operator<(const Choice& o) const {
    if (score != o.score) return score < o.score;
    if (candidate != o.candidate) return candidate < o.candidate;
    return rotation < o.rotation;
  }
};

// Squared distances of q to candidate vector a for the three rotations.
void distances(const Query& q, const float* a, float out[3]);

// The exact penalised argmin over all candidates, scanned in parallel (TBB). factor[m] is the squared
// penalty of candidate m (base^(2 (c - cmin)), 1 for greedy sampling).
Choice best_candidate(const CandidateSet& candidates, const Query& q, const std::vector<double>& factor);

// Copies the candidate's Laplacian children into face i's children of L_S(k+1), matched through the
// rotation (§5.1; docs/design.md "Sampling"): centre to centre, synthesis sector s's corner from analysis
// sector s - rho.
void copy_children(const Level& level, int32_t face, const CandidateSet& candidates, const Choice& c,
                   FaceValues& laplacian_next);

// The same from the analysis face's children's details `theirs` {centre, @v0, @v1, @v2} copied with
// `rotation`: the corner at my vertex v takes the corner at its vertex v + rotation.
void copy_children(const Level& level, int32_t face, const std::array<Rgb, 4>& theirs, int rotation,
                   FaceValues& laplacian_next);

}  // namespace surfsynth
