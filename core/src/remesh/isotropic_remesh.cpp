#include "surfsynth/remesh/isotropic_remesh.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "surfsynth/remesh/feature_marks.hpp"
#include "surfsynth/remesh/mesh_predicates.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {
namespace {

using VH = OpenMesh::VertexHandle;
using HH = OpenMesh::HalfedgeHandle;
using EH = OpenMesh::EdgeHandle;

// Per vertex, the input face it was last projected onto: the next query starting from it prunes
// most of the tree (any start gives the same answer, only the cost differs). A mesh property, so
// that it follows the vertices through splits, collapses and garbage collection; stored plus one,
// since new vertices get 0 (no hint).
class ReferenceFaces {
 public:
  explicit ReferenceFaces(SurfaceMesh& mesh) : mesh_(mesh) {
    if (!mesh_.get_property_handle(handle_, kName)) mesh_.add_property(handle_, kName);
  }
  int32_t operator[](VH v) const { return mesh_.property(handle_, v) - 1; }
  void set(VH v, int32_t face) { mesh_.property(handle_, v) = face + 1; }

 private:
  static constexpr const char* kName = "surfsynth:reference_face";
  SurfaceMesh& mesh_;
  OpenMesh::VPropHandleT<int32_t> handle_;
};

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
    const Point n0 = triangle_normal(pv, mesh.point(b), mesh.point(c));
    const Point n1 = triangle_normal(target, mesh.point(b), mesh.point(c));
    const double l0 = n0.norm(), l1 = n1.norm();
    if (l1 <= kFlattenedAreaRatio * l0 || cos_below(n0, l0, n1, l1, kRemeshMinCos)) return true;
  }
  return false;
}

// Unit area-weighted normal at v (zero if its faces cancel).
Point vertex_normal(const SurfaceMesh& mesh, VH v) {
  Point n(0, 0, 0);
  for (auto h : mesh.voh_range(v)) {
    if (mesh.is_boundary(h)) continue;
    n += triangle_normal(mesh.point(v), mesh.point(mesh.to_vertex_handle(h)),
                    mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))));
  }
  const double l = n.norm();
  return l > 0 ? n / l : n;
}

// Do two faces around interior vertex v face apart by more than 120 degrees?
bool on_rim(const SurfaceMesh& mesh, VH v) {
  Point normals[16];
  int n = 0;
  for (auto h : mesh.voh_range(v)) {
    if (mesh.is_boundary(h) || n == 16) continue;
    const Point t = triangle_normal(mesh.point(v), mesh.point(mesh.to_vertex_handle(h)),
                               mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))));
    const double l = t.norm();
    if (l > 0) normals[n++] = t / l;
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (OpenMesh::dot(normals[i], normals[j]) < kRimMaxCos) return true;
  return false;
}

// Vertex areas (a third of each face's area), and with `normals` the unnormalised vertex normals (the
// sum of the faces' area vectors).
std::vector<double> vertex_areas(const SurfaceMesh& mesh, std::vector<Point>* normals = nullptr) {
  std::vector<double> area(mesh.n_vertices(), 0.0);
  if (normals) normals->assign(mesh.n_vertices(), Point(0, 0, 0));
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    const VH a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h),
             c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
    const Point n = triangle_normal(mesh.point(a), mesh.point(b), mesh.point(c));
    const double ar = 0.5 * n.norm();
    for (VH v : {a, b, c}) {
      area[v.idx()] += ar / 3.0;
      if (normals) (*normals)[v.idx()] += n;
    }
  }
  return area;
}

// The move `d` of v towards the mean of its neighbours weighted by their area^exponent, within the
// tangent plane of unit normal n (the smoothing of relaxation and of area evening). False when the
// weights vanish.
bool tangential_move(const SurfaceMesh& mesh, VH v, const std::vector<double>& area, double exponent, const Point& n,
                     Point& d) {
  Point q(0, 0, 0);
  double w = 0;
  for (auto u : mesh.vv_range(v)) {
    const double wu = exponent == 1.0 ? area[u.idx()] : pmath::pow(area[u.idx()], exponent);
    q += mesh.point(u) * wu, w += wu;
  }
  if (w <= 0) return false;
  d = q / w - mesh.point(v);
  d -= n * OpenMesh::dot(n, d);
  return true;
}

// Distance from `from` to the faces that replace its own when it is collapsed onto `to`.
double collapse_deviation(const SurfaceMesh& mesh, VH from, VH to) {
  const Vec3 p = to_vec(mesh.point(from)), q = to_vec(mesh.point(to));
  double nearest2 = std::numeric_limits<double>::infinity();
  for (auto h : mesh.voh_range(from)) {
    if (mesh.is_boundary(h)) continue;
    const VH b = mesh.to_vertex_handle(h), c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
    if (b == to || c == to) continue;  // this face disappears
    const Vec3 x = closest_point_on_triangle(p, q, to_vec(mesh.point(b)), to_vec(mesh.point(c)));
    nearest2 = std::min(nearest2, (to_point(x) - to_point(p)).sqrnorm());
  }
  return std::sqrt(nearest2);
}

std::vector<Point> mesh_points(const SurfaceMesh& mesh) {
  std::vector<Point> out(mesh.n_vertices());
  for (auto v : mesh.vertices()) out[v.idx()] = mesh.point(v);
  return out;
}

// The vertices in classes of which no two are neighbours (a greedy colouring in index order).
using VertexClasses = std::vector<std::vector<VH>>;
VertexClasses independent_classes(const SurfaceMesh& mesh) {
  std::vector<int32_t> colour(mesh.n_vertices(), -1);
  VertexClasses classes;
  std::vector<uint8_t> taken;
  for (auto v : mesh.vertices()) {
    taken.assign(classes.size() + 1, 0);
    for (auto u : mesh.vv_range(v))
      if (colour[u.idx()] >= 0) taken[size_t(colour[u.idx()])] = 1;
    size_t c = 0;
    while (taken[c]) ++c;
    colour[v.idx()] = int32_t(c);
    if (c == classes.size()) classes.emplace_back();
    classes[c].push_back(v);
  }
  return classes;
}

