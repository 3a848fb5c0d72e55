#include "surfsynth/bake/texel_axes.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {

Vec3 uv_u_direction(const Vec3& p0, const Vec3& p1, const Vec3& p2, const std::array<float, 2>& uv0,
                    const std::array<float, 2>& uv1, const std::array<float, 2>& uv2) {
  const Vec3 e1 = sub(p1, p0), e2 = sub(p2, p0);
  const double du1 = double(uv1[0]) - uv0[0], dv1 = double(uv1[1]) - uv0[1];
  const double du2 = double(uv2[0]) - uv0[0], dv2 = double(uv2[1]) - uv0[1];
  const double det = du1 * dv2 - du2 * dv1;
  if (!(std::abs(det) > 0) || !std::isfinite(det)) return {0, 0, 0};
  return scaled(sub(scaled(e1, dv2), scaled(e2, dv1)), 1.0 / det);
}

std::vector<Vec3> texel_axes(const Level& level, const std::vector<Vec3>& target_positions,
                             const std::vector<Triangle>& target_faces,
                             const std::vector<std::array<std::array<float, 2>, 3>>& target_uvs) {
  if (target_faces.empty()) throw InputError("the UV target has no faces");
  if (target_uvs.size() != target_faces.size())
    throw InputError("the UV target needs one (3, 2) UV entry per face: " + std::to_string(target_uvs.size()) +
                     " for " + std::to_string(target_faces.size()) + " faces");
  const int64_t nv = int64_t(target_positions.size());
  for (size_t f = 0; f < target_faces.size(); ++f)
    for (int32_t v : target_faces[f])
      if (v < 0 || v >= nv)
        throw InputError("UV target face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                         ", outside 0.." + std::to_string(nv - 1));
  for (const Vec3& p : target_positions)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InputError("the UV target's vertices contain NaN or infinite coordinates");
  std::vector<Vec3> face_axes(target_faces.size());
  for (size_t f = 0; f < target_faces.size(); ++f) {
    const Triangle& t = target_faces[f];
    const auto& uv = target_uvs[f];
    face_axes[f] = normalised(uv_u_direction(target_positions[t[0]], target_positions[t[1]], target_positions[t[2]],
                                             uv[0], uv[1], uv[2]));
  }
  const ClosestPointTree tree(target_positions, target_faces);
  std::vector<Vec3> out(level.faces.size());
  tbb::parallel_for(int32_t(0), level.face_count(),
                    [&](int32_t f) { out[f] = face_axes[tree.closest(level.centroids[f]).primitive]; });
  return out;
}

std::vector<Vec3> inherited_texel_axes(const Level& child, const std::vector<Vec3>& parent_axes) {
  std::vector<Vec3> out(child.faces.size(), Vec3{0, 0, 0});
  for (int32_t f = 0; f < child.face_count(); ++f)
    if (child.parents[f] != kNone) out[f] = parent_axes[child.parents[f]];
  return out;
}

}  // namespace surfsynth
