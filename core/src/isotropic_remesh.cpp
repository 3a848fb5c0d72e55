#include "surfsynth/isotropic_remesh.hpp"

#include <algorithm>
#include <cmath>

namespace surfsynth {
namespace {

using Point = SurfaceMesh::Point;
using VH = OpenMesh::VertexHandle;
using HH = OpenMesh::HalfedgeHandle;
using EH = OpenMesh::EdgeHandle;

inline Vec3 to_vec(const Point& p) { return {p[0], p[1], p[2]}; }
inline Point to_point(const Vec3& p) { return Point(p[0], p[1], p[2]); }

// Unnormalised normal (twice the area) of triangle (a, b, c).
inline Point tri_normal(const Point& a, const Point& b, const Point& c) { return OpenMesh::cross(b - a, c - a); }

std::vector<int32_t> seeded_order(size_t n, uint64_t seed) {
  std::vector<int32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = int32_t(i);
  uint64_t s = seed;
  for (size_t i = n; i > 1; --i) {  // Fisher-Yates with our own generator: same on every platform
    s = mix_seed(s);
    std::swap(order[i - 1], order[s % i]);
  }
  return order;
}

// Would moving vertex v from its position to `target` flip or nearly flatten a face around v
// (other than the faces in `skip`)?
bool move_flips_face(const SurfaceMesh& mesh, VH v, const Point& target, VH ignore) {
  for (auto h : mesh.voh_range(v)) {
    if (mesh.is_boundary(h)) continue;
    const VH b = mesh.to_vertex_handle(h);
    const VH c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
    if (b == ignore || c == ignore) continue;  // this face disappears in the collapse
    const Point& pv = mesh.point(v);
    const Point n0 = tri_normal(pv, mesh.point(b), mesh.point(c));
    const Point n1 = tri_normal(target, mesh.point(b), mesh.point(c));
    const double l0 = n0.norm(), l1 = n1.norm();
    if (l1 <= 1e-12 * l0 || OpenMesh::dot(n0, n1) < 0.5 * l0 * l1) return true;  // > 60 degrees
  }
  return false;
}

}  // namespace

uint64_t mix_seed(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

ReferenceSurface::ReferenceSurface(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces)
    : surface(positions, faces) {
  Level level;
  level.positions = positions;
  level.faces = faces;
  complete_level(level);
  std::vector<std::array<int32_t, 2>> segments;
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int e = 0; e < 3; ++e)
      if (level.twins[f][e] == kNone) segments.push_back({faces[f][e], faces[f][(e + 1) % 3]});
  if (!segments.empty()) boundary = ClosestPointTree::from_segments(positions, segments);
}

int64_t split_long_edges(SurfaceMesh& mesh, double high) {
  const double high2 = high * high;
  int64_t total = 0;
  for (int pass = 0; pass < 12; ++pass) {
    int64_t splits = 0;
    const size_t n = mesh.n_edges();
    for (size_t i = 0; i < n; ++i) {
      const EH e = mesh.edge_handle(int(i));
      if (mesh.status(e).deleted()) continue;
      const HH h = mesh.halfedge_handle(e, 0);
      const Point& a = mesh.point(mesh.from_vertex_handle(h));
      const Point& b = mesh.point(mesh.to_vertex_handle(h));
      if ((a - b).sqrnorm() <= high2) continue;
      const VH v = mesh.add_vertex((a + b) * 0.5);
      mesh.split(e, v);
      ++splits;
    }
    total += splits;
    if (splits == 0) break;
  }
  return total;
}

int64_t collapse_short_edges(SurfaceMesh& mesh, double low, double high) {
  const double low2 = low * low, high2 = high * high;
  int64_t total = 0;
  for (int pass = 0; pass < 12; ++pass) {
    int64_t collapses = 0;
    const size_t n = mesh.n_edges();
    for (size_t i = 0; i < n; ++i) {
      const EH e = mesh.edge_handle(int(i));
      if (mesh.status(e).deleted()) continue;
      HH h = mesh.halfedge_handle(e, 0);
      if ((mesh.point(mesh.from_vertex_handle(h)) - mesh.point(mesh.to_vertex_handle(h))).sqrnorm() >= low2) continue;
      // Try both directions; collapse from -> to removes `from` and keeps `to` where it is.
      HH best;
      double best_len = 0;
      for (int dir = 0; dir < 2; ++dir) {
        const HH hd = mesh.halfedge_handle(e, dir);
        const VH from = mesh.from_vertex_handle(hd), to = mesh.to_vertex_handle(hd);
        // A boundary vertex may only slide along its boundary edge, onto another boundary vertex.
        if (mesh.is_boundary(from) && !mesh.is_boundary(e)) continue;
        if (!mesh.is_collapse_ok(hd)) continue;
        // The two apexes lose an edge: keep interior ones at valence >= 3 (tetrahedron guard).
        bool ok = true;
        for (const HH side : {hd, mesh.opposite_halfedge_handle(hd)}) {
          if (mesh.is_boundary(side)) continue;
          const VH apex = mesh.to_vertex_handle(mesh.next_halfedge_handle(side));
          if (mesh.valence(apex) <= (mesh.is_boundary(apex) ? 2u : 3u)) ok = false;
        }
        if (!ok) continue;
        double longest = 0;
        for (auto w : mesh.vv_range(from)) {
          const double l2 = (mesh.point(to) - mesh.point(w)).sqrnorm();
          longest = std::max(longest, l2);
          if (l2 > high2) ok = false;
        }
        if (!ok || move_flips_face(mesh, from, mesh.point(to), to)) continue;
        if (!best.is_valid() || longest < best_len) best = hd, best_len = longest;
      }
      if (!best.is_valid()) continue;
      mesh.collapse(best);
      ++collapses;
    }
    total += collapses;
    if (collapses == 0) break;
  }
  return total;
}

int64_t equalize_valences(SurfaceMesh& mesh, double parity_weight, uint64_t seed, int passes) {
  auto energy = [&](VH v, int valence) {
    const bool boundary = mesh.is_boundary(v);
    const double d = valence - (boundary ? 4 : 6);
    return d * d + ((!boundary && (valence & 1)) ? parity_weight : 0.0);
  };
  int64_t total = 0;
  for (int pass = 0; pass < passes; ++pass) {
    int64_t flips = 0;
    const std::vector<int32_t> order = seeded_order(mesh.n_edges(), mix_seed(seed + 7919 * pass));
    for (int32_t i : order) {
      const EH e = mesh.edge_handle(i);
      if (mesh.status(e).deleted() || mesh.is_boundary(e)) continue;
      const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
      const VH a = mesh.from_vertex_handle(h0), b = mesh.to_vertex_handle(h0);
      const VH c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0));
      const VH d = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
      const int va = int(mesh.valence(a)), vb = int(mesh.valence(b)), vc = int(mesh.valence(c)),
                vd = int(mesh.valence(d));
      // Do not take an endpoint below valence 3 inside (or 2 on the boundary).
      if (va <= (mesh.is_boundary(a) ? 2 : 3) || vb <= (mesh.is_boundary(b) ? 2 : 3)) continue;
      const double before = energy(a, va) + energy(b, vb) + energy(c, vc) + energy(d, vd);
      const double after = energy(a, va - 1) + energy(b, vb - 1) + energy(c, vc + 1) + energy(d, vd + 1);
      if (after >= before - 1e-9) continue;
      if (!mesh.is_flip_ok(e)) continue;
      // Geometry: the new faces (a, d, c) and (d, b, c) must not fold over the old ones.
      const Point &pa = mesh.point(a), &pb = mesh.point(b), &pc = mesh.point(c), &pd = mesh.point(d);
      const Point n_old = tri_normal(pa, pb, pc) + tri_normal(pb, pa, pd);
      const Point n1 = tri_normal(pa, pd, pc), n2 = tri_normal(pd, pb, pc);
      const double l1 = n1.norm(), l2 = n2.norm(), lo = n_old.norm();
      if (l1 <= 0 || l2 <= 0 || lo <= 0) continue;
      if (OpenMesh::dot(n1, n2) < 0.5 * l1 * l2) continue;
      if (OpenMesh::dot(n1, n_old) < 0.5 * l1 * lo || OpenMesh::dot(n2, n_old) < 0.5 * l2 * lo) continue;
      mesh.flip(e);
      ++flips;
    }
    total += flips;
    if (flips == 0) break;
  }
  return total;
}

