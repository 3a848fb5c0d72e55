#include "surfsynth/mesh/seam_zipping.hpp"

#include <algorithm>
#include <numeric>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "surfsynth/base/disjoint_sets.hpp"
#include "surfsynth/base/errors.hpp"

namespace surfsynth {
namespace {

uint64_t pair_key(int64_t a, int64_t b, int64_t span) { return uint64_t(a) * uint64_t(span) + uint64_t(b); }

// Each vertex's position class: vertices at exactly equal coordinates share one.
std::vector<int32_t> position_classes(const std::vector<Vec3>& vertices) {
  std::vector<int32_t> order(vertices.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) { return vertices[a] < vertices[b]; });
  std::vector<int32_t> cls(vertices.size());
  int32_t next = -1;
  for (size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || vertices[order[i]] != vertices[order[i - 1]]) ++next;
    cls[order[i]] = next;
  }
  return cls;
}

}  // namespace

ZippedMesh zip_split_seams(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces) {
  const int64_t count = int64_t(vertices.size());
  for (size_t f = 0; f < faces.size(); ++f)
    for (int32_t v : faces[f])
      if (v < 0 || v >= count)
        throw InputError("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) + ", outside 0.." +
                         std::to_string(count - 1));
  std::unordered_set<uint64_t> directed;
  directed.reserve(faces.size() * 3);
  for (const Triangle& t : faces)
    for (int c = 0; c < 3; ++c) directed.insert(pair_key(t[c], t[(c + 1) % 3], count));
  std::vector<std::array<int32_t, 2>> boundary;
  for (const Triangle& t : faces)
    for (int c = 0; c < 3; ++c)
      if (!directed.count(pair_key(t[(c + 1) % 3], t[c], count))) boundary.push_back({t[c], t[(c + 1) % 3]});

  DisjointSets sets(vertices.size());
  if (!boundary.empty()) {
    const std::vector<int32_t> cls = position_classes(vertices);
    const int64_t span = int64_t(*std::max_element(cls.begin(), cls.end())) + 1;
    // Boundary edges by their end positions: how many run from one position to the other, and the first.
    struct Run { int32_t first; int32_t count; };
    std::unordered_map<uint64_t, Run> runs;
    for (size_t e = 0; e < boundary.size(); ++e) {
      auto [it, fresh] = runs.try_emplace(pair_key(cls[boundary[e][0]], cls[boundary[e][1]], span), Run{int32_t(e), 0});
      ++it->second.count;
    }
    for (const auto& edge : boundary) {
      const auto mine = runs.find(pair_key(cls[edge[0]], cls[edge[1]], span));
      const auto theirs = runs.find(pair_key(cls[edge[1]], cls[edge[0]], span));
      if (theirs == runs.end() || mine->second.count != 1 || theirs->second.count != 1) continue;
      const auto& twin = boundary[theirs->second.first];
      if (edge[0] == twin[1]) continue;  // the same vertices: nothing to merge
      sets.unite(edge[0], twin[1]);
      sets.unite(edge[1], twin[0]);
    }
  }
  ZippedMesh out;
  out.new_index.resize(vertices.size());
  for (int32_t v = 0; v < int32_t(count); ++v) {  // a root is its set's smallest member: met first
    const int32_t root = sets.find(v);
    if (root == v) {
      out.new_index[v] = int32_t(out.positions.size());
      out.positions.push_back(vertices[v]);
    } else {
      out.new_index[v] = out.new_index[root];
    }
  }
  out.merged_vertices = count - int64_t(out.positions.size());
  out.faces.reserve(faces.size());
  for (const Triangle& t : faces) {
    const Triangle r{out.new_index[t[0]], out.new_index[t[1]], out.new_index[t[2]]};
    if (r[0] != r[1] && r[1] != r[2] && r[2] != r[0]) out.faces.push_back(r);
  }
  return out;
}

}  // namespace surfsynth
