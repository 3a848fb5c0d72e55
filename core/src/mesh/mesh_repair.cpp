#include "surfsynth/mesh/mesh_repair.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include "surfsynth/base/disjoint_sets.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {
namespace {

std::string count_of(int64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Each referenced vertex's representative: the first vertex (in index order) within `tolerance` of
// it, found through a grid of cells `tolerance` wide (a vertex's match is in its cell or a neighbour).
std::vector<int32_t> weld(const std::vector<Vec3>& vertices, const std::vector<uint8_t>& used, double tolerance) {
  std::vector<int32_t> rep(vertices.size());
  for (size_t v = 0; v < vertices.size(); ++v) rep[v] = int32_t(v);
  if (!(tolerance > 0)) return rep;
  auto cell = [&](double x) { return int64_t(std::floor(x / tolerance)); };
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return uint64_t(x) * 73856093u ^ uint64_t(y) * 19349663u ^ uint64_t(z) * 83492791u;
  };
  std::unordered_multimap<uint64_t, int32_t> grid;
  grid.reserve(vertices.size());
  const double tolerance2 = tolerance * tolerance;
  for (size_t v = 0; v < vertices.size(); ++v) {
    if (!used[v]) continue;
    const Vec3& p = vertices[v];
    const int64_t cx = cell(p[0]), cy = cell(p[1]), cz = cell(p[2]);
    int32_t match = -1;
    for (int64_t dx = -1; dx <= 1 && match < 0; ++dx)
      for (int64_t dy = -1; dy <= 1 && match < 0; ++dy)
        for (int64_t dz = -1; dz <= 1 && match < 0; ++dz) {
          const auto range = grid.equal_range(key(cx + dx, cy + dy, cz + dz));
          for (auto it = range.first; it != range.second; ++it) {
            const Vec3 d = sub(vertices[it->second], p);
            if (dot(d, d) <= tolerance2 && (match < 0 || it->second < match)) match = it->second;
          }
        }
    if (match >= 0) {
      rep[v] = match;
    } else {
      grid.emplace(key(cx, cy, cz), int32_t(v));
    }
  }
  return rep;
}

// The faces on the welded vertices: those that lost a corner or their area, and repeats, are dropped
// (counted in r). kept_input: each kept face's index in the caller's faces.
void keep_good_faces(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                     const std::vector<int32_t>& rep, MeshRepairs& r, std::vector<Triangle>& kept,
                     std::vector<int32_t>& kept_input) {
  const size_t nf = faces.size();
  std::vector<std::pair<std::array<int32_t, 3>, int32_t>> keys;
  for (size_t f = 0; f < nf; ++f) {
    const Triangle t{rep[faces[f][0]], rep[faces[f][1]], rep[faces[f][2]]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++r.collapsed_faces;
      continue;
    }
    if (degenerate_triangle(vertices[t[0]], vertices[t[1]], vertices[t[2]])) {
      ++r.degenerate_faces;
      continue;
    }
    std::array<int32_t, 3> sorted = t;
    std::sort(sorted.begin(), sorted.end());
    keys.push_back({sorted, int32_t(kept.size())});
    kept.push_back(t);
    kept_input.push_back(int32_t(f));
  }
  std::sort(keys.begin(), keys.end());
  std::vector<uint8_t> repeat(kept.size(), 0);
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) repeat[keys[i].second] = 1;  // the later face of a pair
  size_t w = 0;
  for (size_t f = 0; f < kept.size(); ++f) {
    if (repeat[f]) {
      ++r.duplicate_faces;
      continue;
    }
    kept[w] = kept[f], kept_input[w] = kept_input[f], ++w;
  }
  kept.resize(w), kept_input.resize(w);
}

// How well two faces on one edge continue each other, from -1 (folded onto each other) through 0 (at a
// right angle, a fin) to 1 (flat): minus the cosine between their apexes' directions off the edge.
// Orientation plays no part, since validation orients the sheets afterwards.
double continuation(const std::vector<Vec3>& p, const std::vector<Triangle>& faces, int32_t ha, int32_t hb) {
  const Triangle& fa = faces[ha / 3];
  const Vec3& a = p[fa[ha % 3]];
  const Vec3 edge = sub(p[fa[(ha % 3 + 1) % 3]], a);
  const double e2 = std::max(dot(edge, edge), 1e-300);
  auto off_edge = [&](int32_t h) {
    const Vec3 d = sub(p[faces[h / 3][(h % 3 + 2) % 3]], a);  // the apex opposite the edge
    const Vec3 u = axpy(d, -dot(d, edge) / e2, edge);
    const double n = length(u);
    return n > 0 ? scaled(u, 1.0 / n) : u;
  };
  return -dot(off_edge(ha), off_edge(hb));
}

