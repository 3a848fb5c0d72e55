#include "surfsynth/synthesis/coherent/plane_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {

namespace {

// Lattice coordinates (a, b) of a plane point: p = a * (s, 0) + b * (s / 2, h).
struct LatticePoint {
  double a, b;
};

}  // namespace

PlaneField::PlaneField(const Level& lattice, const FaceValues& values) {
  SURFSYNTH_CHECK(lattice.face_count() > 0, "plane field: empty lattice level");
  SURFSYNTH_CHECK(values.size() == lattice.faces.size(), "plane field: one value per lattice face");
  // Face 0's first edge is a lattice edge (as LatticeLocator reads it).
  const Triangle& t0 = lattice.faces[0];
  const double s = length(sub(lattice.positions[t0[1]], lattice.positions[t0[0]]));
  const double h = s * std::sqrt(3.0) / 2;
  inv_s_ = 1 / s, inv_h_ = 1 / h;
  auto node = [&](int32_t v, int64_t& i, int64_t& j) {
    const Vec3& p = lattice.positions[v];
    j = int64_t(std::llround(p[1] * inv_h_));
    i = int64_t(std::llround(p[0] * inv_s_ - 0.5 * double(j)));
  };
  int64_t imin = INT64_MAX, imax = INT64_MIN, jmin = INT64_MAX, jmax = INT64_MIN;
  for (int32_t v = 0; v < lattice.vertex_count(); ++v) {
    int64_t i, j;
    node(v, i, j);
    imin = std::min(imin, i), imax = std::max(imax, i), jmin = std::min(jmin, j), jmax = std::max(jmax, j);
  }
  vi0_ = imin, j0_ = jmin, vcolumns_ = imax - imin + 1, vrows_ = jmax - jmin + 1;
  i0_ = imin, columns_ = vcolumns_, rows_ = vrows_;
  std::vector<int32_t> incident(size_t(vcolumns_ * vrows_), 0);
  vertices_.assign(incident.size(), Rgb{0, 0, 0});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  faces_.assign(size_t(rows_ * columns_ * 2), Rgb{nan, nan, nan});
  for (int32_t f = 0; f < lattice.face_count(); ++f) {
    int64_t i[3], j[3];
    for (int c = 0; c < 3; ++c) node(lattice.faces[f][c], i[c], j[c]);
    // Up faces (i, j), (i + 1, j), (i, j + 1) span one row from below; down faces from above.
    const int64_t lo_j = std::min({j[0], j[1], j[2]}), lo_i = std::min({i[0], i[1], i[2]});
    const int up = (j[0] == lo_j) + (j[1] == lo_j) + (j[2] == lo_j) == 2;
    const int64_t cell = ((lo_j - j0_) * columns_ + (lo_i - i0_)) * 2 + (up ? 0 : 1);
    faces_[size_t(cell)] = values[f];
    for (int c = 0; c < 3; ++c) {
      const size_t at = size_t((j[c] - j0_) * vcolumns_ + (i[c] - vi0_));
      for (int ch = 0; ch < 3; ++ch) vertices_[at][ch] += values[f][ch];
      ++incident[at];
    }
  }
  for (size_t v = 0; v < vertices_.size(); ++v)
    if (incident[v] > 0)
      for (int ch = 0; ch < 3; ++ch) vertices_[v][ch] /= float(incident[v]);
  x0_ = y0_ = INFINITY, x1_ = y1_ = -INFINITY;
  for (const Vec3& c : lattice.centroids)
    x0_ = std::min(x0_, c[0]), y0_ = std::min(y0_, c[1]), x1_ = std::max(x1_, c[0]), y1_ = std::max(y1_, c[1]);
}

bool PlaneField::read(double x, double y, Rgb& out, bool interpolate) const {
  const double b = y * inv_h_, a = x * inv_s_ - 0.5 * b;
  if (!(std::abs(a) < 1e15) || !(std::abs(b) < 1e15)) return false;  // NaN, infinite or far off: no cell
  const double fi = std::floor(a), fj = std::floor(b);
  const int64_t i = int64_t(fi), j = int64_t(fj);
  if (j < j0_ || j - j0_ >= rows_ - 1 || i < i0_ || i - i0_ >= columns_ - 1) return false;
  const double fa = a - fi, fb = b - fj;
  const int down = fa + fb >= 1;
  const Rgb& F = faces_[size_t(((j - j0_) * columns_ + (i - i0_)) * 2 + down)];
  if (std::isnan(F[0])) return false;
  if (!interpolate) {
    out = F;
    return true;
  }
  // Barycentric coordinates on the corners (up: (i, j), (i+1, j), (i, j+1); down: (i+1, j),
  // (i+1, j+1), (i, j+1)), then the sub-triangle (centroid, the two corners other than the nearest-
  // to-zero one): value = 3 l_low F + (l_p - l_low) V_p + (l_q - l_low) V_q.
  const double l[3] = {down ? 1 - fb : 1 - fa - fb, down ? fa + fb - 1 : fa, down ? 1 - fa : fb};
  const int64_t ci[3] = {i + down, i + 1, i}, cj[3] = {j, j + down, j + 1};
  const int low = l[0] <= l[1] && l[0] <= l[2] ? 0 : (l[1] <= l[2] ? 1 : 2);
  const int p = (low + 1) % 3, q = (low + 2) % 3;
  const float wf = float(3 * l[low]), wp = float(l[p] - l[low]), wq = float(l[q] - l[low]);
  const Rgb& Vp = vertex(ci[p], cj[p]);
  const Rgb& Vq = vertex(ci[q], cj[q]);
  for (int ch = 0; ch < 3; ++ch) out[ch] = wf * F[ch] + wp * Vp[ch] + wq * Vq[ch];
  return true;
}

Rgb PlaneField::at(double x, double y) const { return value(x, y, true); }

Rgb PlaneField::face_at(double x, double y) const { return value(x, y, false); }

Rgb PlaneField::value(double x, double y, bool interpolate) const {
  Rgb out;
  if (read(x, y, out, interpolate)) return out;
  // Off the lattice: the nearest point of the centroids' box, which lies on it.
  if (read(std::clamp(x, x0_, x1_), std::clamp(y, y0_, y1_), out, interpolate)) return out;
  return faces_[size_t(std::find_if(faces_.begin(), faces_.end(), [](const Rgb& v) { return !std::isnan(v[0]); }) -
                       faces_.begin())];
}

}  // namespace surfsynth
