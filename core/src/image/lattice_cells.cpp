#include "surfsynth/image/lattice_cells.hpp"

#include <algorithm>
#include <climits>
#include <cmath>

#include "surfsynth/base/errors.hpp"

namespace surfsynth {

LatticeCells::LatticeCells(std::vector<LatticeCell> cells, double edge)
    : cells_(std::move(cells)), edge_(edge), inv_edge_(1 / edge), inv_row_height_(1 / (edge * std::sqrt(3.0) / 2)) {
  SURFSYNTH_CHECK(!cells_.empty() && edge > 0, "lattice cells: an empty level");
  int64_t ilo = INT64_MAX, ihi = INT64_MIN, jlo = INT64_MAX, jhi = INT64_MIN;
  for (const LatticeCell& c : cells_)
    ilo = std::min(ilo, c.i), ihi = std::max(ihi, c.i), jlo = std::min(jlo, c.j), jhi = std::max(jhi, c.j);
  i0_ = ilo, j0_ = jlo, columns_ = ihi - ilo + 1, rows_ = jhi - jlo + 1;
  face_in_slot_.assign(size_t(slots()), kNone);
  for (int32_t f = 0; f < face_count(); ++f) {
    int32_t& in = face_in_slot_[size_t(slot_of(f))];
    SURFSYNTH_CHECK(in == kNone, "lattice cells: two faces in one cell");
    in = f;
  }
}

bool LatticeCells::locate(double x, double y, LatticePoint& p) const {
  const double b = y * inv_row_height_, a = x * inv_edge_ - 0.5 * b;
  if (!(std::abs(a) < 1e15) || !(std::abs(b) < 1e15)) return false;  // NaN, infinite or far off: no cell
  const double fi = std::floor(a), fj = std::floor(b);
  p.i = int64_t(fi), p.j = int64_t(fj);
  p.a = a - fi, p.b = b - fj;
  p.down = p.a + p.b >= 1;
  return true;
}

int32_t LatticeCells::face_at(double x, double y) const {
  LatticePoint p;
  if (!locate(x, y, p) || p.j < j0_ || p.j - j0_ >= rows_ || p.i < i0_ || p.i - i0_ >= columns_) return kNone;
  return face_in_slot_[size_t(slot(p.i, p.j, p.down))];
}

}  // namespace surfsynth