// The twin of every halfedge of `faces` (3 * face + local edge, -1 unpaired). On an edge of more than
// two faces (counted in `nonmanifold_edges`) two faces pair up, then the next two, best first: faces
// that run the edge in opposite directions (one consistently oriented sheet, however sharp the edge:
// two cubes on one edge stay two cubes), by how well they continue each other, then faces in the same
// direction (an inconsistently wound sheet, oriented afterwards by validation) if they open by more
// than a right angle. The unpaired become boundaries, which the fans then split apart (a fin, a page of
// a book); an unpaired face folded onto a paired one (within kFoldedOnto of lying on it) overlaps the
// sheet and is marked in `overlapping`.
constexpr double kFoldedOnto = -0.9;  // continuation; -0.9 is about 25 degrees
constexpr size_t kBestPairFaces = 32;  // the best-first pairing costs the cube of the faces on the edge
std::vector<int32_t> paired_halfedges(const std::vector<Vec3>& p, const std::vector<Triangle>& faces,
                                      int64_t& nonmanifold_edges, std::vector<uint8_t>& overlapping) {
  overlapping.assign(faces.size(), 0);
  const std::vector<HalfedgeKey> halves = sorted_halfedges(faces);
  std::vector<int32_t> twin(halves.size(), -1);
  for (size_t i = 0; i < halves.size();) {
    size_t j = i;
    while (j < halves.size() && halves[j].key == halves[i].key) ++j;
    if (j - i == 2) {
      twin[halves[i].id] = halves[i + 1].id, twin[halves[i + 1].id] = halves[i].id;
    } else if (j - i > 2) {
      ++nonmanifold_edges;
      auto from = [&](int32_t h) { return faces[h / 3][h % 3]; };
      if (j - i > kBestPairFaces) {  // a crowd on one edge (fuzzed or generated): opposite pairs in face order
        std::vector<int32_t> ways[2];
        for (size_t a = i; a < j; ++a) ways[from(halves[a].id) == from(halves[i].id)].push_back(halves[a].id);
        for (size_t t = 0; t < std::min(ways[0].size(), ways[1].size()); ++t)
          twin[ways[0][t]] = ways[1][t], twin[ways[1][t]] = ways[0][t];
        i = j;
        continue;
      }
      for (;;) {  // the best pair left (ties: the earlier faces)
        double best = -std::numeric_limits<double>::infinity();
        int32_t ba = -1, bb = -1;
        for (size_t a = i; a < j; ++a)
          for (size_t b = a + 1; b < j; ++b) {
            const int32_t ha = halves[a].id, hb = halves[b].id;
            if (twin[ha] >= 0 || twin[hb] >= 0) continue;
            const double c = continuation(p, faces, ha, hb);
            const bool opposite = from(ha) != from(hb);
            if (c < kFoldedOnto || (!opposite && c <= 0)) continue;  // never pair a fold
            const double score = c + (opposite ? 4.0 : 0.0);  // any opposite pair before any other
            if (score > best) best = score, ba = ha, bb = hb;
          }
        if (ba < 0) break;
        twin[ba] = bb, twin[bb] = ba;
      }
      for (size_t a = i; a < j; ++a)
        for (size_t b = i; b < j; ++b) {
          const int32_t ha = halves[a].id, hb = halves[b].id;
          if (twin[ha] < 0 && twin[hb] >= 0 && continuation(p, faces, ha, hb) < kFoldedOnto) overlapping[ha / 3] = 1;
        }
    }
    i = j;
  }
  return twin;
}

