#include "surfsynth/hierarchy/subdivide.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {
namespace {

inline int32_t next_he(int32_t h) { return 3 * (h / 3) + (h % 3 + 1) % 3; }
inline int32_t prev_he(int32_t h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }
inline int32_t twin_he(const Level& L, int32_t h) { return L.twins[h / 3][h % 3]; }
inline int32_t from_v(const Level& L, int32_t h) { return L.faces[h / 3][h % 3]; }
inline int32_t to_v(const Level& L, int32_t h) { return L.faces[h / 3][(h % 3 + 1) % 3]; }

// Neighbours of v in ccw order, starting at the endpoint of outgoing halfedge `start`. For a
// boundary vertex `start` must be its outgoing boundary halfedge (then the ring runs from one
// boundary neighbour to the other).
std::vector<int32_t> ring_from(const Level& L, int32_t start) {
  std::vector<int32_t> ring;
  int32_t h = start;
  for (int guard = 0; guard < 1 << 20; ++guard) {
    ring.push_back(to_v(L, h));
    const int32_t p = prev_he(h);  // (x -> v)
    const int32_t t = twin_he(L, p);
    if (t == kNone) {
      ring.push_back(from_v(L, p));  // the other boundary neighbour
      return ring;
    }
    h = t;
    if (h == start) return ring;
  }
  throw InternalError("vertex ring does not close");
}

// The outgoing boundary halfedge of a boundary vertex v, found by rotating cw from h.
int32_t boundary_start(const Level& L, int32_t h) {
  for (int guard = 0; guard < 1 << 20; ++guard) {
    const int32_t t = twin_he(L, h);
    if (t == kNone) return h;
    h = next_he(t);  // cw rotation
  }
  throw InternalError("boundary vertex has no boundary halfedge");
}

// Stencil weights s_j of an interior vertex of valence K (§4.3; docs/design.md "Surface side:
// butterfly subdivision").
double stencil_weight(int K, int j) {
  if (K == 3) return j == 0 ? 5.0 / 12.0 : -1.0 / 12.0;
  if (K == 4) return j == 0 ? 3.0 / 8.0 : (j == 2 ? -1.0 / 8.0 : 0.0);
  const double t = 2.0 * M_PI * j / K;
  return (0.25 + pmath::cos(t) + 0.5 * pmath::cos(2.0 * t)) / K;
}

struct Accumulator {
  Vec3 p{0, 0, 0};
  void add(double w, const Vec3& q) {
    for (int c = 0; c < 3; ++c) p[c] += w * q[c];
  }
};

// K-stencil of interior vertex v (h = outgoing halfedge v -> other endpoint).
Vec3 extraordinary_point(const Level& L, int32_t h) {
  const int32_t v = from_v(L, h);
  const std::vector<int32_t> ring = ring_from(L, h);
  const int K = int(ring.size());
  Accumulator acc;
  acc.add(0.75, L.positions[v]);
  for (int j = 0; j < K; ++j) acc.add(stencil_weight(K, j), L.positions[ring[j]]);
  return acc.p;
}

// Feature lines of a level, per vertex: how many crease edges it has and up to two of their other ends.
struct Creases {
  std::vector<uint8_t> count;
  std::vector<std::array<int32_t, 2>> ends;
  explicit Creases(const Level& L) {
    if (!L.has_creases()) return;
    count.assign(L.positions.size(), 0);
    ends.assign(L.positions.size(), {kNone, kNone});
    for (int32_t h = 0; h < 3 * L.face_count(); ++h) {
      const int32_t t = twin_he(L, h);
      if (!L.creases[h / 3][h % 3] || t == kNone || t < h) continue;
      for (const auto& [v, w] : {std::pair{from_v(L, h), to_v(L, h)}, std::pair{to_v(L, h), from_v(L, h)}}) {
        if (count[v] < 2) ends[v][count[v]] = w;
        count[v] = uint8_t(std::min(count[v] + 1, 255));
      }
    }
  }
  bool on_crease(int32_t v) const { return !count.empty() && count[v] > 0; }
  // The neighbour of v along its line beyond `from`, or kNone where the line ends (a corner).
  int32_t beyond(const Level& L, int32_t v, int32_t from) const {
    if (count[v] != 2 || (!L.corner_vertices.empty() && L.corner_vertices[v])) return kNone;
    return ends[v][0] == from ? ends[v][1] : ends[v][0];
  }
};

// Is halfedge h's edge a cut for the stencils: the boundary, or a crease?
inline bool cut(const Level& L, int32_t h) {
  return twin_he(L, h) == kNone || (L.has_creases() && L.creases[h / 3][h % 3]);
}

// Wing vertex across the edge of halfedge `h` (whose face holds apex `z`): the apex on the other
// side, or the parallelogram reflection x + y - z when that side is the boundary or a crease.
Vec3 wing(const Level& L, int32_t h) {
  const int32_t t = twin_he(L, h);
  if (!cut(L, h)) return L.positions[to_v(L, next_he(t))];
  const Vec3 &x = L.positions[from_v(L, h)], &y = L.positions[to_v(L, h)], &z = L.positions[to_v(L, next_he(h))];
  return {x[0] + y[0] - z[0], x[1] + y[1] - z[1], x[2] + y[2] - z[2]};
}

// The 4-point rule for the point between p0 and p1 of a curve q0, p0, p1, q1: Dyn, Levin and
// Gregory's weights (-1, 9, 9, -1) / 16 (they reproduce cubics on even spacing), or with `chordal` the
// cubic through the four at chord-length parameters evaluated halfway between p0 and p1, which is the
// same on even spacing. Feature lines take the chordal rule: their vertices are spaced unevenly (a
// remeshed rim's edges differ up to 3x), and there the uniform weights bent a cylinder's rim 1.3% off
// round where the chordal ones keep it within 0.25%. The weights sum to 1 either way (straight lines
// stay straight).
Vec3 four_point(const Vec3& q0, const Vec3& p0, const Vec3& p1, const Vec3& q1, bool chordal) {
  double w[4] = {-1.0 / 16.0, 9.0 / 16.0, 9.0 / 16.0, -1.0 / 16.0};  // for q0, p0, p1, q1
  if (chordal) {
    const double d0 = length(sub(p0, q0)), d1 = length(sub(p1, p0)), d2 = length(sub(q1, p1));
    if (d1 > 0 && d0 > 1e-9 * d1 && d2 > 1e-9 * d1) {
      const double t[4] = {-d0, 0.0, d1, d1 + d2}, at = 0.5 * d1;
      for (int i = 0; i < 4; ++i) {
        w[i] = 1.0;
        for (int j = 0; j < 4; ++j)
          if (j != i) w[i] *= (at - t[j]) / (t[i] - t[j]);
      }
    }
  }
  // The inner pair first, the order the uniform rule has always summed in (boundaries keep their bits).
  Accumulator acc;
  acc.add(w[1], p0);
  acc.add(w[2], p1);
  acc.add(w[0], q0);
  acc.add(w[3], q1);
  return acc.p;
}

// `valence`: interior valence per vertex (faces around it), or null to count rings on the fly.
Vec3 butterfly_point_impl(const Level& L, int32_t f, int e, const std::vector<int32_t>* valence,
                          const Creases& creases) {
  const int32_t h = 3 * f + e;
  const int32_t a0 = from_v(L, h), a1 = to_v(L, h);
  const int32_t t = twin_he(L, h);
  if (t != kNone && L.has_creases() && L.creases[f][e]) {
    // 4-point rule along the feature line; past a corner the line is extended straight.
    const int32_t before = creases.beyond(L, a0, a1), after = creases.beyond(L, a1, a0);
    const Vec3 &p0 = L.positions[a0], &p1 = L.positions[a1];
    const Vec3 q0 = before != kNone ? L.positions[before] : Vec3{2 * p0[0] - p1[0], 2 * p0[1] - p1[1], 2 * p0[2] - p1[2]};
    const Vec3 q1 = after != kNone ? L.positions[after] : Vec3{2 * p1[0] - p0[0], 2 * p1[1] - p0[1], 2 * p1[2] - p0[2]};
    return four_point(q0, p0, p1, q1, /*chordal=*/true);
  }
  if (t == kNone) {
    // 4-point rule along the boundary; h is the outgoing boundary halfedge of a0.
    const std::vector<int32_t> r0 = ring_from(L, h);
    const std::vector<int32_t> r1 = ring_from(L, boundary_start(L, next_he(h)));
    const int32_t before = r0.back(), after = r1.front();
    return four_point(L.positions[before], L.positions[a0], L.positions[a1], L.positions[after],
                      /*chordal=*/false);
  }
  // Valences: count the ring of each endpoint (boundary vertices are never "extraordinary" here).
  auto valence_if_interior = [&](int32_t out) -> int {
    const int32_t v = from_v(L, out);
    if (L.boundary_vertices[v] || creases.on_crease(v)) return -1;
    return valence ? (*valence)[v] : int(ring_from(L, out).size());
  };
  const int k0 = valence_if_interior(h), k1 = valence_if_interior(t);
  const bool x0 = k0 > 0 && k0 != 6, x1 = k1 > 0 && k1 != 6;
  if (x0 && x1) {
    const Vec3 p = extraordinary_point(L, h), q = extraordinary_point(L, t);
    return {0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])};
  }
  if (x0) return extraordinary_point(L, h);
  if (x1) return extraordinary_point(L, t);
  // 8-point butterfly.
  const int32_t b0 = to_v(L, next_he(h)), b1 = to_v(L, next_he(t));
  Accumulator acc;
  acc.add(0.5, L.positions[a0]);
  acc.add(0.5, L.positions[a1]);
  acc.add(0.125, L.positions[b0]);
  acc.add(0.125, L.positions[b1]);
  for (int32_t side : {next_he(h), prev_he(h), next_he(t), prev_he(t)}) acc.add(-0.0625, wing(L, side));
  return acc.p;
}

}  // namespace

