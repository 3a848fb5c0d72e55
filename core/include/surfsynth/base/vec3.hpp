#pragma once
// The few vector operations the core needs on Vec3 (std::array<double, 3>), written once, and the
// triangle measures built from them (mesh_predicates.hpp has the same on the OpenMesh point type).
#include <cmath>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 scaled(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
// a + s * d
inline Vec3 axpy(const Vec3& a, double s, const Vec3& d) { return {a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double length(const Vec3& a) { return std::sqrt(dot(a, a)); }
// a / |a|, or `fallback` when a has no length.
inline Vec3 normalised(const Vec3& a, const Vec3& fallback = {0, 0, 0}) {
  const double l = length(a);
  return l > 0 ? scaled(a, 1.0 / l) : fallback;
}

// (b - a) x (c - a): the normal of triangle (a, b, c), of length twice its area.
inline Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return cross(sub(b, a), sub(c, a)); }
inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * length(triangle_normal(a, b, c));
}
// The angle between u and w in radians (atan2, so exact near 0 and pi).
inline double angle_between(const Vec3& u, const Vec3& w) { return pmath::atan2(length(cross(u, w)), dot(u, w)); }

}  // namespace surfsynth
