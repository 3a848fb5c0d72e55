#pragma once
// The size of a caller's mesh before any work: what a scale (copies of the sample across the
// bounding-box diagonal) turns into a face count.
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

struct MeshExtent {
  double diagonal = 0;  // of the bounding box of the vertices the faces use
  double area = 0;      // sum of the faces' areas
};

// Checks the references first (check_references: InputError for an empty mesh, indices out of range,
// NaN or infinite coordinates), then measures. Zero extent is returned as is: callers decide.
MeshExtent mesh_extent(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces);

}  // namespace surfsynth
