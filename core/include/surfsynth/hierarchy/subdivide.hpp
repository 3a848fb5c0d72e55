#pragma once
// Modified butterfly subdivision (§4.3; Zorin, Schröder and Sweldens 1996; docs/design.md): one interpolating
// 1-to-4 step that turns a level of the hierarchy into the next finer one.
#include <cstdint>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

// Subdivides `parent` (a completed level: twins and boundary flags filled) and returns the child:
// - positions: the parent's vertices first, copied bit for bit, then one new vertex per edge;
// - faces: the children of parent face f = (v0, v1, v2) with edge points m0 on (v0, v1), m1 on
//   (v1, v2), m2 on (v2, v0) are 4f + {0: centre (m0, m1, m2), 1: (v0, m0, m2), 2: (v1, m1, m0),
//   3: (v2, m2, m1)}, all ccw like the parent;
// - parents, twins, centroids, areas, boundary flags; colours inherited (§4.4) when the parent has them.
// Fills parent.children with {centre, corner@v0, corner@v1, corner@v2}.
Level subdivide_butterfly(Level& parent);

// The butterfly point of the edge at local edge `e` of face `f` of a completed level:
// - interior edge, both endpoints regular (valence 6) or on the boundary: the 8-point stencil
//   1/2, 1/8, -1/16, with a missing wing vertex replaced by its parallelogram reflection;
// - one endpoint interior of valence K != 6: its K-stencil 3/4 v + sum_j s_j e_j (K = 3, 4 special
//   weights, K >= 5 the cosine formula); both such endpoints: the average of the two stencils;
// - boundary edge: the 4-point rule 9/16 (a0 + a1) - 1/16 (a0- + a1+).
// Creases (level.creases; Biermann, Levin and Zorin 2000, simplified as the boundary is here): a crease
// edge takes the 4-point rule over its line's neighbours, a0- = 2 a0 - a1 where the line ends at a
// corner (so a line between two corners stays straight where it was); the stencils of other edges
// stop at creases as at the boundary (wing vertices across one are reflected, and a vertex on a crease
// is never extraordinary). The child inherits the creases (both halves of each) and the corners.
Vec3 butterfly_point(const Level& level, int32_t f, int e);

}  // namespace surfsynth