// One sweep of a vertex-by-vertex repair: move(v) may read v's one-ring and move v only, and says
// whether it moved v. A class's vertices share no face, so they move at once, in parallel, with the
// result of a sweep one by one in class order on any thread count. Returns how many moved.
template <class Move>
int64_t sweep_by_classes(const VertexClasses& classes, const Move& move) {
  constexpr size_t kGrain = 256;
  int64_t moved = 0;
  for (const std::vector<VH>& vertices : classes) {
    std::atomic<int64_t> moved_here{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, vertices.size(), kGrain), [&](const tbb::blocked_range<size_t>& r) {
      int64_t n = 0;
      for (size_t i = r.begin(); i != r.end(); ++i) n += move(vertices[i]) ? 1 : 0;
      moved_here += n;
    });
    moved += moved_here;
  }
  return moved;
}

}  // namespace

uint64_t mix_seed(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

ReferenceSurface::ReferenceSurface(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                                   const FeatureLines& lines)
    : surface(positions, faces), features(positions, lines) {
  face_normals_.reserve(faces.size());
  for (const Triangle& t : faces) {
    const Point n = triangle_normal(to_point(positions[t[0]]), to_point(positions[t[1]]), to_point(positions[t[2]]));
    const double l = n.norm();
    face_normals_.push_back(l > 0 ? to_vec(n / l) : Vec3{0, 0, 0});
  }
  Level level;
  level.positions = positions;
  level.faces = faces;
  complete_level(level);
  // Boundary loops: each boundary vertex of a manifold mesh has one outgoing boundary edge.
  std::vector<int32_t> next(positions.size(), kNone);
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int e = 0; e < 3; ++e)
      if (level.twins[f][e] == kNone) next[faces[f][e]] = faces[f][(e + 1) % 3];
  std::vector<std::array<int32_t, 2>> segments;
  std::vector<uint8_t> seen(positions.size(), 0);
  for (size_t v0 = 0; v0 < positions.size(); ++v0) {
    if (next[v0] == kNone || seen[v0]) continue;
    const int32_t loop = int32_t(loop_points_.size());
    loop_points_.emplace_back();
    loop_arc_.emplace_back();
    double arc = 0;
    for (int32_t v = int32_t(v0); v != kNone && !seen[v]; v = next[v]) {
      seen[v] = 1;
      const int32_t w = next[v];
      loop_points_[loop].push_back(positions[v]);
      loop_arc_[loop].push_back(arc);
      segments.push_back({v, w});
      segment_loop_.push_back(loop);
      segment_start_.push_back(arc);
      segment_index_.push_back(int32_t(loop_points_[loop].size() - 1));
      const Vec3 &a = positions[v], &b = positions[w];
      arc += std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) + (b[2] - a[2]) * (b[2] - a[2]));
    }
    loop_arc_[loop].push_back(arc);
  }
  if (!segments.empty()) boundary = ClosestPointTree::from_segments(positions, segments);
}

bool ReferenceSurface::project_facing(const Vec3& p, const Vec3& normal, Vec3& out) const {
  int32_t face = kNone;
  return project_facing(p, normal, out, face);
}

bool ReferenceSurface::project_facing(const Vec3& p, const Vec3& normal, Vec3& out, int32_t& face) const {
  const ClosestHit hit = surface.closest(p, face);
  face = hit.primitive;
  const Vec3& n = face_normals_[size_t(hit.primitive)];
  if (n[0] * normal[0] + n[1] * normal[1] + n[2] * normal[2] < 0) return false;
  out = hit.point;
  return true;
}

ReferenceSurface::CurvePoint ReferenceSurface::locate(const Vec3& p) const {
  if (boundary.empty()) return {};
  const ClosestHit hit = boundary.closest(p);
  const int32_t seg = hit.primitive, loop = segment_loop_[seg];
  const double s0 = segment_start_[seg];
  const Vec3& start = loop_points_[loop][segment_index_[seg]];
  const double d = std::sqrt((hit.point[0] - start[0]) * (hit.point[0] - start[0]) +
                             (hit.point[1] - start[1]) * (hit.point[1] - start[1]) +
                             (hit.point[2] - start[2]) * (hit.point[2] - start[2]));
  return {loop, s0 + d};
}

Vec3 ReferenceSurface::point_at(int32_t loop, double s) const {
  const auto& arcs = loop_arc_[loop];
  const auto& pts = loop_points_[loop];
  const double total = arcs.back();
  if (total <= 0) return pts[0];
  s = std::fmod(s, total);
  if (s < 0) s += total;
  size_t k = size_t(std::upper_bound(arcs.begin(), arcs.end() - 1, s) - arcs.begin());
  k = k == 0 ? 0 : k - 1;
  const Vec3& a = pts[k];
  const Vec3& b = pts[(k + 1) % pts.size()];
  const double len = arcs[k + 1] - arcs[k];
  const double t = len > 0 ? std::clamp((s - arcs[k]) / len, 0.0, 1.0) : 0.0;
  return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
}

double ReferenceSurface::forward_arc(int32_t loop, double s0, double s1) const {
  const double total = loop_arc_[loop].back();
  double d = std::fmod(s1 - s0, total);
  return d < 0 ? d + total : d;
}

double ReferenceSurface::loop_length(int32_t loop) const { return loop_arc_[loop].back(); }

double ReferenceSurface::boundary_arc(const Vec3& a, const Vec3& b) const {
  const CurvePoint pa = locate(a), pb = locate(b);
  if (pa.loop == kNone || pa.loop != pb.loop) return std::numeric_limits<double>::infinity();
  const double forward = forward_arc(pa.loop, pa.s, pb.s);
  return std::min(forward, loop_length(pa.loop) - forward);
}

Vec3 ReferenceSurface::arc_midpoint(const Vec3& a, const Vec3& b) const {
  const CurvePoint pa = locate(a), pb = locate(b);
  if (pa.loop == kNone || pa.loop != pb.loop) {
    const Vec3 m = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
    return boundary.empty() ? m : boundary.closest(m).point;
  }
  // Forward along the loop (the direction of the faces' boundary edges), unless that is most of the
  // loop, which only happens when b sits just behind a.
  const double total = loop_arc_[pa.loop].back();
  double forward = std::fmod(pb.s - pa.s, total);
  if (forward < 0) forward += total;
  if (forward > 0.75 * total) forward -= total;
  return point_at(pa.loop, pa.s + 0.5 * forward);
}

