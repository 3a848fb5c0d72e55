#pragma once
// The parity of non-contractible dual cycles (docs/design.md "Surface side: remeshing"): with every
// interior valence even, a surface of genus g (or with several boundary loops) can still have an odd
// dual cycle that winds around a handle, and then no face 2-colouring exists. A tree-cotree split of
// the edges (Eppstein 2003) gives one dual cycle per homology generator; each is odd or even. An odd
// generator is made even by splitting the edges of a closed walk in the apex graph (each split
// toggles its edge's two apexes, so a closed walk keeps every valence parity) whose path crosses it
// an odd number of times: one walk crosses every odd generator oddly and every even one evenly,
// found by a shortest-path search over (vertex, crossing parities) that avoids raising valences past 8,
// first near the primal loops that cross the odd generators once, then anywhere.
#include <cstdint>
#include <vector>

#include "surfsynth/mesh/surface_mesh.hpp"

namespace surfsynth {

struct OddCycleStrip {
  int64_t generators = 0;  // homology generators of the dual graph (2 genus + loops - 1 per component)
  int64_t odd = 0;         // of them, odd ones (0: the faces are 2-colourable, given even valences)
  // Interior edges to split, in order, so that every odd generator becomes even; empty when none
  // is odd or no walk was found (more than 64 generators, or none near the generator's loop).
  std::vector<OpenMesh::EdgeHandle> edges;
};

// Requires every interior valence and every boundary loop's valence sum to be even (parity_repair.hpp);
// skips deleted elements.
OddCycleStrip odd_cycle_strip(const SurfaceMesh& mesh);

}  // namespace surfsynth