Vec3 butterfly_point(const Level& level, int32_t f, int e) {
  return butterfly_point_impl(level, f, e, nullptr, Creases(level));
}

Level subdivide_butterfly(Level& parent) {
  const int32_t nf = parent.face_count(), nv = parent.vertex_count();
  SURFSYNTH_CHECK(parent.twins.size() == size_t(nf) && parent.boundary_vertices.size() == size_t(nv),
                  "subdivide_butterfly needs a completed level");
  SURFSYNTH_CHECK(int64_t(nf) * 4 < INT32_MAX, "subdivided level would exceed 2^31 faces");
  // One new vertex per edge, numbered in order of the edge's lower halfedge id.
  std::vector<int32_t> edge_vertex(size_t(3) * nf, kNone);
  int32_t next = nv;
  for (int32_t h = 0; h < 3 * nf; ++h) {
    const int32_t t = parent.twins[h / 3][h % 3];
    if (t == kNone || t > h) {
      edge_vertex[h] = next++;
      if (t != kNone) edge_vertex[t] = edge_vertex[h];
    }
  }
  std::vector<int32_t> valence(nv, 0);  // interior vertices: one edge per incident face
  for (const Triangle& t : parent.faces)
    for (int32_t v : t) ++valence[v];
  const Creases creases(parent);
  Level child;
  child.positions.resize(next);
  std::copy(parent.positions.begin(), parent.positions.end(), child.positions.begin());  // bit for bit
  for (int32_t h = 0; h < 3 * nf; ++h) {
    const int32_t t = parent.twins[h / 3][h % 3];
    if (t == kNone || t > h) child.positions[edge_vertex[h]] = butterfly_point_impl(parent, h / 3, h % 3, &valence, creases);
  }
  child.faces.resize(size_t(4) * nf);
  child.parents.resize(size_t(4) * nf);
  parent.children.resize(nf);
  for (int32_t f = 0; f < nf; ++f) {
    const Triangle& v = parent.faces[f];
    const int32_t m0 = edge_vertex[3 * f], m1 = edge_vertex[3 * f + 1], m2 = edge_vertex[3 * f + 2];
    child.faces[4 * f + kCentre] = {m0, m1, m2};
    child.faces[4 * f + kCornerAtV0] = {v[0], m0, m2};
    child.faces[4 * f + kCornerAtV1] = {v[1], m1, m0};
    child.faces[4 * f + kCornerAtV2] = {v[2], m2, m1};
    for (int s = 0; s < 4; ++s) child.parents[4 * f + s] = f;
    parent.children[f] = {4 * f + kCentre, 4 * f + kCornerAtV0, 4 * f + kCornerAtV1, 4 * f + kCornerAtV2};
  }
  if (parent.has_creases()) {
    // Parent edge e of face f is split into local edge 0 of corner child 1 + e and local edge 2 of
    // corner child 1 + (e + 1) % 3.
    child.creases.assign(child.faces.size(), {0, 0, 0});
    for (int32_t f = 0; f < nf; ++f)
      for (int e = 0; e < 3; ++e)
        if (parent.creases[f][e]) {
          child.creases[4 * f + 1 + e][0] = 1;
          child.creases[4 * f + 1 + (e + 1) % 3][2] = 1;
        }
    child.corner_vertices.assign(child.positions.size(), 0);
    if (!parent.corner_vertices.empty())
      std::copy(parent.corner_vertices.begin(), parent.corner_vertices.end(), child.corner_vertices.begin());
  }
  complete_level(child);
  if (parent.has_parity()) inherit_parity(parent, child);
  return child;
}

}  // namespace surfsynth