int64_t split_long_edges(SurfaceMesh& mesh, double high, const ReferenceSurface* reference, int64_t max_faces) {
  const double high2 = high * high;
  int64_t total = 0;
  for (int pass = 0; pass < 12; ++pass) {
    int64_t splits = 0;
    const size_t n = mesh.n_edges();
    for (size_t i = 0; i < n; ++i) {
      const EH e = mesh.edge_handle(int(i));
      if (mesh.status(e).deleted()) continue;
      const HH h = mesh.halfedge_handle(e, 0);
      const Point a = mesh.point(mesh.from_vertex_handle(h));
      const Point b = mesh.point(mesh.to_vertex_handle(h));
      const double len2 = (a - b).sqrnorm();
      if (len2 <= high2) continue;
      Point mid = (a + b) * 0.5;
      if (reference && is_feature(mesh, e)) {
        // Along the input's feature line (halfway along the curve).
        const Point along = to_point(reference->features.midpoint(to_vec(a), to_vec(b)));
        const double limit2 = 0.5625 * (a - b).sqrnorm();
        if ((along - a).sqrnorm() < limit2 && (along - b).sqrnorm() < limit2) mid = along;
      } else if (reference && !reference->boundary.empty() && mesh.is_boundary(e)) {
        // On the boundary: halfway along the input curve, in the direction of the face's edge.
        const HH inner = mesh.is_boundary(h) ? mesh.opposite_halfedge_handle(h) : h;
        const Point along = to_point(reference->arc_midpoint(to_vec(mesh.point(mesh.from_vertex_handle(inner))),
                                                             to_vec(mesh.point(mesh.to_vertex_handle(inner)))));
        // Coincident boundary curves (a mesh cut along a seam) can send the arc midpoint to the
        // other curve; a split must shorten both halves, or splitting would never end.
        const double limit2 = 0.5625 * (a - b).sqrnorm();  // (3/4 |ab|)^2
        if ((along - a).sqrnorm() < limit2 && (along - b).sqrnorm() < limit2) mid = along;
      }
      split_keeping_features(mesh, e, mid);
      ++splits;
      if (int64_t(mesh.n_faces()) > max_faces) return total + splits;
    }
    total += splits;
    if (splits == 0) break;
  }
  return total;
}

int64_t collapse_short_edges(SurfaceMesh& mesh, double low, double high, const ReferenceSurface* reference,
                             double max_deviation) {
  const bool curve = reference && !reference->boundary.empty();
  const double low2 = low * low, high2 = high * high;
  const bool bounded = max_deviation < std::numeric_limits<double>::infinity();
  int64_t total = 0;
  for (int pass = 0; pass < 12; ++pass) {
    int64_t collapses = 0;
    const size_t n = mesh.n_edges();
    for (size_t i = 0; i < n; ++i) {
      const EH e = mesh.edge_handle(int(i));
      if (mesh.status(e).deleted()) continue;
      HH h = mesh.halfedge_handle(e, 0);
      const Point& pa = mesh.point(mesh.from_vertex_handle(h));
      const Point& pb = mesh.point(mesh.to_vertex_handle(h));
      const double len2 = (pa - pb).sqrnorm();
      if (len2 >= low2) continue;
      // Try both directions; collapse from -> to removes `from` and keeps `to` where it is.
      HH best;
      double best_len = 0;
      for (int dir = 0; dir < 2; ++dir) {
        const HH hd = mesh.halfedge_handle(e, dir);
        const VH from = mesh.from_vertex_handle(hd), to = mesh.to_vertex_handle(hd);
        // A boundary vertex may only slide along its boundary edge, onto another boundary vertex;
        // corners of the boundary stay.
        if (mesh.is_boundary(from) && !mesh.is_boundary(e)) continue;
        if (mesh.status(from).locked()) continue;
        // Likewise a vertex on a feature line slides only along it.
        if (on_feature(mesh, from) && !is_feature(mesh, e)) continue;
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
        // Ends facing opposite ways sit on the two sides of a sheet thinner than `low` (a fin, a
        // flattened tip): merging them would erode the sheet by an edge per round.
        if (OpenMesh::dot(vertex_normal(mesh, from), vertex_normal(mesh, to)) < kRimMaxCos) continue;
        if (bounded && collapse_deviation(mesh, from, to) > max_deviation) continue;
        if (curve && mesh.is_boundary(e)) {
          // The boundary edge that replaces (prev, from) and (from, to) spans both arcs.
          const HH hb = mesh.is_boundary(hd) ? hd : mesh.opposite_halfedge_handle(hd);  // from -> to or to -> from
          const VH other = mesh.from_vertex_handle(hb) == from ? mesh.from_vertex_handle(mesh.prev_halfedge_handle(hb))
                                                                : mesh.to_vertex_handle(mesh.next_halfedge_handle(hb));
          const Vec3 pf = to_vec(mesh.point(from));
          // Twice `high`: a scanned boundary is a staircase whose arc is up to ~1.5 times its chord;
          // the chord test above already bounds the edge, this one only stops zipping.
          if (reference->boundary_arc(to_vec(mesh.point(other)), pf) + reference->boundary_arc(pf, to_vec(mesh.point(to))) >
              2.0 * high)
            continue;
        }
        if (reference && is_feature(mesh, e)) {
          // The feature edge that replaces (other, from) and (from, to) spans both arcs of the line.
          VH ends[2];
          if (feature_neighbours(mesh, from, ends) != 2) continue;
          const VH other = ends[0] == to ? ends[1] : ends[0];
          const Vec3 pf = to_vec(mesh.point(from));
          if (reference->features.arc(to_vec(mesh.point(other)), pf) +
                  reference->features.arc(pf, to_vec(mesh.point(to))) >
              2.0 * high)
            continue;
        }
        if (!best.is_valid() || longest < best_len) best = hd, best_len = longest;
      }
      if (!best.is_valid()) continue;
      collapse_keeping_features(mesh, best);
      ++collapses;
    }
    total += collapses;
    if (collapses == 0) break;
  }
  return total;
}

namespace {

// Would flipping interior edge e keep both new faces well oriented (normals within 60 degrees of
// each other and of the old pair)?
bool flip_keeps_shape(const SurfaceMesh& mesh, EH e) {
  const FlipNormals f = flip_normals(mesh, e);
  if (f.l1 <= 0 || f.l2 <= 0 || f.lo <= 0) return false;
  return !cos_below(f.n1, f.l1, f.n2, f.l2, kRemeshMinCos) && !cos_below(f.n1, f.l1, f.old, f.lo, kRemeshMinCos) &&
         !cos_below(f.n2, f.l2, f.old, f.lo, kRemeshMinCos);
}

// Sum of the two angles opposite interior edge e, minus pi: positive when e is not Delaunay.
double delaunay_excess(const SurfaceMesh& mesh, EH e) {
  double sum = 0;
  for (int s = 0; s < 2; ++s) {
    const HH h = mesh.halfedge_handle(e, s);
    const Point& p = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    sum += angle_between(mesh.point(mesh.from_vertex_handle(h)) - p, mesh.point(mesh.to_vertex_handle(h)) - p);
  }
  return sum - M_PI;
}

}  // namespace

