#include "surfsynth/mesh/mesh_extent.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "surfsynth/mesh/mesh_input.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {

MeshExtent mesh_extent(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces) {
  check_references(vertices, faces);
  Vec3 lo, hi;
  for (int c = 0; c < 3; ++c) {
    lo[c] = std::numeric_limits<double>::infinity();
    hi[c] = -lo[c];
  }
  MeshExtent extent;
  for (const Triangle& t : faces) {
    for (int32_t v : t)
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], vertices[v][c]);
        hi[c] = std::max(hi[c], vertices[v][c]);
      }
    const Vec3 u = sub(vertices[t[1]], vertices[t[0]]);
    const Vec3 w = sub(vertices[t[2]], vertices[t[0]]);
    extent.area += 0.5 * length(cross(u, w));
  }
  extent.diagonal = length(sub(hi, lo));
  return extent;
}

}  // namespace surfsynth
