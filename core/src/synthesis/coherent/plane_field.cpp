#include "surfsynth/synthesis/coherent/plane_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {

PlaneField::PlaneField(const Level& lattice, const LatticeCells& cells, const FaceValues& values) : cells_(cells) {
  SURFSYNTH_CHECK(values.size() == lattice.faces.size() && cells.face_count() == lattice.face_count(),
                  "plane field: one value and one cell per lattice face");
  // Lattice vertices run one further than the cells in i and j.
  vcolumns_ = cells.columns() + 1;
  std::vector<int32_t> incident(size_t(vcolumns_ * (cells.rows() + 1)), 0);
  vertices_.assign(incident.size(), Rgb{0, 0, 0});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  faces_.assign(size_t(cells.slots()), Rgb{nan, nan, nan});
  for (int32_t f = 0; f < lattice.face_count(); ++f) {
    faces_[size_t(cells.slot_of(f))] = values[f];
    for (const auto& [i, j] : cells.of(f).corners()) {
      const size_t at = vertex_slot(i, j);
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
  LatticePoint p;
  if (!cells_.locate(x, y, p)) return false;
  const int64_t i = p.i, j = p.j;
  if (j < cells_.j0() || j - cells_.j0() >= cells_.rows() || i < cells_.i0() || i - cells_.i0() >= cells_.columns())
    return false;
  const int down = p.down;
  const Rgb& F = faces_[size_t(cells_.slot(i, j, down))];
  if (std::isnan(F[0])) return false;
  if (!interpolate) {
    out = F;
    return true;
  }
  // Barycentric coordinates on the corners (up: (i, j), (i+1, j), (i, j+1); down: (i+1, j),
  // (i+1, j+1), (i, j+1)), then the sub-triangle (centroid, the two corners other than the nearest-
  // to-zero one): value = 3 l_low F + (l_p - l_low) V_p + (l_q - l_low) V_q.
  const double fa = p.a, fb = p.b;
  const double l[3] = {down ? 1 - fb : 1 - fa - fb, down ? fa + fb - 1 : fa, down ? 1 - fa : fb};
  const int64_t ci[3] = {i + down, i + 1, i}, cj[3] = {j, j + down, j + 1};
  const int low = l[0] <= l[1] && l[0] <= l[2] ? 0 : (l[1] <= l[2] ? 1 : 2);
  const int p1 = (low + 1) % 3, q = (low + 2) % 3;
  const float wf = float(3 * l[low]), wp = float(l[p1] - l[low]), wq = float(l[q] - l[low]);
  const Rgb& Vp = vertices_[vertex_slot(ci[p1], cj[p1])];
  const Rgb& Vq = vertices_[vertex_slot(ci[q], cj[q])];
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