int64_t equalize_valences(SurfaceMesh& mesh, double parity_weight, uint64_t seed, int passes, bool lookahead) {
  // Boundary vertices aim at the valence whose faces would be near-equilateral: one face per 60
  // degrees of the surface angle at the vertex (4 on a straight boundary, more around small holes,
  // where a fixed 4 leaves stretched slivers between boundary vertices).
  std::vector<int8_t> boundary_target(mesh.n_vertices(), 4);
  for (auto v : mesh.vertices()) {
    if (!mesh.is_boundary(v) || mesh.status(v).deleted()) continue;
    double angle = 0;
    for (auto h : mesh.voh_range(v)) {
      if (mesh.is_boundary(h)) continue;
      const Point u = mesh.point(mesh.to_vertex_handle(h)) - mesh.point(v);
      const Point w = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))) - mesh.point(v);
      angle += angle_between(u, w);
    }
    boundary_target[v.idx()] = int8_t(std::clamp(int(std::lround(angle / (M_PI / 3))) + 1, 2, 8));
  }
  // Valences kept current through the flips (a flip takes one from the edge's ends and gives one to
  // its apexes): OpenMesh counts a vertex's ring on every call, which was a third of a remesh's time.
  std::vector<int> valence(mesh.n_vertices(), 0);
  for (auto v : mesh.vertices()) valence[v.idx()] = int(mesh.valence(v));
  auto flip = [&](EH e) {
    const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    --valence[mesh.from_vertex_handle(h0).idx()], --valence[mesh.to_vertex_handle(h0).idx()];
    ++valence[mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)).idx()];
    ++valence[mesh.to_vertex_handle(mesh.next_halfedge_handle(h1)).idx()];
    mesh.flip(e);
  };
  auto energy = [&](VH v, int valence) {
    const bool boundary = mesh.is_boundary(v);
    const double d = valence - (boundary ? boundary_target[v.idx()] : 6);
    return d * d + ((!boundary && (valence & 1)) ? parity_weight : 0.0);
  };
  // Energy change of flipping interior edge e at the current valences, or +inf if the flip would
  // take an endpoint below valence 3 inside (2 on the boundary) or break the mesh.
  auto flip_delta = [&](EH e) {
    if (mesh.is_boundary(e) || is_feature(mesh, e)) return std::numeric_limits<double>::infinity();
    const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    const VH a = mesh.from_vertex_handle(h0), b = mesh.to_vertex_handle(h0);
    const VH c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0));
    const VH d = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
    const int va = valence[a.idx()], vb = valence[b.idx()], vc = valence[c.idx()], vd = valence[d.idx()];
    if (va <= (mesh.is_boundary(a) ? 2 : 3) || vb <= (mesh.is_boundary(b) ? 2 : 3))
      return std::numeric_limits<double>::infinity();
    const double before = energy(a, va) + energy(b, vb) + energy(c, vc) + energy(d, vd);
    const double after = energy(a, va - 1) + energy(b, vb - 1) + energy(c, vc + 1) + energy(d, vd + 1);
    return after - before;
  };
  int64_t total = 0;
  for (int pass = 0; pass < passes; ++pass) {
    int64_t flips = 0;
    const std::vector<int32_t> order = seeded_order(mesh.n_edges(), mix_seed(seed + 7919 * pass));
    for (int32_t i : order) {
      const EH e = mesh.edge_handle(i);
      if (mesh.status(e).deleted() || mesh.is_boundary(e) || is_feature(mesh, e)) continue;
      const double d1 = flip_delta(e);
      // Energy-neutral flips are taken where they make the edge Delaunay: that moves 5-7 pairs
      // towards better-shaped places (and towards each other) instead of leaving them stuck.
      const bool take = d1 < -1e-9 || (lookahead && std::abs(d1) <= 1e-9 && delaunay_excess(mesh, e) > 1e-3);
      if (take) {
        if (!mesh.is_flip_ok(e) || !flip_keeps_shape(mesh, e)) continue;
        flip(e);
        ++flips;
        continue;
      }
      if (!lookahead || !(d1 < 3.0 - 1e-9) || !mesh.is_flip_ok(e) || !flip_keeps_shape(mesh, e)) continue;
      // Two flips in a row whose sum lowers the energy (the first alone does not): flip e, then
      // the best of the four edges of its quad; undo the first if none helps.
      flip(e);
      const HH g0 = mesh.halfedge_handle(e, 0), g1 = mesh.halfedge_handle(e, 1);
      const EH quad[4] = {mesh.edge_handle(mesh.next_halfedge_handle(g0)),
                          mesh.edge_handle(mesh.prev_halfedge_handle(g0)),
                          mesh.edge_handle(mesh.next_halfedge_handle(g1)),
                          mesh.edge_handle(mesh.prev_halfedge_handle(g1))};
      EH best;
      double best_delta = -1e-9 - d1;
      for (const EH q : quad) {
        const double d2 = flip_delta(q);
        if (d2 < best_delta && mesh.is_flip_ok(q) && flip_keeps_shape(mesh, q)) best = q, best_delta = d2;
      }
      if (best.is_valid()) {
        flip(best);
        flips += 2;
      } else {
        flip(e);
      }
    }
    total += flips;
    if (flips == 0) break;
  }
  return total;
}

void project_to_reference(SurfaceMesh& mesh, const ReferenceSurface& reference, const std::vector<Point>* normals,
                          const std::vector<Point>* fallback) {
  ReferenceFaces faces(mesh);
  // Each vertex reads and writes only its own point and hint: the same result on any thread count.
  tbb::parallel_for(0, int(mesh.n_vertices()), [&](int i) {
    const VH v = mesh.vertex_handle(i);
    if (mesh.status(v).deleted() || mesh.status(v).locked()) return;  // corners sit on the input already
    if (on_feature(mesh, v) && !reference.features.empty()) {
      mesh.set_point(v, to_point(reference.features.closest(to_vec(mesh.point(v)))));
      return;
    }
    const bool on_boundary = mesh.is_boundary(v) && !reference.boundary.empty();
    const Point* n = normals && !on_boundary && (*normals)[v.idx()].sqrnorm() > 0 ? &(*normals)[v.idx()] : nullptr;
    if (n) {
      Vec3 q;
      int32_t face = faces[v];
      if (reference.project_facing(to_vec(mesh.point(v)), to_vec(*n), q, face)) mesh.set_point(v, to_point(q));
      else mesh.set_point(v, (*fallback)[v.idx()]);
      faces.set(v, face);
      return;
    }
    if (on_boundary) {
      mesh.set_point(v, to_point(reference.boundary.closest(to_vec(mesh.point(v))).point));
      return;
    }
    const ClosestHit hit = reference.surface.closest(to_vec(mesh.point(v)), faces[v]);
    faces.set(v, hit.primitive);
    mesh.set_point(v, to_point(hit.point));
  });
}

