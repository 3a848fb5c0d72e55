#pragma once
// k-coherence sets (Tong et al. 2002) over the analysis candidates of one level: for every candidate,
// the k other candidates (with a relative rotation) whose neighbourhoods are most like its own. They
// only propose candidates to the coherent sampler, so the build is approximate: neighbourhoods are
// projected on their first principal directions and searched in a k-d tree visiting a few leaves,
// then the best few are re-ranked by the full distance. Cost O(M log M), the same for any thread
// count, so that the sets (and results) never depend on it.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"

namespace surfsynth {

// The eligible analysis faces of one lattice level, shared by both grids: candidate m is face
// faces[m % per_grid()] of grid m / per_grid().
struct EligibleFaces {
  std::vector<int32_t> faces;     // eligible lattice faces, ascending
  std::vector<int32_t> index_of;  // #F of the level: position in `faces`, kNone when not eligible

  int32_t per_grid() const { return static_cast<int32_t>(faces.size()); }
  int32_t count() const { return 2 * per_grid(); }
  // Candidate of (grid, face), kNone when the face is not eligible.
  int32_t candidate(int grid, int32_t face) const {
    const int32_t i = index_of[face];
    return i == kNone ? kNone : grid * per_grid() + i;
  }
};
EligibleFaces eligible_candidates(const Level& lattice, const Neighbourhoods& n);

// Candidate m's neighbourhood values rotated by rho (blocks rho, rho + 1, rho + 2), 9p floats (3 per
// face), in the layout of Query::rotated.
void gather_rotated(const Neighbourhoods& n, int32_t face, const FaceValues& values, int rho, float* out);

// Squared distance of x (9p values in that layout; `weight` 1 per entry kept, 0 per wildcard, or
// nullptr for all kept) to analysis face `face`'s neighbourhood, read in place from `values`. Stops
// early, returning a value above `limit`, once the sum exceeds it (a candidate that cannot win is not
// finished).
float distance_in_place(const float* x, const float* weight, const Neighbourhoods& n, int32_t face,
                        const FaceValues& values, float limit = std::numeric_limits<float>::infinity());

struct CoherenceSetOptions {
  int k = 4;              // members per candidate
  int projected_dims = 8; // principal directions the tree searches
  int leaves = 4;         // k-d tree leaves visited per query and rotation
};

// member(m)[r] is a candidate like m: candidate m rotated by rotation(m)[r] matches the member
// unrotated, so a pick that copies m with rotation rho may copy the member with (rho + rotation) % 3.
// The principal directions and the tree are built up front; each candidate's set is found the first
// time it is asked for (a small mesh on a large sample asks for few of them) and kept. Safe to call
// from several threads; a set is a function of its candidate only, so results never depend on them.
class CoherenceSets {
 public:
  CoherenceSets(const Neighbourhoods& n, const EligibleFaces& eligible, const std::array<const FaceValues*, 2>& gaussian,
                const CoherenceSetOptions& options);
  ~CoherenceSets();
  CoherenceSets(const CoherenceSets&) = delete;
  CoherenceSets& operator=(const CoherenceSets&) = delete;

  int k() const { return k_; }
  // Candidate m's set: k members (kNone where fewer were found) and their rotations. `scratch` holds
  // the answer when another thread is finding the same set at the same time.
  struct Set {
    const int32_t* members;
    const int8_t* rotations;
  };
  struct Scratch {
    std::vector<int32_t> members;
    std::vector<int8_t> rotations;
  };
  Set of(int32_t m, Scratch& scratch) const;
  int64_t found() const;  // sets found so far

 private:
  struct Index;
  void find(int32_t m, int32_t* members, int8_t* rotations) const;

  int k_ = 0;
  std::unique_ptr<Index> index_;
};

}  // namespace surfsynth