// The faces that still share an edge with two or more others after the fans were split (the fans of
// an edge's ends stayed joined through other edges): all on such an edge but its first pair.
std::vector<uint8_t> still_nonmanifold(const std::vector<Triangle>& out_faces, const std::vector<int32_t>& twin) {
  const std::vector<HalfedgeKey> halves = sorted_halfedges(out_faces);
  std::vector<uint8_t> drop(out_faces.size(), 0);
  for (size_t i = 0; i < halves.size();) {
    size_t j = i;
    while (j < halves.size() && halves[j].key == halves[i].key) ++j;
    if (j - i > 2) {
      int32_t keep = -1;  // the first paired halfedge here whose twin is here too
      for (size_t a = i; a < j && keep < 0; ++a)
        for (size_t b = i; b < j; ++b)
          if (twin[halves[a].id] == halves[b].id) keep = halves[a].id;
      for (size_t a = i; a < j; ++a)
        if (keep < 0 || (halves[a].id != keep && halves[a].id != twin[keep])) drop[halves[a].id / 3] = 1;
      if (keep < 0) drop[halves[i].id / 3] = drop[halves[i + 1].id / 3] = 0;  // no pair: keep the first two
    }
    i = j;
  }
  return drop;
}

// One line per kind of repair, in the order they were made.
std::vector<std::string> repair_notes(const MeshRepairs& r, int64_t unreferenced) {
  const std::pair<int64_t, std::string> made[] = {
      {r.welded_vertices, "welded " + count_of(r.welded_vertices, "vertex", "vertices") +
                              " onto another within 1e-6 of the bounding-box diagonal (split seams, duplicate points)"},
      {r.collapsed_faces, "dropped " + count_of(r.collapsed_faces, "face", "faces") +
                              " whose corners are the same vertex (repeated index, or welded together)"},
      {r.degenerate_faces, "dropped " + count_of(r.degenerate_faces, "face", "faces") + " of no area (slivers)"},
      {r.duplicate_faces, "dropped " + count_of(r.duplicate_faces, "face", "faces") +
                              " on the same three vertices as an earlier face (duplicates)"},
      {r.nonmanifold_edges, "split " + count_of(r.nonmanifold_edges, "non-manifold edge", "non-manifold edges") +
                                " (more than two faces each) into manifold sheets"},
      {r.overlapping_faces, "dropped " + count_of(r.overlapping_faces, "face", "faces") +
                                " folded onto a neighbour across a non-manifold edge (overlapping flaps)"},
      {r.stranded_faces, "dropped " + count_of(r.stranded_faces, "face", "faces") +
                             " left as a third face on an edge whose sheets stay joined around its ends (a flap "
                             "or a fold that no split frees)"},
      {r.split_vertices, "split vertices where separate fans of faces met (non-manifold vertices, bow-ties, the "
                         "ends of split edges): " + count_of(r.split_vertices, "copy", "copies") + " added"},
      {unreferenced, "ignored " + count_of(unreferenced, "unreferenced vertex", "unreferenced vertices")},
  };
  std::vector<std::string> notes;
  for (const auto& [count, note] : made)
    if (count) notes.push_back(note);
  return notes;
}

// Fans: corners of one vertex joined across paired edges. A vertex with several fans (a bow-tie,
// two sheets touching at a point, the ends of a split edge) gets a copy per fan after the first.
void fan_vertices(const std::vector<Vec3>& vertices, const std::vector<Triangle>& kept,
                  const std::vector<int32_t>& twin, MeshRepairs& r, RepairedMesh& out) {
  const size_t nv = vertices.size(), mf = kept.size();

  DisjointSets corners(3 * mf);
  for (size_t h = 0; h < 3 * mf; ++h) {
    const int32_t t = twin[h];
    if (t < int32_t(h)) continue;
    const int32_t f = int32_t(h) / 3, e = int32_t(h) % 3, g = t / 3, l = t % 3;
    for (int a = 0; a < 2; ++a) {
      const int32_t v = kept[f][(e + a) % 3];
      corners.unite(3 * f + (e + a) % 3, kept[g][l] == v ? 3 * g + l : 3 * g + (l + 1) % 3);
    }
  }
  std::vector<int32_t> vertex_of_root(3 * mf, -1);  // the output vertex of each fan
  std::vector<int32_t> first_fan(nv, -1);            // the output vertex of each input vertex's first fan
  for (size_t c = 0; c < 3 * mf; ++c) {
    const int32_t root = corners.find(int32_t(c));
    if (vertex_of_root[root] < 0) {
      const int32_t v = kept[root / 3][root % 3];
      if (first_fan[v] >= 0) ++r.split_vertices;
      vertex_of_root[root] = int32_t(out.positions.size());
      if (first_fan[v] < 0) first_fan[v] = vertex_of_root[root];
      out.positions.push_back(vertices[v]);
      out.input_vertex.push_back(v);
    }
  }
  out.faces.resize(mf);
  for (size_t c = 0; c < 3 * mf; ++c) out.faces[c / 3][c % 3] = vertex_of_root[corners.find(int32_t(c))];
}