void tangential_relaxation(SurfaceMesh& mesh, const ReferenceSurface& reference, double step, double area_exponent,
                           bool hold_rims) {
  const size_t nv = mesh.n_vertices();
  std::vector<Point> normal;
  const std::vector<double> area = vertex_areas(mesh, &normal);
  std::vector<Point> target(nv), facing(nv, Point(0, 0, 0));
  // Targets are computed from the current points only (a Jacobi step): the same on any thread count.
  tbb::parallel_for(0, int(nv), [&](int i) {
    const VH v = mesh.vertex_handle(i);
    if (mesh.status(v).deleted()) return;
    const Point& p = mesh.point(v);
    target[v.idx()] = p;
    if (mesh.status(v).locked()) return;
    if (on_feature(mesh, v)) {
      // Along its feature line, towards halfway between its two neighbours on the line.
      VH ends[2];
      if (feature_neighbours(mesh, v, ends) == 2 && !reference.features.empty())
        target[v.idx()] = to_point(reference.features.slide_between(to_vec(p), to_vec(mesh.point(ends[0])),
                                                                     to_vec(mesh.point(ends[1])), step));
      return;
    }
    if (mesh.is_boundary(v)) {
      // Along the boundary: towards the midpoint of the two boundary neighbours.
      HH out;
      for (auto h : mesh.voh_range(v))
        if (mesh.is_boundary(h)) out = h;
      if (!out.is_valid()) return;
      // Face-less halfedges run against the faces' boundary edges (the input loops' direction):
      // `out` leads to the neighbour behind v on its loop.
      const VH prev = mesh.to_vertex_handle(out);
      const VH next = mesh.from_vertex_handle(mesh.prev_halfedge_handle(out));
      if (!reference.boundary.empty()) {
        // Slide along the input boundary curve, halfway between the neighbours' places on it, so
        // that boundary vertices never snap onto the same point of the curve.
        const auto cv = reference.locate(to_vec(p)), cn = reference.locate(to_vec(mesh.point(next))),
                   cp = reference.locate(to_vec(mesh.point(prev)));
        if (cv.loop != kNone && cv.loop == cn.loop && cv.loop == cp.loop) {
          // Forward arc to the next neighbour and backward arc to the previous one (the loop runs
          // the way the faces' boundary edges do); consistent when they do not overlap.
          const double fn = reference.forward_arc(cv.loop, cv.s, cn.s);
          const double fp = reference.forward_arc(cv.loop, cp.s, cv.s);
          if (fn + fp <= reference.loop_length(cv.loop) * (1 + 1e-9)) {
            target[v.idx()] = to_point(reference.point_at(cv.loop, cv.s + step * 0.5 * (fn - fp)));
            return;
          }
        }
      }
      const Point q = (mesh.point(next) + mesh.point(prev)) * 0.5;
      target[v.idx()] = p + (q - p) * step;
      return;
    }
    // A vertex on a rim or crease (two of its faces more than 120 degrees apart: the edge of a fin,
    // the tip of a thin part) stays where it is: the neighbour mean lies inside the thin part, and
    // following it erodes the part by about an edge per round.
    if (hold_rims && on_rim(mesh, v)) return;
    Point n = normal[v.idx()];
    const double nl = n.norm();
    if (nl <= 0) return;
    n /= nl;
    Point d;
    if (!tangential_move(mesh, v, area, area_exponent, n, d)) return;
    target[v.idx()] = p + d * step;
    facing[v.idx()] = n;
  });
  // A vertex whose move would land on the far side of a thin sheet stays where it was.
  const std::vector<Point> old = mesh_points(mesh);
  for (auto v : mesh.vertices()) mesh.set_point(v, target[v.idx()]);
  project_to_reference(mesh, reference, &facing, &old);
}

int64_t lock_boundary_corners(SurfaceMesh& mesh, double min_turn_deg, double window) {
  int64_t locked = 0;
  const double cos_limit = pmath::cos(min_turn_deg * M_PI / 180.0);
  std::vector<uint8_t> seen(mesh.n_vertices(), 0);
  for (auto h0 : mesh.halfedges()) {
    if (!mesh.is_boundary(h0) || seen[mesh.from_vertex_handle(h0).idx()]) continue;
    std::vector<VH> loop;
    std::vector<double> arc;  // arc length at each loop vertex
    double perimeter = 0;
    HH h = h0;
    do {
      const VH v = mesh.from_vertex_handle(h);
      seen[v.idx()] = 1;
      loop.push_back(v);
      arc.push_back(perimeter);
      perimeter += mesh.calc_edge_length(mesh.edge_handle(h));
      h = mesh.next_halfedge_handle(h);
    } while (h != h0 && loop.size() <= mesh.n_vertices());
    // A loop only a few target edges long has no corners worth keeping at this scale.
    const size_t n = loop.size();
    if (perimeter < 16.0 * window || n < 6) continue;
    // Turning between the points about `window` behind and ahead along the loop: a scanned,
    // jagged boundary only counts as a corner where it turns at that scale.
    auto at_offset = [&](size_t i, double offset) {
      size_t j = i;
      for (size_t k = 0; k < n; ++k) {
        const size_t next = offset > 0 ? (j + 1) % n : (j + n - 1) % n;
        double d = offset > 0 ? arc[next] - arc[i] : arc[i] - arc[next];
        if (d < 0) d += perimeter;
        j = next;
        if (d >= std::abs(offset)) break;
      }
      return j;
    };
    std::vector<double> turn(n, 0.0);
    for (size_t i = 0; i < n; ++i) {
      const Point& p = mesh.point(loop[i]);
      const Point d_out = mesh.point(loop[at_offset(i, window)]) - p;
      const Point d_in = p - mesh.point(loop[at_offset(i, -window)]);
      const double l = d_out.norm() * d_in.norm();
      turn[i] = l > 0 ? -OpenMesh::dot(d_out, d_in) / l : -1.0;  // larger = sharper (minus cosine)
    }
    for (size_t i = 0; i < n; ++i) {
      if (turn[i] <= -cos_limit) continue;
      // Keep only the sharpest vertex within the window on either side.
      bool best = true;
      for (size_t j = at_offset(i, -window); j != at_offset(i, window) && best; j = (j + 1) % n)
        if (j != i && (turn[j] > turn[i] || (turn[j] == turn[i] && j < i))) best = false;
      if (!best) continue;
      mesh.status(loop[i]).set_locked(true);
      ++locked;
    }
  }
  return locked;
}

