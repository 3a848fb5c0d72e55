#pragma once
// A face's copy as a similarity from the surface to its grid's sample plane (geometric continuation
// of copies), so that a patch follows the surface's metric instead of its connectivity. Continuing a copy
// combinatorially (face by face along the lattice) copies every surface triangle's shape error into
// the texture: the semi-regular faces of a butterfly surface are not equilateral (1.36x anisotropy at
// the median, 2x at the 99th percentile on a remeshed square), and a long patch shows it as streaks.
// Here a neighbour's copy is extended to the face by its own map (position and transported angle, as
// Lefebvre and Hoppe 2006 and Ying et al. 2001 do), and only snapped to the lattice for matching.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/image/lattice_cells.hpp"

namespace surfsynth {

// A surface face's centroid and orthonormal tangent frame (t1 along local edge 0, t2 = n x t1).
struct FaceFrame {
  Vec3 origin{}, t1{}, t2{};
};
FaceFrame face_frame(const Level& level, int32_t face);

// Where a face's copy lies: the sample-plane point of its centroid and the map's angle; the plane point
// of surface point p is (x, y) + scale * R(angle) * (t1 . (p - o), t2 . (p - o)).
struct CopyFrame {
  float x = 0, y = 0, angle = 0;
};
std::array<double, 2> map_point(const FaceFrame& face, const CopyFrame& copy, double scale, const Vec3& p);

// The copy of `from` extended to the face `to`: its centroid through from's map, the angle carried
// across by the angle between the two faces' tangent frames.
CopyFrame continue_copy(const FaceFrame& from, const CopyFrame& copy, const FaceFrame& to, double scale);

// The angle of copying lattice face j with rotation rho (surface corner c on lattice corner c + rho)
// onto surface face i: the best-fitting rotation between the two triangles.
double copy_angle(const Level& surface, int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j, int rho);

// The lattice face under the copy's centroid and the rotation whose angle is nearest the copy's;
// face kNone when the centroid is off the lattice.
struct Snap {
  int32_t face = kNone;
  int8_t rotation = 0;
};
Snap snap_copy(const LatticeCells& cells, const Level& surface, int32_t i, const FaceFrame& frame,
               const Level& lattice, const CopyFrame& copy);

// A fresh copy of lattice face j with rotation rho on surface face i (a patch start).
CopyFrame fresh_copy(const Level& surface, int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j, int rho);

// Texel-aligned copies. `axis_angle` is the angle of the target's texel u axis in a face's tangent
// frame (NaN where there is none). A copy at `angle` turns the surface by alpha = angle + axis_angle
// into its grid's sample plane; through plane_to_input's reflections and the texels' rows running down,
// the texels show the input image turned by -alpha (grid 0) or 90 degrees - alpha (grid 1). Aligned:
// turned by 0 or 90 degrees, the two orientations in which whole sample pixels can be copied and
// which the analysis grids hold. The turn (radians) that takes a copy there:
double turn_to_aligned(double angle, double axis_angle, int grid);
// Patch starts are kept within this turn of their matched angle. The six (grid, rotation) choices of
// a lattice face reach an aligned orientation within 30 degrees at any face orientation.
constexpr double kAlignedStartTurn = M_PI / 6 + 1e-9;
// The aligning turns of one surface face's copies of any lattice face: copy_angle depends only on the
// lattice face's orientation (up or down: faces of one orientation are translates of each other) and
// the rotation, so the six angles are computed once, when first asked for.
class StartTurns {
 public:
  StartTurns(const Level& surface, int32_t i, const FaceFrame& frame, const Level& lattice, double axis_angle)
      : surface_(surface), lattice_(lattice), frame_(frame), i_(i), axis_angle_(axis_angle) {}

  // |turn_to_aligned| of copying lattice face j of grid `grid` with rotation rho.
  double of(int32_t j, int grid, int rho);
  // Of rho and the other two rotations, the one with the smallest turn (rho on ties).
  int most_aligned(int32_t j, int grid, int rho);

 private:
  const Level& surface_;
  const Level& lattice_;
  FaceFrame frame_;
  int32_t i_;
  double axis_angle_;
  double angle_[2][3] = {{NAN, NAN, NAN}, {NAN, NAN, NAN}};
};

// fresh_copy of lattice face j of grid `grid`, turned to an aligned orientation where that takes at
// most kAlignedFreshTurn (one of a grid's three rotations always reaches one within it: a fresh copy
// whose rotation was matched, not chosen, stays as matched beyond it); unchanged where axis_angle is NaN.
constexpr double kAlignedFreshTurn = M_PI / 4 + 1e-9;
CopyFrame aligned_fresh_copy(const Level& surface, int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j,
                             int grid, int rho, float axis_angle);

// Where on a lattice level's plane a continued copy may lie: its faces' centroids' bounding box, one
// edge length in from every side.
struct SampleBounds {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
SampleBounds sample_bounds(const Level& lattice);

// Whether a continued copy still lies over the sample. A copy runs on as long as it does, however far
// its map has drifted from the lattice face the walk matched (surface faces are not equilateral, so
// the two part along a patch): restarting it there cuts a patch at a fraction of a pixel's offset,
// which a bake through whole pixels shows as a seam (measured on the flat protocol, granite: a start
// beyond 1.5 edges gave copy fraction 0.03 and NN7r 20.0, no limit 0.20 and 14.7; 0.05% of faces read
// over the sample's border). Copies that leave the sample start afresh.
bool copy_over_sample(const CopyFrame& copy, const SampleBounds& bounds);

// The copy face i keeps: `continued` (a neighbour's or its parent's copy extended to it, or null) while
// it lies over the sample, else an aligned fresh copy of lattice face j (aligned_fresh_copy).
// realign (framed matching, which scores the copy this returns): such a fresh copy takes the rotation
// of j that aligns within kAlignedFreshTurn, and rho is updated. A patch cut short by the sample's
// border has no matched rotation to keep; kept, 1-1.5% of the flat protocol's faces were left turned
// by up to 60 degrees once patches ran to the border. Without realign rho is kept (continuations
// scored on the lattice, whose match used it).
CopyFrame continued_or_fresh_copy(const CopyFrame* continued, const SampleBounds& bounds, const Level& surface,
                                  int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j, int grid,
                                  int8_t& rho, float axis_angle, bool realign);

// Sample-plane units per surface unit: a finest surface face gets the size of a finest lattice face.
double copy_scale(const Level& surface_finest, const Level& lattice_finest);

}  // namespace surfsynth
