#include "surfsynth/hierarchy/surface_hierarchy.hpp"

#include <cmath>
#include <unordered_set>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/hierarchy/subdivide.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {
namespace {

void check_level_count(int levels) {
  if (levels < 1 || levels > limits::kMaxLevels)
    throw InputError("levels must be in 1.." + std::to_string(limits::kMaxLevels) + ", got " + std::to_string(levels));
}

void check_levels(int levels, int64_t base_faces) {
  check_level_count(levels);
  if (base_faces < limits::kMinBaseFaces)
    throw InputError("base_faces must be at least " + std::to_string(limits::kMinBaseFaces) + ", got " +
                     std::to_string(base_faces));
  const double finest = double(base_faces) * std::ldexp(1.0, 2 * (levels - 1));
  if (finest > double(limits::kMaxFinestFaces))
    throw InputError("base_faces * 4^(levels-1) = " + std::to_string(int64_t(finest)) +
                     " faces at the finest level is more than the limit " + std::to_string(limits::kMaxFinestFaces) +
                     ": lower levels or base_faces");
}

}  // namespace

Hierarchy subdivide_hierarchy(const RemeshResult& base, int levels) {
  check_level_count(levels);
  Hierarchy h;
  h.levels.reserve(levels);
  Level level0;
  level0.positions = base.positions;
  level0.faces = base.faces;
  complete_level(level0);
  level0.parents.assign(level0.faces.size(), kNone);
  if (!base.features.empty()) {
    std::unordered_set<uint64_t> lines;
    for (const Edge& e : base.features.edges) lines.insert(edge_key(e[0], e[1]));
    level0.creases.assign(level0.faces.size(), {0, 0, 0});
    for (size_t f = 0; f < level0.faces.size(); ++f)
      for (int e = 0; e < 3; ++e) {
        const int32_t a = level0.faces[f][e], b = level0.faces[f][(e + 1) % 3];
        level0.creases[f][e] = lines.count(edge_key(a, b)) > 0;
      }
    level0.corner_vertices.assign(level0.positions.size(), 0);
    for (int32_t c : base.features.corners) level0.corner_vertices[c] = 1;
  }
  if (!base.parity.empty()) {
    SURFSYNTH_CHECK(base.parity.size() == base.faces.size(), "parity does not match the faces");
    level0.parity = base.parity;
  }
  h.levels.push_back(std::move(level0));
  for (int k = 1; k < levels; ++k) {
    Level child = subdivide_butterfly(h.levels.back());
    h.levels.push_back(std::move(child));
  }
  return h;
}

SurfaceHierarchy build_surface_hierarchy(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                                         int levels, int64_t base_faces, uint64_t seed,
                                         TwoColourable two_colourable, bool repair) {
  RemeshOptions options;
  options.target_faces = base_faces;
  options.seed = seed;
  options.two_colourable = two_colourable;
  options.repair = repair;
  return build_surface_hierarchy(vertices, faces, levels, options);
}

SurfaceHierarchy build_surface_hierarchy(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                                         int levels, const RemeshOptions& options) {
  check_levels(levels, options.target_faces);
  SurfaceHierarchy out;
  out.remesh = remesh(vertices, faces, options);
  out.hierarchy = subdivide_hierarchy(out.remesh, levels);
  return out;
}

}  // namespace surfsynth