namespace {

// Smallest corner angle (radians) of the faces around v if v were at p; -1 if a face would flip
// against its current normal.
double star_min_angle(const SurfaceMesh& mesh, VH v, const Point& p) {
  double worst = M_PI;
  for (auto h : mesh.voh_range(v)) {
    if (mesh.is_boundary(h)) continue;
    const Point& b = mesh.point(mesh.to_vertex_handle(h));
    const Point& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    const Point n_old = triangle_normal(mesh.point(v), b, c), n_new = triangle_normal(p, b, c);
    if (!cos_above(n_old, n_old.norm(), n_new, n_new.norm(), kAngleRepairMinCos)) return -1.0;
    worst = std::min(worst, smallest_corner_angle(p, b, c));
  }
  return worst;
}

// The eight-direction searches of the angle repairs: v's mean edge length and two unit directions
// spanning the tangent plane of `normal` (unit); step(k, fraction) is the move by `fraction` of that
// length in direction k * 45 degrees.
struct TangentSteps {
  Point t1, t2;
  double ring = 0;
  TangentSteps(const SurfaceMesh& mesh, VH v, const Point& normal) {
    const Point& p = mesh.point(v);
    int count = 0;
    for (auto u : mesh.vv_range(v)) ring += (mesh.point(u) - p).norm(), ++count;
    ring /= std::max(count, 1);
    t1 = (std::abs(normal[0]) < 0.9 ? OpenMesh::cross(normal, Point(1, 0, 0))
                                    : OpenMesh::cross(normal, Point(0, 1, 0))).normalized();
    t2 = OpenMesh::cross(normal, t1);
  }
  Point step(int k, double fraction) const {
    const double a = k * M_PI / 4;
    return (t1 * pmath::cos(a) + t2 * pmath::sin(a)) * (fraction * ring);
  }
};

}  // namespace

int64_t even_areas(SurfaceMesh& mesh, const ReferenceSurface& reference, int rounds, double floor_deg,
                   bool hold_rims) {
  const double floor = floor_deg * M_PI / 180.0;
  ReferenceFaces faces(mesh);
  const VertexClasses classes = independent_classes(mesh);
  int64_t moved = 0;
  for (int round = 0; round < rounds; ++round) {
    const std::vector<double> area = vertex_areas(mesh);
    const int64_t moved_now = sweep_by_classes(classes, [&](VH v) {
      if (mesh.status(v).locked() || mesh.is_boundary(v) || on_feature(mesh, v) || (hold_rims && on_rim(mesh, v)))
        return false;
      const Point p = mesh.point(v);
      const Point n = vertex_normal(mesh, v);
      Point d;
      if (n.sqrnorm() == 0 || !tangential_move(mesh, v, area, 1.0, n, d)) return false;
      Vec3 hit;
      int32_t face = faces[v];
      if (!reference.project_facing(to_vec(p + d), to_vec(n), hit, face)) return false;
      faces.set(v, face);
      const Point c = to_point(hit);
      if (star_min_angle(mesh, v, c) < std::min(star_min_angle(mesh, v, p), floor)) return false;
      mesh.set_point(v, c);
      return true;
    });
    moved += moved_now;
    if (moved_now == 0) break;
  }
  return moved;
}

int64_t improve_angles(SurfaceMesh& mesh, const ReferenceSurface& reference, double below_deg, int sweeps,
                       double search_below_deg) {
  const double below = below_deg * M_PI / 180.0;
  ReferenceFaces faces(mesh);
  const VertexClasses classes = independent_classes(mesh);
  int64_t moved = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    // The neighbours' areas as the sweep starts (a vertex reads only its own ring as it moves).
    const std::vector<double> area = vertex_areas(mesh);
    const int64_t moved_now = sweep_by_classes(classes, [&](VH v) {
      if (mesh.status(v).locked()) return false;
      const Point p = mesh.point(v);
      const double now = star_min_angle(mesh, v, p);
      if (now >= below) return false;
      int32_t face = faces[v];
      // The best of a few points from p towards each target, projected on `tree`.
      double best = now;
      Point best_p = p;
      const Point normal = vertex_normal(mesh, v);
      // Candidates go onto the input boundary curve for a boundary vertex, else onto the surface on the
      // side the vertex faces.
      const bool on_line = on_feature(mesh, v);
      const bool on_curve = mesh.is_boundary(v);
      auto try_towards = [&](const Point& q) {
        for (double t : {0.25, 0.5, 0.75, 1.0}) {
          const Point c = p + (q - p) * t;
          Point cp;
          if (on_line) {
            cp = to_point(reference.features.closest(to_vec(c)));
          } else if (on_curve) {
            cp = to_point(reference.boundary.closest(to_vec(c)).point);
          } else {
            Vec3 hit;
            if (!reference.project_facing(to_vec(c), to_vec(normal), hit, face)) continue;  // across a sheet
            cp = to_point(hit);
          }
          const double a = star_min_angle(mesh, v, cp);
          if (a > best + 1e-9) best = a, best_p = cp;
        }
      };
      if (on_line) {
        // Along the feature line only, as on the boundary below.
        VH ends[2];
        if (feature_neighbours(mesh, v, ends) != 2 || reference.features.empty()) return false;
        // Towards halfway, or only a little off centre: uneven spacing bends the subdivided crease
        // (the 4-point rule assumes even spacing; steps of 0.4 towards a neighbour left a 26-vertex
        // rim 2% out of round, 0.15 within 0.7%, with the same angles away from the lines).
        const Point& behind = mesh.point(ends[0]);
        const Point& ahead = mesh.point(ends[1]);
        try_towards((behind + ahead) * 0.5);
        try_towards(p + (behind - p) * 0.15);
        try_towards(p + (ahead - p) * 0.15);
      } else if (mesh.is_boundary(v)) {
        // Along the boundary only: towards the midpoint of the two boundary neighbours.
        if (reference.boundary.empty()) return false;
        HH out;
        for (auto h : mesh.voh_range(v))
          if (mesh.is_boundary(h)) out = h;
        if (!out.is_valid()) return false;
        const Point& behind = mesh.point(mesh.to_vertex_handle(out));
        const Point& ahead = mesh.point(mesh.from_vertex_handle(mesh.prev_halfedge_handle(out)));
        try_towards((behind + ahead) * 0.5);
        // Or a short way towards either neighbour (an obtuse boundary face needs the vertex off centre).
        try_towards(p + (behind - p) * 0.4);
        try_towards(p + (ahead - p) * 0.4);
      } else {
        // Short steps in eight directions of the tangent plane: the mean of the neighbours is not
        // always where the smallest angle grows (an obtuse face next to the boundary).
        // Only below search_below_deg: these moves trade area evenness for angle.
        if (normal.sqrnorm() > 0 && now < search_below_deg * M_PI / 180.0) {
          const TangentSteps steps(mesh, v, normal);
          for (int k = 0; k < 8; ++k) try_towards(p + steps.step(k, 0.4));
        }
        // Towards the plain and the area-weighted mean of the neighbours.
        Point plain(0, 0, 0), weighted(0, 0, 0);
        double n = 0, wsum = 0;
        for (auto u : mesh.vv_range(v)) {
          plain += mesh.point(u), n += 1;
          weighted += mesh.point(u) * area[u.idx()], wsum += area[u.idx()];
        }
        if (n == 0 || wsum <= 0) return false;
        try_towards(plain / n);
        try_towards(weighted / wsum);
      }
      faces.set(v, face);
      if (!(best > now)) return false;
      mesh.set_point(v, best_p);
      return true;
    });
    moved += moved_now;
    if (moved_now == 0) break;
  }
  return moved;
}