// Fan passes at most: each drops the faces the last one could not free.
constexpr int kFanPasses = 4;

}  // namespace

RepairedMesh repair_mesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces) {
  check_references(vertices, faces);
  const size_t nv = vertices.size(), nf = faces.size();
  RepairedMesh out;
  MeshRepairs& r = out.repairs;

  std::vector<uint8_t> used(nv, 0);
  for (const Triangle& t : faces)
    for (int32_t v : t) used[v] = 1;
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < nv; ++v)
    if (used[v])
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], vertices[v][k]), hi[k] = std::max(hi[k], vertices[v][k]);
  const std::vector<int32_t> rep = weld(vertices, used, kWeldTolerance * length(sub(hi, lo)));
  for (size_t v = 0; v < nv; ++v) r.welded_vertices += used[v] && rep[v] != int32_t(v);
  out.welded_into = rep;

  std::vector<Triangle> kept;
  std::vector<int32_t> kept_input;
  keep_good_faces(vertices, faces, rep, r, kept, kept_input);
  if (kept.empty())
    throw InputError("nothing is left of the mesh after repair: every face has no area or repeats another (" +
                     std::to_string(nf) + " faces)");

  // Pairing and fans, again without the faces that the fans could not free (rarely more than once).
  for (int pass = 0;; ++pass) {
    out.positions.clear();
    out.input_vertex.clear();
    r.split_vertices = 0;
    int64_t nonmanifold = 0;
    std::vector<uint8_t> overlapping;
    const std::vector<int32_t> twin = paired_halfedges(vertices, kept, nonmanifold, overlapping);
    if (pass == 0) r.nonmanifold_edges = nonmanifold;
    fan_vertices(vertices, kept, twin, r, out);
    std::vector<uint8_t> drop = still_nonmanifold(out.faces, twin);
    const int64_t overlaps = std::count(overlapping.begin(), overlapping.end(), 1);
    for (size_t f = 0; f < drop.size(); ++f) drop[f] = drop[f] && !overlapping[f];
    const int64_t stranded = std::count(drop.begin(), drop.end(), 1);
    for (size_t f = 0; f < drop.size(); ++f) drop[f] = drop[f] || overlapping[f];
    const int64_t dropped = stranded + overlaps;
    if (dropped == 0) break;
    if (pass == kFanPasses)
      throw InputError("could not repair the non-manifold edges of this mesh: " + std::to_string(dropped) +
                       " faces still share an edge with two or more others after " + std::to_string(kFanPasses) +
                       " passes");
    r.stranded_faces += stranded;
    r.overlapping_faces += overlaps;
    std::vector<Triangle> left;
    std::vector<int32_t> left_input;
    for (size_t f = 0; f < kept.size(); ++f)
      if (!drop[f]) left.push_back(kept[f]), left_input.push_back(kept_input[f]);
    if (left.empty()) throw InputError("nothing is left of the mesh after repair: every face is on a non-manifold edge");
    kept = std::move(left), kept_input = std::move(left_input);
  }
  out.input_face = std::move(kept_input);

  out.notes = repair_notes(r, std::count(used.begin(), used.end(), 0));
  return out;
}

InputMesh repair_and_validate(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                              MeshRepairs* repairs) {
  RepairedMesh repaired = repair_mesh(vertices, faces);
  InputMesh mesh = validate_mesh(repaired.positions, repaired.faces);
  for (int32_t& v : mesh.input_vertex) v = repaired.input_vertex[v];
  mesh.welded_into = std::move(repaired.welded_into);
  mesh.notes.insert(mesh.notes.begin(), repaired.notes.begin(), repaired.notes.end());
  if (repairs) *repairs = repaired.repairs;
  return mesh;
}

}  // namespace surfsynth
