#include "surfsynth/remesh/closest_point.hpp"

#include <algorithm>
#include <limits>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {
namespace {

double box_distance2(const Vec3& q, const Vec3& lo, const Vec3& hi) {
  double d2 = 0;
  for (int c = 0; c < 3; ++c) {
    const double d = q[c] < lo[c] ? lo[c] - q[c] : (q[c] > hi[c] ? q[c] - hi[c] : 0.0);
    d2 += d * d;
  }
  return d2;
}

}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return axpy(a, d1 / (d1 - d3), ab);
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return axpy(a, d2 / (d2 - d6), ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return axpy(b, (d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b));
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w};
}

ClosestPointTree::ClosestPointTree(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces) {
  tris_.reserve(faces.size());
  for (const Triangle& t : faces) tris_.push_back({positions[t[0]], positions[t[1]], positions[t[2]]});
  build();
}

ClosestPointTree ClosestPointTree::from_segments(const std::vector<Vec3>& positions,
                                                 const std::vector<std::array<int32_t, 2>>& segments) {
  ClosestPointTree tree;
  tree.tris_.reserve(segments.size());
  for (const auto& s : segments) tree.tris_.push_back({positions[s[0]], positions[s[1]], positions[s[1]]});
  tree.build();
  return tree;
}

void ClosestPointTree::build() {
  order_.resize(tris_.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = int32_t(i);
  nodes_.clear();
  nodes_.reserve(2 * tris_.size() / 2 + 2);
  if (!tris_.empty()) build_node(0, int32_t(tris_.size()));
}

int32_t ClosestPointTree::build_node(int32_t begin, int32_t end) {
  const int32_t id = int32_t(nodes_.size());
  nodes_.push_back({});
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 hi{-lo[0], -lo[1], -lo[2]};
  Vec3 clo = lo, chi = hi;  // bounds of the centroids, to choose the split axis
  for (int32_t i = begin; i < end; ++i) {
    const auto& t = tris_[order_[i]];
    for (int c = 0; c < 3; ++c) {
      const double cen = (t[0][c] + t[1][c] + t[2][c]) / 3.0;
      clo[c] = std::min(clo[c], cen), chi[c] = std::max(chi[c], cen);
      for (int k = 0; k < 3; ++k) lo[c] = std::min(lo[c], t[k][c]), hi[c] = std::max(hi[c], t[k][c]);
    }
  }
  nodes_[id].lo = lo, nodes_[id].hi = hi;
  if (end - begin <= 4) {
    nodes_[id].first = begin, nodes_[id].count = end - begin;
    return id;
  }
  int axis = 0;
  for (int c = 1; c < 3; ++c)
    if (chi[c] - clo[c] > chi[axis] - clo[axis]) axis = c;
  const int32_t mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int32_t x, int32_t y) {
    const double cx = tris_[x][0][axis] + tris_[x][1][axis] + tris_[x][2][axis];
    const double cy = tris_[y][0][axis] + tris_[y][1][axis] + tris_[y][2][axis];
    return cx != cy ? cx < cy : x < y;
  });
  build_node(begin, mid);  // the left child is id + 1
  const int32_t right = build_node(mid, end);
  nodes_[id].first = right, nodes_[id].count = 0;
  return id;
}

ClosestHit ClosestPointTree::closest(const Vec3& q, int32_t hint) const {
  SURFSYNTH_CHECK(!tris_.empty(), "closest point query on an empty tree");
  ClosestHit best;
  best.distance2 = std::numeric_limits<double>::infinity();
  if (hint >= 0 && size_t(hint) < tris_.size()) {
    const auto& t = tris_[hint];
    const Vec3 p = closest_point_on_triangle(q, t[0], t[1], t[2]);
    const Vec3 d = sub(p, q);
    best = {p, dot(d, d), hint};
  }
  int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int32_t id = stack[--top];
    const Node& n = nodes_[id];
    if (box_distance2(q, n.lo, n.hi) > best.distance2) continue;
    if (n.count > 0) {
      for (int32_t i = n.first; i < n.first + n.count; ++i) {
        const auto& t = tris_[order_[i]];
        const Vec3 p = closest_point_on_triangle(q, t[0], t[1], t[2]);
        const Vec3 d = sub(p, q);
        const double d2 = dot(d, d);
        // Ties go to the lower primitive index so that results never depend on traversal order.
        if (d2 < best.distance2 || (d2 == best.distance2 && order_[i] < best.primitive))
          best = {p, d2, order_[i]};
      }
      continue;
    }
    const int32_t left = id + 1, right = n.first;
    const double dl = box_distance2(q, nodes_[left].lo, nodes_[left].hi);
    const double dr = box_distance2(q, nodes_[right].lo, nodes_[right].hi);
    // Push the farther child first so that the nearer one is searched first.
    if (dl < dr) {
      stack[top++] = right;
      stack[top++] = left;
    } else {
      stack[top++] = left;
      stack[top++] = right;
    }
  }
  return best;
}

}  // namespace surfsynth