namespace {

// Shape energy of the faces around v if v were at p: for every corner angle below kShapeAngle the
// squared shortfall (radians), plus kShapeAreaWeight times the squared log of each face's area over
// `mean_area` (a face of a fifth of the mean costs as much as one of five times it). Infinity if a
// face would flip. Unlike star_min_angle this counts every face, so a move that mends one face beside
// a worse one it cannot mend (one pinned by a feature line) still scores.
constexpr double kShapeAngle = 36.0 * M_PI / 180.0;  // above the 32-degree 1st-percentile floor, with room
constexpr double kShapeAreaWeight = 0.02;  // measured: 0.2 traded the angles away for areas, 0.02 kept both
double star_shape_energy(const SurfaceMesh& mesh, VH v, const Point& p, double mean_area) {
  double energy = 0;
  for (auto h : mesh.voh_range(v)) {
    if (mesh.is_boundary(h)) continue;
    const Point& b = mesh.point(mesh.to_vertex_handle(h));
    const Point& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    const Point n_old = triangle_normal(mesh.point(v), b, c), n_new = triangle_normal(p, b, c);
    if (!cos_above(n_old, n_old.norm(), n_new, n_new.norm(), kAngleRepairMinCos))
      return std::numeric_limits<double>::infinity();
    const Point* q[3] = {&p, &b, &c};
    for (int i = 0; i < 3; ++i) {
      const double angle = angle_between(*q[(i + 1) % 3] - *q[i], *q[(i + 2) % 3] - *q[i]);
      if (angle < kShapeAngle) energy += (kShapeAngle - angle) * (kShapeAngle - angle);
    }
    const double area = pmath::log(std::max(0.5 * n_new.norm() / mean_area, 1e-12));
    energy += kShapeAreaWeight * area * area;
  }
  return energy;
}

}  // namespace

int64_t shape_near_lines(SurfaceMesh& mesh, const ReferenceSurface& reference, int rings, int sweeps,
                         double floor_deg) {
  // Vertices within `rings` rings of a feature vertex (feature vertices themselves excluded).
  std::vector<int> ring(mesh.n_vertices(), -1);
  std::vector<VH> front;
  for (auto v : mesh.vertices())
    if (on_feature(mesh, v)) ring[v.idx()] = 0, front.push_back(v);
  if (front.empty() || mesh.n_faces() == 0) return 0;
  std::vector<VH> near;
  for (int k = 1; k <= rings; ++k) {
    std::vector<VH> next;
    for (VH v : front)
      for (auto u : mesh.vv_range(v))
        if (ring[u.idx()] < 0) ring[u.idx()] = k, next.push_back(u), near.push_back(u);
    front = std::move(next);
  }
  double total_area = 0;
  for (auto f : mesh.faces()) total_area += mesh.calc_face_area(f);
  const double mean_area = total_area / double(mesh.n_faces());
  const double floor = floor_deg * M_PI / 180.0;
  int64_t moved = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    int64_t moved_now = 0;
    for (VH v : near) {
      if (mesh.status(v).locked() || mesh.is_boundary(v)) continue;
      const Point p = mesh.point(v);
      const Point normal = vertex_normal(mesh, v);
      if (normal.sqrnorm() == 0) continue;
      const double now = star_shape_energy(mesh, v, p, mean_area);
      if (now == 0) continue;
      const double now_min = star_min_angle(mesh, v, p);
      const TangentSteps steps(mesh, v, normal);
      Point mean(0, 0, 0);
      int count = 0;
      for (auto u : mesh.vv_range(v)) mean += mesh.point(u), ++count;
      double best = now;
      Point best_p = p;
      auto consider = [&](const Point& c) {
        Vec3 hit;
        if (!reference.project_facing(to_vec(c), to_vec(normal), hit)) return;  // across a sheet
        const Point cp = to_point(hit);
        const double e = star_shape_energy(mesh, v, cp, mean_area);
        if (e < best - 1e-12 && star_min_angle(mesh, v, cp) >= std::min(now_min, floor)) best = e, best_p = cp;
      };
      consider(mean / std::max(count, 1));
      for (double fraction : {0.05, 0.15, 0.3})
        for (int k = 0; k < 8; ++k) consider(p + steps.step(k, fraction));
      if (best < now) {
        mesh.set_point(v, best_p);
        ++moved_now;
      }
    }
    moved += moved_now;
    if (moved_now == 0) break;
  }
  return moved;
}

