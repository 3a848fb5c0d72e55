#pragma once
// Valence-parity repair (§4.2; docs/design.md "Surface side: remeshing" and "Remeshing calibration"): makes
// every interior valence even and every boundary loop's valence sum even, so that a genus-0 mesh (with or
// without boundary) becomes face 2-colourable. Odd "nodes" (odd interior vertices; boundary loops with an odd
// valence sum, a loop being one node) are paired by shortest paths in the apex graph, and each pair is joined
// by edge moves along such a path. Each move toggles the parity of the two apexes of one edge: splitting or
// collapsing that edge, or a pair of flips next to it; the cheapest in valence energy is taken. On a
// surface with handles, odd non-contractible dual cycles are then made even by closed strips of splits
// (dual_cycles.hpp), so that any surface becomes 2-colourable.
#include <cstdint>

#include "surfsynth/remesh/isotropic_remesh.hpp"

namespace surfsynth {

struct ParityRepairReport {
  int64_t odd_nodes_before = 0;  // odd interior vertices plus odd boundary loops
  int64_t pairs = 0;             // pairs joined
  int64_t splits = 0;            // edges split (each adds a valence-4 vertex and two faces)
  int64_t collapses = 0;         // edges collapsed (each removes a vertex and two faces)
  int64_t unsplits = 0;          // valence-4 vertices removed (the inverse of a split)
  int64_t double_flips = 0;      // pairs of flips (toggle an apex pair, move valence by -2/+2 elsewhere)
  int64_t odd_nodes_after = 0;   // 0 on success
  int64_t odd_cycles_before = 0; // odd non-contractible dual cycles once the valences were even
  int64_t odd_cycles_after = 0;  // 0 on success (with odd_nodes_after 0: the faces are 2-colourable)
  int64_t cycle_splits = 0;      // splits of the closed strips that made them even (in `splits` too)

  // A later repair of the same mesh: its moves are added, its outcome replaces this one's.
  void then(const ParityRepairReport& later) {
    pairs += later.pairs, splits += later.splits, collapses += later.collapses, unsplits += later.unsplits;
    double_flips += later.double_flips, cycle_splits += later.cycle_splits;
    odd_nodes_after = later.odd_nodes_after, odd_cycles_after = later.odd_cycles_after;
  }
};

// Repairs `mesh` in place (it must contain no deleted elements). New vertices are projected onto the
// reference. Ties between equally short paths are broken by `seed`. Never loops forever: the number of
// splits is bounded by a multiple of the number of odd nodes.
ParityRepairReport repair_parity(SurfaceMesh& mesh, const ReferenceSurface& reference, uint64_t seed);

// Odd interior vertices plus boundary loops whose valence sum is odd.
int64_t count_odd_nodes(const SurfaceMesh& mesh);

}  // namespace surfsynth
