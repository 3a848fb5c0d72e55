#include "surfsynth/mesh/mesh_input.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "surfsynth/base/disjoint_sets.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {
namespace {

std::string face_str(size_t f) { return "face " + std::to_string(f); }

}  // namespace

bool degenerate_triangle(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 u = sub(q, p), w = sub(r, p), n = cross(u, w);
  const double n2 = dot(n, n), uu = dot(u, u), ww = dot(w, w);
  // |u x w| = |u||w| sin(angle); written as !(>) so that NaN counts as degenerate.
  return !(n2 > 1e-24 * uu * ww);
}

void check_references(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces) {
  if (vertices.empty() || faces.empty())
    throw InputError("empty mesh: " + std::to_string(vertices.size()) + " vertices and " +
                     std::to_string(faces.size()) + " faces");
  const int64_t nv = static_cast<int64_t>(vertices.size());
  const size_t nf = faces.size();
  if (nv > INT32_MAX || nf > size_t(INT32_MAX) / 4)
    throw InputError("mesh too large: " + std::to_string(nv) + " vertices, " + std::to_string(nf) + " faces");

  for (size_t f = 0; f < nf; ++f) {
    const Triangle& t = faces[f];
    for (int i = 0; i < 3; ++i)
      if (t[i] < 0 || t[i] >= nv)
        throw InputError(face_str(f) + " refers to vertex " + std::to_string(t[i]) + ", outside 0.." +
                         std::to_string(nv - 1));
  }
  for (size_t f = 0; f < nf; ++f)
    for (int32_t v : faces[f])
      for (double c : vertices[v])
        if (!std::isfinite(c))
          throw InputError("vertex " + std::to_string(v) + " (used by " + face_str(f) +
                           ") has a NaN or infinite coordinate");
}

