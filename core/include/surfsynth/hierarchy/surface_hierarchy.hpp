#pragma once
// The synthesis side's hierarchy (docs/design.md "Surface side"): validate the caller's mesh, remesh it
// into the base G0 (§4.2), then subdivide K-1 times with the modified butterfly (§4.3), keeping
// parents, children and inherited colours.
#include <cstdint>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/remesh/remesh.hpp"

namespace surfsynth {

struct SurfaceHierarchy {
  Hierarchy hierarchy;  // levels[0] = the remeshed base, levels[K-1] the finest
  RemeshResult remesh;  // the base mesh with its stats and notes
};

// vertices #V x 3, faces #F x 3; levels K in 1..limits::kMaxLevels; base_faces >= 4 (faces of G0; the finest level
// has about base_faces * 4^(K-1) faces, at most 2^27); two_colourable "auto" | "off".
// Throws InputError on bad input or parameters. Satisfies check_hierarchy with no violations.
SurfaceHierarchy build_surface_hierarchy(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                                         int levels, int64_t base_faces, uint64_t seed,
                                         TwoColourable two_colourable = TwoColourable::Auto, bool repair = true);

// The same with every remeshing option (options.target_faces is the base's face count).
SurfaceHierarchy build_surface_hierarchy(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                                         int levels, const RemeshOptions& options);

// The same from an already remeshed base (positions, faces and colours of `base`).
Hierarchy subdivide_hierarchy(const RemeshResult& base, int levels);

}  // namespace surfsynth
