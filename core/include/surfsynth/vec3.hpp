#pragma once
// The few vector operations the core needs on Vec3 (std::array<double, 3>), written once.
#include <cmath>

#include "surfsynth/hierarchy.hpp"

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

}  // namespace surfsynth
