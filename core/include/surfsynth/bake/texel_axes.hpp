#pragma once
// The bake target's texel grid on the synthesis surface: at each surface face, the direction in which
// the target's UV u grows (dP/du). Copies turned so that it runs along a sample pixel axis are baked
// as whole sample pixels at about one pixel per texel (copy_frames.hpp: texel-aligned copies); copies
// at any other angle must be resampled, which softens them.
#include <array>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

// dP/du of the triangle (p0, p1, p2) with corner UVs uv0..uv2; zero for a triangle without UV area.
Vec3 uv_u_direction(const Vec3& p0, const Vec3& p1, const Vec3& p2, const std::array<float, 2>& uv0,
                    const std::array<float, 2>& uv1, const std::array<float, 2>& uv2);

// For every face of `level`, dP/du of the target face closest to its centroid (the target in the same
// space as the surface; corner UVs per target face), normalised; zero where the target face has no UV
// area. Throws InputError on a malformed target.
std::vector<Vec3> texel_axes(const Level& level, const std::vector<Vec3>& target_positions,
                             const std::vector<Triangle>& target_faces,
                             const std::vector<std::array<std::array<float, 2>, 3>>& target_uvs);

// The axes of `child` (a level whose faces have parents in the level of `parent_axes`): each face
// takes its parent's, so that a copy inherited from the parent stays aligned.
std::vector<Vec3> inherited_texel_axes(const Level& child, const std::vector<Vec3>& parent_axes);

}  // namespace surfsynth
