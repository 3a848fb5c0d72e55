#pragma once
// One analysis level's face values read at any point of its grid's sample plane, the way a copy frame
// (copy_frames.hpp) renders them: the coherent search matches a candidate through the frame it would be
// rendered by, so that what is compared is what the bake shows. Matched on the lattice instead, a copy
// that has drifted from the lattice face its walk reached (surface faces are not equilateral) is judged
// on pixels it does not show, and the cuts between patches are chosen blind (docs/design.md §10.2).
//
// The field is piecewise linear on each face's three sub-triangles (centroid, two corners): exact at
// face centroids (a face's own value), the mean of the incident faces' values at lattice vertices.
// Faces and vertices are tabled by lattice cell, so a read is a few multiplications and three loads.
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/image/lattice_cells.hpp"

namespace surfsynth {

class PlaneField {
 public:
  // `lattice`: a level of the analysis side's regular triangular lattice with its `cells` (kept by
  // reference); `values`: one per face.
  PlaneField(const Level& lattice, const LatticeCells& cells, const FaceValues& values);
  // The value at plane point (x, y); points off the lattice read the nearest point of its centroids'
  // bounding box (the border's value).
  Rgb at(double x, double y) const;
  // The value of the face under (x, y), not interpolated (off the lattice: as at()).
  Rgb face_at(double x, double y) const;

 private:
  Rgb value(double x, double y, bool interpolate) const;
  bool read(double x, double y, Rgb& out, bool interpolate) const;
  size_t vertex_slot(int64_t i, int64_t j) const {
    return size_t((j - cells_.j0()) * vcolumns_ + (i - cells_.i0()));
  }

  const LatticeCells& cells_;
  int64_t vcolumns_ = 0;
  std::vector<Rgb> faces_;               // per cell slot (LatticeCells::slot); NaN where the lattice has no face
  std::vector<Rgb> vertices_;            // per lattice vertex: the mean of its faces' values
  double x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0;  // the clamp box
};

}  // namespace surfsynth
