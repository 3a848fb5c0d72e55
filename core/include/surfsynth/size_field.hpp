#pragma once
// A relative edge-length field over the input surface for the coarse remesh of mode "auto" (notes §3.4,
// §9): where the coarse mesh that is repaired and then refined cuts off a thin part (a lip, a horn tip),
// its edges are made shorter there, so that the refinement starts from the shape. The field is a factor
// in (0, 1] on the uniform edge length per input vertex, graded so that neighbouring edges differ
// little; remeshing keeps steering the uniform length to the face count.
#include <cstdint>
#include <vector>

#include "surfsynth/closest_point.hpp"
#include "surfsynth/hierarchy.hpp"

namespace surfsynth {

// Not for concurrent use: queries share a search hint.
class SizeField {
 public:
  // Factor 1 everywhere on the input (positions, faces); `surface` must be a closest-point tree of
  // exactly those faces (ReferenceSurface::surface). All three must outlive the field.
  SizeField(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces, const ClosestPointTree& surface);

  // The factor at the input point closest to p (the mean over the corners of its face).
  double at(const Vec3& p) const;
  double smallest() const { return smallest_; }  // the least factor anywhere

  // Shortens the field where input vertices lie farther than `tolerance` from `mesh` (a remesh of the
  // input): by sqrt(tolerance / distance) (an edge's chord error goes with its length squared), at
  // most halving per call and never below `floor`; then grades it so that the factor grows by at most
  // `grading` times the distance over `length` (the uniform edge length). Returns how many input
  // vertices were too far.
  int64_t shorten_where_missed(const std::vector<Vec3>& mesh_positions, const std::vector<Triangle>& mesh_faces,
                               double tolerance, double floor, double length, double grading = 0.5);

 private:
  const std::vector<Vec3>& positions_;
  const std::vector<Triangle>& faces_;
  const ClosestPointTree& surface_;
  std::vector<double> factor_;                    // per input vertex
  std::vector<std::vector<int32_t>> neighbours_;  // input vertex adjacency (built on first use)
  double smallest_ = 1.0;
  mutable int32_t hint_ = kNone;                  // the last face found: queries come in spatial order
};

}  // namespace surfsynth