namespace {

// Each face has three distinct vertices, an area, and vertices no other face has all three of.
void check_faces(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces) {
  const size_t nf = faces.size();
  for (size_t f = 0; f < nf; ++f) {
    const Triangle& t = faces[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InputError(face_str(f) + " repeats a vertex index (" + std::to_string(t[0]) + ", " +
                       std::to_string(t[1]) + ", " + std::to_string(t[2]) + ")");
  }
  for (size_t f = 0; f < nf; ++f)
    if (degenerate_triangle(vertices[faces[f][0]], vertices[faces[f][1]], vertices[faces[f][2]]))
      throw InputError(face_str(f) + " has zero area (degenerate triangle)");
  std::vector<std::pair<std::array<int32_t, 3>, int32_t>> sorted(nf);
  for (size_t f = 0; f < nf; ++f) {
    std::array<int32_t, 3> t = faces[f];
    std::sort(t.begin(), t.end());
    sorted[f] = {t, static_cast<int32_t>(f)};
  }
  std::sort(sorted.begin(), sorted.end());
  int32_t first = -1, other = -1;
  for (size_t i = 1; i < nf; ++i)
    if (sorted[i].first == sorted[i - 1].first && (first < 0 || sorted[i].second < first))
      first = sorted[i].second, other = sorted[i - 1].second;
  if (first >= 0)
    throw InputError(face_str(first) + " uses the same three vertices as face " + std::to_string(other) +
                     " (duplicate face)");
}

// The twin of every halfedge (3 * face + local edge), -1 on the boundary; throws on an edge of three
// or more faces.
std::vector<int32_t> manifold_twins(const std::vector<Triangle>& faces) {
  const size_t nf = faces.size();
  // Edges: pair up halfedges by undirected edge.
  const std::vector<HalfedgeKey> halves = sorted_halfedges(faces);
  std::vector<int32_t> twin(3 * nf, -1);
  int32_t worst = -1;
  uint64_t worst_key = 0;
  size_t worst_count = 0;
  for (size_t i = 0; i < halves.size();) {
    size_t j = i;
    while (j < halves.size() && halves[j].key == halves[i].key) ++j;
    if (j - i > 2) {
      const int32_t third = halves[i + 2].id / 3;  // the face that made the edge non-manifold
      if (worst < 0 || third < worst) worst = third, worst_key = halves[i].key, worst_count = j - i;
    } else if (j - i == 2) {
      twin[halves[i].id] = halves[i + 1].id;
      twin[halves[i + 1].id] = halves[i].id;
    }
    i = j;
  }
  if (worst >= 0)
    throw InputError(face_str(worst) + " is the third face on edge (" + std::to_string(worst_key >> 32) +
                     ", " + std::to_string(worst_key & 0xffffffffu) + "), which " +
                     std::to_string(worst_count) + " faces share (non-manifold edge)");
  return twin;
}

// Throws when the faces around a vertex form more than one fan.
void check_vertex_fans(const std::vector<Triangle>& faces, const std::vector<int32_t>& twin, int64_t nv) {
  const size_t nf = faces.size();
  // Non-manifold vertices: unite the corners of a vertex across shared edges; one fan = one set.
  DisjointSets corners(3 * nf);
  for (size_t h = 0; h < 3 * nf; ++h) {
    const int32_t t = twin[h];
    if (t < 0 || t < int32_t(h)) continue;
    const int32_t f = int32_t(h) / 3, e = int32_t(h) % 3, g = t / 3, l = t % 3;
    // Both corners of the edge in f and in g, matched by vertex id.
    for (int a = 0; a < 2; ++a) {
      const int32_t v = faces[f][(e + a) % 3];
      const int32_t cf = 3 * f + (e + a) % 3;
      const int32_t cg = faces[g][l] == v ? 3 * g + l : 3 * g + (l + 1) % 3;
      corners.unite(cf, cg);
    }
  }
  // A set's root is its smallest corner id, so scanning corners in order meets each fan's root
  // first: every root seen is one fan of its vertex.
  std::vector<int32_t> fans(nv, 0);
  int32_t worst_face = -1, worst_vertex = -1;
  for (size_t c = 0; c < 3 * nf; ++c) {
    if (corners.find(int32_t(c)) != int32_t(c)) continue;
    const int32_t v = faces[c / 3][c % 3];
    if (++fans[v] == 2 && worst_face < 0) worst_face = int32_t(c / 3), worst_vertex = v;
  }
  if (worst_vertex >= 0)
    throw InputError(face_str(worst_face) + " touches vertex " + std::to_string(worst_vertex) +
                     " in a separate fan: the faces around that vertex form " +
                     std::to_string(fans[worst_vertex]) + " fans (non-manifold vertex)");
}

// Per face 1 when it must be flipped to agree with its component's first face; throws when a
// component cannot be oriented. `flipped` and `components_repaired` count what was flipped.
std::vector<int8_t> orientation_flips(const std::vector<Triangle>& faces, const std::vector<int32_t>& twin,
                                      size_t& flipped, size_t& components_repaired) {
  const size_t nf = faces.size();
  // Orientation: BFS per component from its lowest-index face; flip faces that disagree.
  std::vector<int8_t> flip(nf, -1);
  flipped = 0, components_repaired = 0;
  for (size_t root = 0; root < nf; ++root) {
    if (flip[root] >= 0) continue;
    flip[root] = 0;
    size_t flipped_here = 0;
    std::queue<int32_t> queue;
    queue.push(int32_t(root));
    while (!queue.empty()) {
      const int32_t f = queue.front();
      queue.pop();
      for (int e = 0; e < 3; ++e) {
        const int32_t t = twin[3 * f + e];
        if (t < 0) continue;
        const int32_t g = t / 3, l = t % 3;
        // Consistent neighbours traverse the shared edge in opposite directions.
        const bool same_direction = faces[g][l] == faces[f][e];
        const int8_t want = int8_t(flip[f] ^ (same_direction ? 1 : 0));
        if (flip[g] < 0) {
          flip[g] = want;
          if (want) ++flipped_here;
          queue.push(g);
        } else if (flip[g] != want) {
          throw InputError(face_str(std::max<size_t>(f, g)) + " cannot be oriented consistently with face " +
                           std::to_string(std::min<size_t>(f, g)) +
                           ": its component (first face " + std::to_string(root) + ") is non-orientable");
        }
      }
    }
    if (flipped_here) ++components_repaired, flipped += flipped_here;
  }
  return flip;
}

}  // namespace

InputMesh validate_mesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces) {
  check_references(vertices, faces);
  const int64_t nv = static_cast<int64_t>(vertices.size());
  const size_t nf = faces.size();
  check_faces(vertices, faces);
  const std::vector<int32_t> twin = manifold_twins(faces);
  check_vertex_fans(faces, twin, nv);
  size_t flipped = 0, components_repaired = 0;
  const std::vector<int8_t> flip = orientation_flips(faces, twin, flipped, components_repaired);
  std::vector<Triangle> out_faces = faces;
  InputMesh out;
  for (size_t f = 0; f < nf; ++f)
    if (flip[f] == 1) std::swap(out_faces[f][1], out_faces[f][2]);
  if (flipped)
    out.notes.push_back("flipped " + std::to_string(flipped) + " faces in " + std::to_string(components_repaired) +
                        " component(s) to agree with the first face of their component");

  // Compact: keep referenced vertices in their input order.
  std::vector<int32_t> new_index(nv, -1);
  for (const Triangle& t : faces)
    for (int32_t v : t) new_index[v] = 0;
  for (int64_t v = 0; v < nv; ++v)
    if (new_index[v] == 0) {
      new_index[v] = int32_t(out.positions.size());
      out.positions.push_back(vertices[v]);
      out.input_vertex.push_back(int32_t(v));
    }
  if (out.positions.size() < size_t(nv))
    out.notes.push_back("ignored " + std::to_string(nv - int64_t(out.positions.size())) +
                        " unreferenced vertices");
  for (Triangle& t : out_faces)
    for (int32_t& v : t) v = new_index[v];
  out.faces = std::move(out_faces);
  return out;
}

}  // namespace surfsynth