void project_to_reference(SurfaceMesh& mesh, const ReferenceSurface& reference) {
  for (auto v : mesh.vertices()) {
    const bool on_boundary = mesh.is_boundary(v) && !reference.boundary.empty();
    const ClosestHit hit = (on_boundary ? reference.boundary : reference.surface).closest(to_vec(mesh.point(v)));
    mesh.set_point(v, to_point(hit.point));
  }
}

void tangential_relaxation(SurfaceMesh& mesh, const ReferenceSurface& reference, double step) {
  const size_t nv = mesh.n_vertices();
  std::vector<Point> normal(nv, Point(0, 0, 0));
  std::vector<double> area(nv, 0.0);
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    const VH a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h),
             c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
    const Point n = tri_normal(mesh.point(a), mesh.point(b), mesh.point(c));
    const double ar = 0.5 * n.norm();
    for (VH v : {a, b, c}) normal[v.idx()] += n, area[v.idx()] += ar / 3.0;
  }
  std::vector<Point> target(nv);
  for (auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    target[v.idx()] = p;
    if (mesh.is_boundary(v)) {
      // Along the boundary: towards the midpoint of the two boundary neighbours.
      HH out;
      for (auto h : mesh.voh_range(v))
        if (mesh.is_boundary(h)) out = h;
      if (!out.is_valid()) continue;
      const VH next = mesh.to_vertex_handle(out);
      const VH prev = mesh.from_vertex_handle(mesh.prev_halfedge_handle(out));
      const Point q = (mesh.point(next) + mesh.point(prev)) * 0.5;
      target[v.idx()] = p + (q - p) * step;
      continue;
    }
    Point q(0, 0, 0);
    double w = 0;
    for (auto u : mesh.vv_range(v)) q += mesh.point(u) * area[u.idx()], w += area[u.idx()];
    if (w <= 0) continue;
    q /= w;
    Point n = normal[v.idx()];
    const double nl = n.norm();
    if (nl <= 0) continue;
    n /= nl;
    Point d = q - p;
    d -= n * OpenMesh::dot(n, d);
    target[v.idx()] = p + d * step;
  }
  for (auto v : mesh.vertices()) mesh.set_point(v, target[v.idx()]);
  project_to_reference(mesh, reference);
}

int64_t count_odd_interior(const SurfaceMesh& mesh) {
  int64_t odd = 0;
  for (auto v : mesh.vertices())
    if (!mesh.is_boundary(v) && (mesh.valence(v) & 1)) ++odd;
  return odd;
}

}  // namespace surfsynth
