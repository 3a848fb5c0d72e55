#include "surfsynth/mesh/mesh_stats.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {
namespace {

int32_t find_root(std::vector<int32_t>& parent, int32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

Topology topology_of(const Level& level) {
  Topology t;
  const int32_t nv = level.vertex_count(), nf = level.face_count();
  std::vector<int32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<uint8_t> used(nv, 0);
  for (const Triangle& f : level.faces)
    for (int i = 0; i < 3; ++i) {
      used[f[i]] = 1;
      const int32_t a = find_root(parent, f[i]), b = find_root(parent, f[(i + 1) % 3]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  int64_t v_used = 0;
  for (int32_t v = 0; v < nv; ++v)
    if (used[v]) {
      ++v_used;
      if (find_root(parent, v) == v) ++t.components;
    }
  // Boundary loops: each boundary vertex of a manifold mesh has one outgoing boundary halfedge.
  std::vector<int32_t> next_on_boundary(nv, kNone);
  int64_t boundary_halfedges = 0;
  for (int32_t f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e)
      if (level.twins[f][e] == kNone) {
        ++boundary_halfedges;
        next_on_boundary[level.faces[f][e]] = level.faces[f][(e + 1) % 3];
      }
  std::vector<uint8_t> seen(nv, 0);
  for (int32_t v = 0; v < nv; ++v) {
    if (next_on_boundary[v] == kNone || seen[v]) continue;
    ++t.boundary_loops;
    for (int32_t w = v; w != kNone && !seen[w]; w = next_on_boundary[w]) seen[w] = 1;
  }
  const int64_t edges = (3 * int64_t(nf) + boundary_halfedges) / 2;
  const int64_t chi = v_used - edges + nf;
  t.genus = int32_t((2 * t.components - t.boundary_loops - chi) / 2);
  return t;
}

double angle_at(const Vec3& p, const Vec3& q, const Vec3& r) { return angle_between(sub(q, p), sub(r, p)) * 180.0 / M_PI; }

}  // namespace

Topology mesh_topology(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces) {
  Level level;
  level.positions = positions;
  level.faces = faces;
  complete_level(level);
  return topology_of(level);
}

MeshStats mesh_stats(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces) {
  Level level;
  level.positions = positions;
  level.faces = faces;
  complete_level(level);
  MeshStats s;
  s.topology = topology_of(level);
  s.vertex_count = level.vertex_count();
  s.face_count = level.face_count();
  std::vector<int32_t> valence(level.vertex_count(), 0);
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int e = 0; e < 3; ++e) {
      // Count each edge once per endpoint: interior edges from one side, boundary edges always.
      const int32_t t = level.twins[f][e];
      if (t == kNone || t > 3 * f + e) {
        ++valence[level.faces[f][e]];
        ++valence[level.faces[f][(e + 1) % 3]];
      }
    }
  int64_t interior = 0;
  for (int32_t v = 0; v < level.vertex_count(); ++v) {
    if (valence[v] == 0) continue;
    auto& hist = level.boundary_vertices[v] ? s.valence_boundary : s.valence_interior;
    if (hist.size() <= size_t(valence[v])) hist.resize(valence[v] + 1, 0);
    ++hist[valence[v]];
    if (!level.boundary_vertices[v]) {
      ++interior;
      if (valence[v] % 2) ++s.odd_interior;
    }
  }
  s.valence6_fraction = interior && s.valence_interior.size() > 6 ? double(s.valence_interior[6]) / interior : 0.0;
  std::vector<double> angles;
  angles.reserve(3 * faces.size());
  for (const Triangle& t : faces)
    for (int i = 0; i < 3; ++i)
      angles.push_back(angle_at(positions[t[i]], positions[t[(i + 1) % 3]], positions[t[(i + 2) % 3]]));
  if (!angles.empty()) {
    const size_t p1 = angles.size() / 100;
    std::nth_element(angles.begin(), angles.begin() + p1, angles.end());
    s.angle_p1_deg = angles[p1];
    s.min_angle_deg = *std::min_element(angles.begin(), angles.begin() + p1 + 1);
  }
  double mean = 0, var = 0;
  for (double a : level.areas) mean += a;
  mean /= std::max<size_t>(1, level.areas.size());
  for (double a : level.areas) var += (a - mean) * (a - mean);
  var /= std::max<size_t>(1, level.areas.size());
  s.area_cv = mean > 0 ? std::sqrt(var) / mean : 0.0;
  return s;
}

namespace {

struct OneSided {
  double max = 0, mean = 0;
  Vec3 max_at{};
};

// Max (and where) and area-weighted mean distance from sample points on A to the surface B.
OneSided one_sided(const std::vector<Vec3>& ap, const std::vector<Triangle>& af,
                                    const ClosestPointTree& b) {
  // Barycentric samples per face: corners, edge midpoints, centroid and three inner points.
  static const double kBary[10][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {.5, .5, 0}, {0, .5, .5},
                                      {.5, 0, .5}, {1. / 3, 1. / 3, 1. / 3}, {2. / 3, 1. / 6, 1. / 6},
                                      {1. / 6, 2. / 3, 1. / 6}, {1. / 6, 1. / 6, 2. / 3}};
  std::vector<double> face_max(af.size()), face_sum(af.size()), face_area(af.size());
  std::vector<Vec3> face_max_at(af.size());
  tbb::parallel_for(size_t(0), af.size(), [&](size_t f) {
    const Vec3 &p = ap[af[f][0]], &q = ap[af[f][1]], &r = ap[af[f][2]];
    double mx = -1, sum = 0;  // -1: the first sample sets max_at
    for (const auto& w : kBary) {
      const Vec3 x = {w[0] * p[0] + w[1] * q[0] + w[2] * r[0], w[0] * p[1] + w[1] * q[1] + w[2] * r[1],
                      w[0] * p[2] + w[1] * q[2] + w[2] * r[2]};
      const double d = std::sqrt(b.closest(x).distance2);
      if (d > mx) mx = d, face_max_at[f] = x;
      sum += d;
    }
    face_area[f] = triangle_area(p, q, r);
    face_max[f] = mx;
    face_sum[f] = sum / 10.0;
  });
  OneSided out;
  double weighted = 0, area = 0;
  for (size_t f = 0; f < af.size(); ++f) {  // sequential sums: the result never depends on threads
    if (f == 0 || face_max[f] > out.max) out.max = face_max[f], out.max_at = face_max_at[f];
    weighted += face_sum[f] * face_area[f];
    area += face_area[f];
  }
  out.mean = area > 0 ? weighted / area : 0.0;
  return out;
}

}  // namespace

SurfaceDistance surface_distance(const std::vector<Vec3>& a_positions, const std::vector<Triangle>& a_faces,
                                 const std::vector<Vec3>& b_positions, const std::vector<Triangle>& b_faces) {
  const ClosestPointTree ta(a_positions, a_faces), tb(b_positions, b_faces);
  const OneSided ab = one_sided(a_positions, a_faces, tb);
  const OneSided ba = one_sided(b_positions, b_faces, ta);
  const OneSided& worse = ba.max > ab.max ? ba : ab;
  return {worse.max, 0.5 * (ab.mean + ba.mean), worse.max_at};
}

double bbox_diagonal(const std::vector<Vec3>& positions) {
  if (positions.empty()) return 0.0;
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& p : positions)
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

}  // namespace surfsynth
