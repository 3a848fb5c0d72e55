#pragma once
// The geometric tests of the surface operators (isotropic remeshing, parity repair, angle repair),
// written once with their thresholds named: triangle normals and corner angles on the OpenMesh point
// type, the normals a flip would make, fold tests by a minimum cosine, and mean edge lengths.
// vec3.hpp has the triangle measures on Vec3.
#include <algorithm>
#include <cmath>

#include "surfsynth/mesh/surface_mesh.hpp"
#include "surfsynth/base/vec3.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {

using Point = SurfaceMesh::Point;

inline Vec3 to_vec(const Point& p) { return {p[0], p[1], p[2]}; }
inline Point to_point(const Vec3& p) { return Point(p[0], p[1], p[2]); }

// Smallest cosine between a face's normal before and after an operation (or between the two faces a
// flip makes) that counts as not folding it. The operators differ in how much they may bend:
// The isotropic stage can skip any one split, collapse, flip or move, so it refuses turns over 60 degrees.
constexpr double kRemeshMinCos = 0.5;
// The parity repair must place its splits, collapses and flips near an odd vertex: up to 72.5 degrees.
constexpr double kRepairMinCos = 0.3;
// The angle repairs rank their moves by the angles they make; this only rules out near-flips (78.5 degrees).
constexpr double kAngleRepairMinCos = 0.2;
// A move that leaves a face less than this of its area flattens it (whatever its normal then says).
constexpr double kFlattenedAreaRatio = 1e-12;
// Two faces at a vertex whose normals are more than 120 degrees apart make it a rim (a sheet's edge).
constexpr double kRimMaxCos = -0.5;

// (b - a) x (c - a): the normal of triangle (a, b, c), of length twice its area.
inline Point triangle_normal(const Point& a, const Point& b, const Point& c) { return OpenMesh::cross(b - a, c - a); }
// The angle between u and w in radians (atan2, so exact near 0 and pi).
inline double angle_between(const Point& u, const Point& w) {
  return pmath::atan2(OpenMesh::cross(u, w).norm(), OpenMesh::dot(u, w));
}
// The smallest corner angle of triangle (a, b, c), radians.
inline double smallest_corner_angle(const Point& a, const Point& b, const Point& c) {
  const Point* q[3] = {&a, &b, &c};
  double worst = M_PI;
  for (int i = 0; i < 3; ++i) worst = std::min(worst, angle_between(*q[(i + 1) % 3] - *q[i], *q[(i + 2) % 3] - *q[i]));
  return worst;
}

// Is the angle between a and b (of lengths la, lb) below acos(min_cos)? Compared without a division.
inline bool cos_above(const Point& a, double la, const Point& b, double lb, double min_cos) {
  return OpenMesh::dot(a, b) > min_cos * la * lb;
}
// Is it above acos(min_cos)?
inline bool cos_below(const Point& a, double la, const Point& b, double lb, double min_cos) {
  return OpenMesh::dot(a, b) < min_cos * la * lb;
}

// The normals a flip of interior edge e = (a, b) with apexes c, d would make: faces (a, d, c) and
// (d, b, c), the sum `old` of the pair it replaces, and their lengths.
struct FlipNormals {
  Point n1, n2, old;
  double l1 = 0, l2 = 0, lo = 0;
};
FlipNormals flip_normals(const SurfaceMesh& mesh, OpenMesh::EdgeHandle e);

// Mean length of the mesh's edges (0 without edges), and of its boundary edges only.
double mean_edge_length(const SurfaceMesh& mesh);
double mean_boundary_edge_length(const SurfaceMesh& mesh);

}  // namespace surfsynth
