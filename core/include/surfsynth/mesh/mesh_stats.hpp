#pragma once
// Quality and topology figures of a triangle mesh (§4.2; the figures of docs/design.md "Remeshing calibration").
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

struct Topology {
  int32_t components = 0;      // connected components (by shared vertices)
  int32_t genus = 0;           // total genus, from chi = V - E + F = 2C - 2g - B
  int32_t boundary_loops = 0;  // closed chains of boundary edges
};

struct MeshStats {
  Topology topology;
  int64_t vertex_count = 0, face_count = 0;
  std::vector<int64_t> valence_interior;  // histogram: [k] = number of interior vertices of valence k
  std::vector<int64_t> valence_boundary;  // histogram for boundary vertices (valence = edges at the vertex)
  int64_t odd_interior = 0;               // interior vertices of odd valence
  double valence6_fraction = 0;           // share of interior vertices with valence 6 (0..1)
  double min_angle_deg = 0;               // smallest corner angle, degrees
  double angle_p1_deg = 0;                // 1st percentile of corner angles, degrees
  double area_cv = 0;                     // standard deviation / mean of face areas
};

// Topology of a manifold, consistently oriented mesh (validate_mesh output or a remesh).
Topology mesh_topology(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces);

// All figures above. Throws InputError on a non-manifold mesh (via complete_level).
MeshStats mesh_stats(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces);

struct SurfaceDistance {
  double max = 0;   // two-sided Hausdorff distance (sampled: vertices, edge midpoints, interior points)
  double mean = 0;  // area-weighted mean of both one-sided distances, averaged
  Vec3 max_at{};    // the sample point (on A or on B) that is `max` away from the other surface
};

// Two-sided distance between surfaces A and B, in the units of the positions.
SurfaceDistance surface_distance(const std::vector<Vec3>& a_positions, const std::vector<Triangle>& a_faces,
                                 const std::vector<Vec3>& b_positions, const std::vector<Triangle>& b_faces);

// Length of the diagonal of the axis-aligned bounding box of the referenced vertices.
double bbox_diagonal(const std::vector<Vec3>& positions);

}  // namespace surfsynth