int64_t fit_missed_features(SurfaceMesh& mesh, const std::vector<Vec3>& reference_points,
                            const ReferenceSurface& reference, double threshold, int iterations, double min_angle_deg) {
  const double floor_angle = min_angle_deg * M_PI / 180.0;
  int64_t pulled = 0;
  const size_t stride = std::max<size_t>(1, reference_points.size() / 40000);  // bound the cost
  const VertexClasses classes = independent_classes(mesh);
  for (int it = 0; it < iterations; ++it) {
    std::vector<Vec3> positions;
    std::vector<Triangle> faces;
    from_surface_mesh(mesh, positions, faces);
    const ClosestPointTree tree(positions, faces);
    std::vector<Point> shift(mesh.n_vertices(), Point(0, 0, 0));
    std::vector<double> weight(mesh.n_vertices(), 0.0);
    // The queries in parallel, their pulls summed in input order (the same sums on any thread count).
    const size_t queries = (reference_points.size() + stride - 1) / stride;
    std::vector<ClosestHit> hits(queries);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, queries, 512), [&](const tbb::blocked_range<size_t>& r) {
      int32_t hint = kNone;
      for (size_t k = r.begin(); k != r.end(); ++k) hint = (hits[k] = tree.closest(reference_points[k * stride], hint)).primitive;
    });
    int64_t far = 0;
    for (size_t k = 0; k < queries; ++k) {
      const Vec3& q = reference_points[k * stride];
      const ClosestHit& hit = hits[k];
      const double d = std::sqrt(hit.distance2);
      if (d <= threshold) continue;
      ++far;
      // The missed point pulls the corners of its closest face, more the farther it is.
      const double w = d / threshold - 1.0;
      for (int32_t v : faces[hit.primitive]) {
        const Vec3& p = positions[v];
        shift[v] += Point(q[0] - p[0], q[1] - p[1], q[2] - p[2]) * w;
        weight[v] += w;
      }
    }
    if (far == 0) break;
    pulled += sweep_by_classes(classes, [&](VH v) {
      if (weight[v.idx()] <= 0 || mesh.status(v).locked() || mesh.is_boundary(v) || on_feature(mesh, v)) return false;
      const Point target = mesh.point(v) + shift[v.idx()] * (0.5 / weight[v.idx()]);
      Vec3 r;
      if (!reference.project_facing(to_vec(target), to_vec(vertex_normal(mesh, v)), r)) return false;  // across a sheet
      const Point moved(r[0], r[1], r[2]);
      // Never fold a face or make a thin one to reach a feature.
      const double now = star_min_angle(mesh, v, mesh.point(v));
      const double then = star_min_angle(mesh, v, moved);
      if (then < std::min(now, floor_angle)) return false;
      mesh.set_point(v, moved);
      return true;
    });
    improve_angles(mesh, reference, 30.0, 2);  // let the neighbours follow without thin faces
  }
  return pulled;
}

int64_t remove_slivers(SurfaceMesh& mesh, double below_deg, int sweeps, bool lines_only) {
  const double below = below_deg * M_PI / 180.0;
  int64_t fixed = 0, collapsed = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    int64_t now = 0;
    for (auto f : mesh.faces()) {
      if (mesh.status(f).deleted()) continue;
      HH h = mesh.halfedge_handle(f);
      if (lines_only && !(on_feature(mesh, mesh.from_vertex_handle(h)) && on_feature(mesh, mesh.to_vertex_handle(h)) &&
                          on_feature(mesh, mesh.to_vertex_handle(mesh.next_halfedge_handle(h)))))
        continue;
      const Point &a = mesh.point(mesh.from_vertex_handle(h)), &b = mesh.point(mesh.to_vertex_handle(h)),
                  &c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
      const double worst = smallest_corner_angle(a, b, c);
      if (worst >= below) continue;
      // The longest edge is opposite the widest angle: flipping it splits that angle, which is what
      // a sliver between three nearly collinear (often boundary) vertices needs.
      HH longest = h;
      for (HH g : {mesh.next_halfedge_handle(h), mesh.prev_halfedge_handle(h)})
        if (mesh.calc_edge_sqr_length(g) > mesh.calc_edge_sqr_length(longest)) longest = g;
      const EH e = mesh.edge_handle(longest);
      const VH apex = mesh.to_vertex_handle(mesh.next_halfedge_handle(longest));
      if (mesh.valence(apex) == 2 && !mesh.status(apex).locked() && !on_feature(mesh, apex)) {
        // An ear (a boundary vertex in this face only): no flip splits its angle, so it goes
        // (collapsed onto a boundary neighbour), and the longest edge becomes the boundary.
        const HH in = mesh.prev_halfedge_handle(longest);  // apex -> from(longest)
        if (mesh.is_collapse_ok(in)) {
          collapse_keeping_features(mesh, in);
          ++now, ++collapsed;
        }
        continue;
      }
      if (mesh.is_boundary(e) || is_feature(mesh, e) || !mesh.is_flip_ok(e)) continue;
      const HH o = mesh.opposite_halfedge_handle(longest);
      const VH p = mesh.from_vertex_handle(longest), q = mesh.to_vertex_handle(longest);
      const VH r = mesh.to_vertex_handle(mesh.next_halfedge_handle(longest));
      const VH s = mesh.to_vertex_handle(mesh.next_halfedge_handle(o));
      if (mesh.valence(p) <= 3 || mesh.valence(q) <= 3) continue;
      const Point &pp = mesh.point(p), &pq = mesh.point(q), &pr = mesh.point(r), &ps = mesh.point(s);
      const double before = std::min(worst, smallest_corner_angle(pq, pp, ps));
      const double after = std::min(smallest_corner_angle(pp, ps, pr), smallest_corner_angle(ps, pq, pr));
      if (after <= before + 1e-9) continue;
      // The new faces (p, s, r) and (s, q, r) must face the way the old pair did.
      const Point n_old = triangle_normal(pp, pq, pr) + triangle_normal(pq, pp, ps);
      if (OpenMesh::dot(triangle_normal(pp, ps, pr), n_old) <= 0 || OpenMesh::dot(triangle_normal(ps, pq, pr), n_old) <= 0) continue;
      mesh.flip(e);
      ++now;
    }
    fixed += now;
    if (now == 0) break;
  }
  if (collapsed > 0) mesh.garbage_collection();
  return fixed;
}

int64_t count_odd_interior(const SurfaceMesh& mesh) {
  int64_t odd = 0;
  for (auto v : mesh.vertices())
    if (!mesh.is_boundary(v) && (mesh.valence(v) & 1)) ++odd;
  return odd;
}

}  // namespace surfsynth
