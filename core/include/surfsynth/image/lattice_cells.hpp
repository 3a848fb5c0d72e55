#pragma once
// Which lattice triangle each face of an analysis level is, kept as build_lattice_hierarchy makes the
// faces, and the way back: the face in a cell, and the cell under any point of the sample plane. A cell
// (i, j) holds an up face, corners V(i, j), V(i+1, j), V(i, j+1), and a down face, corners V(i+1, j),
// V(i+1, j+1), V(i, j+1); vertex V(i, j) lies at ((i + j / 2) edge, j row_height). The copy frames
// snap copies to faces with it and the plane field lays its values out by it: one rule for both.
#include <array>
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

struct LatticeCell {
  int64_t i = 0, j = 0;
  int down = 0;  // 0: the cell's up face, 1: its down face
  std::array<std::array<int64_t, 2>, 3> corners() const {
    if (down == 0) return {{{i, j}, {i + 1, j}, {i, j + 1}}};
    return {{{i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
  }
};

// A plane point in lattice coordinates: its cell, and where in it (a + b < 1 in the up face).
struct LatticePoint {
  int64_t i = 0, j = 0;
  int down = 0;
  double a = 0, b = 0;  // the point's offsets along V(i+1, j) - V(i, j) and V(i, j+1) - V(i, j)
};

class LatticeCells {
 public:
  LatticeCells() = default;
  // cells[f]: face f's cell; `edge`: the level's edge length (its row height is edge * sqrt(3) / 2).
  LatticeCells(std::vector<LatticeCell> cells, double edge);

  double edge() const { return edge_; }
  int32_t face_count() const { return int32_t(cells_.size()); }
  const LatticeCell& of(int32_t face) const { return cells_[face]; }
  // Cells i0 <= i < i0 + columns, j0 <= j < j0 + rows hold every face; slot() numbers their faces.
  int64_t i0() const { return i0_; }
  int64_t j0() const { return j0_; }
  int64_t columns() const { return columns_; }
  int64_t rows() const { return rows_; }
  int64_t slots() const { return rows_ * columns_ * 2; }
  int64_t slot(int64_t i, int64_t j, int down) const { return ((j - j0_) * columns_ + (i - i0_)) * 2 + down; }
  int64_t slot_of(int32_t face) const { return slot(cells_[face].i, cells_[face].j, cells_[face].down); }

  // The lattice coordinates of plane point (x, y); false when they are not finite or far off.
  bool locate(double x, double y, LatticePoint& p) const;
  // The face under plane point (x, y); kNone off the level.
  int32_t face_at(double x, double y) const;

 private:
  std::vector<LatticeCell> cells_;
  std::vector<int32_t> face_in_slot_;  // slot -> face, kNone where the level has none
  double edge_ = 1, inv_edge_ = 1, inv_row_height_ = 1;
  int64_t i0_ = 0, j0_ = 0, columns_ = 0, rows_ = 0;
};

}  // namespace surfsynth
