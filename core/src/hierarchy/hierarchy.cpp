#include "surfsynth/hierarchy/hierarchy.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"

namespace surfsynth {

std::vector<int64_t> Hierarchy::face_counts() const {
  std::vector<int64_t> counts;
  for (const Level& level : levels) counts.push_back(level.face_count());
  return counts;
}

bool Hierarchy::has_parity() const {
  return !levels.empty() &&
         std::all_of(levels.begin(), levels.end(), [](const Level& l) { return l.has_parity(); });
}

std::vector<HalfedgeKey> sorted_halfedges(const std::vector<Triangle>& faces) {
  const size_t nf = faces.size();
  std::vector<HalfedgeKey> halves(3 * nf);
  for (size_t f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = static_cast<uint32_t>(faces[f][e]), b = static_cast<uint32_t>(faces[f][(e + 1) % 3]);
      halves[3 * f + e] = {(uint64_t(std::min(a, b)) << 32) | std::max(a, b), int32_t(3 * f + e)};
    }
  std::sort(halves.begin(), halves.end(), [](const HalfedgeKey& x, const HalfedgeKey& y) {
    return x.key != y.key ? x.key < y.key : x.id < y.id;
  });
  return halves;
}

void complete_level(Level& level) {
  const int32_t nf = level.face_count();
  const int32_t nv = level.vertex_count();
  for (int32_t f = 0; f < nf; ++f)
    for (int32_t v : level.faces[f])
      if (v < 0 || v >= nv)
        throw InputError("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                         ", outside 0.." + std::to_string(nv - 1));

  // Twins: pair up the halfedges of each undirected edge.
  const std::vector<HalfedgeKey> halves = sorted_halfedges(level.faces);
  level.twins.assign(nf, {kNone, kNone, kNone});
  level.boundary_vertices.assign(nv, 0);
  for (size_t i = 0; i < halves.size();) {
    size_t j = i;
    while (j < halves.size() && halves[j].key == halves[i].key) ++j;
    const int32_t h0 = halves[i].id;
    const int32_t a = level.faces[h0 / 3][h0 % 3];
    const int32_t b = level.faces[h0 / 3][(h0 % 3 + 1) % 3];
    if (j - i > 2)
      throw InputError("edge (" + std::to_string(a) + ", " + std::to_string(b) + ") is shared by " +
                       std::to_string(j - i) + " faces (non-manifold edge), first face " +
                       std::to_string(h0 / 3));
    if (j - i == 1) {
      level.boundary_vertices[a] = level.boundary_vertices[b] = 1;
    } else {
      const int32_t h1 = halves[i + 1].id;
      if (level.faces[h1 / 3][h1 % 3] != b)
        throw InputError("faces " + std::to_string(h0 / 3) + " and " + std::to_string(h1 / 3) +
                         " use edge (" + std::to_string(a) + ", " + std::to_string(b) +
                         ") in the same direction (inconsistent orientation)");
      level.twins[h0 / 3][h0 % 3] = h1;
      level.twins[h1 / 3][h1 % 3] = h0;
    }
    i = j;
  }

  level.centroids.resize(nf);
  level.areas.resize(nf);
  for (int32_t f = 0; f < nf; ++f) {
    const Vec3& p0 = level.positions[level.faces[f][0]];
    const Vec3& p1 = level.positions[level.faces[f][1]];
    const Vec3& p2 = level.positions[level.faces[f][2]];
    for (int c = 0; c < 3; ++c) level.centroids[f][c] = (p0[c] + p1[c] + p2[c]) / 3.0;
    level.areas[f] = triangle_area(p0, p1, p2);
  }
}

void inherit_parity(const Level& parent, Level& child) {
  SURFSYNTH_CHECK(parent.parity.size() == parent.faces.size(), "parent level has no parity");
  SURFSYNTH_CHECK(child.parents.size() == child.faces.size(), "child level has no parent map");
  child.parity.assign(child.faces.size(), kWhite);
  for (int32_t f = 0; f < parent.face_count(); ++f) {
    const auto& ch = parent.children[f];
    child.parity[ch[kCentre]] = parent.parity[f];
    for (int s = kCornerAtV0; s <= kCornerAtV2; ++s) child.parity[ch[s]] = 1 - parent.parity[f];
  }
}

bool parity_by_bfs(Level& level) {
  const int32_t nf = level.face_count();
  std::vector<int8_t> colour(nf, -1);
  std::queue<int32_t> queue;
  for (int32_t root = 0; root < nf; ++root) {
    if (colour[root] >= 0) continue;
    colour[root] = kWhite;
    queue.push(root);
    while (!queue.empty()) {
      const int32_t f = queue.front();
      queue.pop();
      for (int32_t t : level.twins[f]) {
        if (t == kNone) continue;
        const int32_t g = t / 3;
        if (colour[g] < 0) {
          colour[g] = static_cast<int8_t>(1 - colour[f]);
          queue.push(g);
        } else if (colour[g] == colour[f]) {
          level.parity.clear();
          return false;
        }
      }
    }
  }
  level.parity.assign(colour.begin(), colour.end());
  return true;
}

std::vector<std::string> check_hierarchy(const Hierarchy& h) {
  std::vector<std::string> problems;
  auto fail = [&](int k, const std::string& what) {
    if (problems.size() < 50) problems.push_back("level " + std::to_string(k) + ": " + what);
  };
  for (int k = 0; k < h.level_count(); ++k) {
    const Level& L = h.levels[k];
    const size_t nf = L.faces.size();
    if (L.twins.size() != nf || L.centroids.size() != nf || L.areas.size() != nf)
      fail(k, "per-face arrays have the wrong size");
    if (L.parents.size() != nf) fail(k, "parents has the wrong size");
    const bool finest = k + 1 == h.level_count();
    if (finest != L.children.empty()) fail(k, "children present exactly when not the finest level");
    if (!problems.empty()) return problems;
    for (size_t f = 0; f < nf; ++f) {
      for (int e = 0; e < 3; ++e) {
        const int32_t t = L.twins[f][e];
        if (t == kNone) continue;
        const int32_t g = t / 3, l = t % 3;
        if (L.twins[g][l] != int32_t(3 * f + e)) fail(k, "twin not symmetric at face " + std::to_string(f));
        if (L.faces[g][l] != L.faces[f][(e + 1) % 3] || L.faces[g][(l + 1) % 3] != L.faces[f][e])
          fail(k, "twin edge has other vertices at face " + std::to_string(f));
        if (L.has_parity() && L.parity[f] == L.parity[g])
          fail(k, "parity does not alternate across the edge of faces " + std::to_string(f) + ", " +
                      std::to_string(g));
      }
      if (k == 0 && L.parents[f] != kNone) fail(k, "a level-0 face has a parent");
    }
    if (finest) continue;
    const Level& C = h.levels[k + 1];
    std::vector<int32_t> seen(C.faces.size(), 0);
    for (size_t f = 0; f < nf; ++f) {
      const auto& ch = L.children[f];
      for (int s = 0; s < 4; ++s) {
        const int32_t c = ch[s];
        if (c < 0 || c >= C.face_count()) {
          fail(k, "child index out of range at face " + std::to_string(f));
          continue;
        }
        ++seen[c];
        if (C.parents[c] != int32_t(f)) fail(k + 1, "parent of face " + std::to_string(c) + " is wrong");
        // Which parent vertices does this child touch? (Subdivision keeps old vertices bit for bit.)
        int touched = 0, which = -1;
        for (int pv = 0; pv < 3; ++pv)
          for (int cv = 0; cv < 3; ++cv)
            if (C.positions[C.faces[c][cv]] == L.positions[L.faces[f][pv]]) {
              ++touched;
              which = pv;
            }
        if (s == kCentre && touched != 0) fail(k, "centre child touches a parent vertex at face " + std::to_string(f));
        if (s != kCentre && (touched != 1 || which != s - 1))
          fail(k, "corner child " + std::to_string(s - 1) + " does not touch exactly its parent vertex at face " +
                      std::to_string(f));
        if (L.has_parity() && C.has_parity()) {
          const uint8_t want = s == kCentre ? L.parity[f] : uint8_t(1 - L.parity[f]);
          if (C.parity[c] != want) fail(k + 1, "colour not inherited at face " + std::to_string(c));
        }
      }
    }
    for (size_t c = 0; c < seen.size(); ++c)
      if (seen[c] != 1) fail(k + 1, "face " + std::to_string(c) + " is the child of " + std::to_string(seen[c]) + " faces");
  }
  return problems;
}

}  // namespace surfsynth
