#pragma once
// Closest-point queries on a fixed set of triangles (a bounding-volume hierarchy). Remeshing projects
// its vertices onto the input surface with it (§4.2) and the Hausdorff measure uses it. A segment is
// stored as the degenerate triangle (a, b, b), so boundary polylines use the same structure.
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

struct ClosestHit {
  Vec3 point{};          // closest point on the primitive set
  double distance2 = 0;  // squared distance from the query
  int32_t primitive = kNone;  // index of the triangle or segment
};

class ClosestPointTree {
 public:
  ClosestPointTree() = default;
  // Triangles faces[i] over positions (#F x 3 indices).
  ClosestPointTree(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces);
  // Segments (a, b): segments[i] = {a, b} indices into positions.
  static ClosestPointTree from_segments(const std::vector<Vec3>& positions,
                                        const std::vector<std::array<int32_t, 2>>& segments);

  bool empty() const { return tris_.empty(); }
  // The closest point to q. Must not be called on an empty tree. A valid `hint` (a primitive likely
  // to be close, e.g. the previous query's answer) starts the search with a tight bound.
  ClosestHit closest(const Vec3& q, int32_t hint = kNone) const;

 private:
  struct Node {
    Vec3 lo, hi;
    int32_t first, count;  // leaf: primitive range in order_; inner: count = 0, first = right child
  };
  void build();
  int32_t build_node(int32_t begin, int32_t end);

  std::vector<std::array<Vec3, 3>> tris_;
  std::vector<int32_t> order_;
  std::vector<Node> nodes_;
};

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection 5.1.5); also
// correct for the degenerate triangle (a, b, b), i.e. a segment.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace surfsynth
