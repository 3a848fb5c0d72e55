#include "surfsynth/remesh/dual_cycles.hpp"

#include <algorithm>
#include <deque>
#include <functional>
#include <queue>
#include <unordered_map>


namespace surfsynth {
namespace {

using VH = OpenMesh::VertexHandle;
using HH = OpenMesh::HalfedgeHandle;
using EH = OpenMesh::EdgeHandle;
using FH = OpenMesh::FaceHandle;

constexpr int kMaxGenerators = 64;       // crossing parities are kept in one 64-bit mask
constexpr size_t kMaxStates = 4u << 20;  // bounds a search's memory (about 350 MB of map nodes)
constexpr int kMaxTubeRings = 3;         // the walk is looked for this many rings around the loop, then anywhere

// A breadth-first spanning forest over elements 0..n-1 (vertices or faces): per element its parent,
// its depth (-1: not in the forest) and the edge to its parent.
struct Forest {
  std::vector<int32_t> parent, depth;
  std::vector<EH> edge;

  // Grows a tree from each of `roots` not yet reached; neighbours(i, visit) calls visit(j, e) for each
  // element j next to i across edge e.
  template <class Roots, class Neighbours>
  void grow(size_t n, const Roots& roots, Neighbours&& neighbours) {
    parent.assign(n, kNone), depth.assign(n, -1), edge.assign(n, EH());
    std::deque<int32_t> queue;
    for (const auto root : roots) {
      if (depth[root.idx()] >= 0) continue;
      depth[root.idx()] = 0;
      queue.push_back(root.idx());
      while (!queue.empty()) {
        const int32_t i = queue.front();
        queue.pop_front();
        neighbours(i, [&](int32_t j, EH e) {
          if (depth[j] >= 0) return;
          depth[j] = depth[i] + 1, parent[j] = i, edge[j] = e;
          queue.push_back(j);
        });
      }
    }
  }

  // Marks the forest's edges in `in_forest` (one flag per mesh edge).
  void mark(std::vector<uint8_t>& in_forest) const {
    for (size_t i = 0; i < edge.size(); ++i)
      if (depth[i] > 0) in_forest[edge[i].idx()] = 1;
  }

  // Calls f(edge) for every edge on the tree path between a and b.
  template <class F>
  void for_each_path_edge(int32_t a, int32_t b, F&& f) const {
    while (a != b) {
      if (depth[a] >= depth[b]) {
        f(edge[a]);
        a = parent[a];
      } else {
        f(edge[b]);
        b = parent[b];
      }
    }
  }
};

// A tree-cotree split: a spanning forest of the vertices (T), a spanning forest of the faces across
// the other interior edges (T*), and the leftover interior edges, one per homology generator. The
// faces alternate in colour along T*: a face's colour is the parity of its depth.
struct TreeCotree {
  Forest vertices, faces;
  std::vector<EH> leftover;

  explicit TreeCotree(const SurfaceMesh& mesh) {
    std::vector<uint8_t> in_tree(mesh.n_edges(), 0);
    vertices.grow(mesh.n_vertices(), mesh.vertices(), [&](int32_t v, auto&& visit) {
      for (HH h : mesh.voh_range(mesh.vertex_handle(v))) visit(mesh.to_vertex_handle(h).idx(), mesh.edge_handle(h));
    });
    vertices.mark(in_tree);
    faces.grow(mesh.n_faces(), mesh.faces(), [&](int32_t f, auto&& visit) {
      for (HH h : mesh.fh_range(mesh.face_handle(f))) {
        const EH e = mesh.edge_handle(h);
        if (!in_tree[e.idx()] && !mesh.is_boundary(e)) visit(mesh.face_handle(mesh.opposite_halfedge_handle(h)).idx(), e);
      }
    });
    faces.mark(in_tree);
    for (EH e : mesh.edges())
      if (!in_tree[e.idx()] && !mesh.is_boundary(e)) leftover.push_back(e);
  }

  int colour(FH f) const { return faces.depth[f.idx()] & 1; }
};

struct State {
  int32_t vertex;
  uint64_t mask;
  bool operator==(const State& o) const { return vertex == o.vertex && mask == o.mask; }
};
struct StateHash {
  size_t operator()(const State& s) const {
    return size_t((s.mask * 0x9E3779B97F4A7C15ull) ^ (uint64_t(uint32_t(s.vertex)) * 0xC2B2AE3D27D4EB4Full));
  }
};

// A closed walk from `start` in the apex graph, among `allowed` vertices, whose path crosses the
// generators as `target` says (bit k: crosses generator k an odd number of times). Its hops' edges,
// in order; empty if none within kMaxStates. Each vertex the walk passes gains 2 in valence, so a
// hop onto a vertex of valence 8 or more costs as much as kHighValenceCost hops: the walk goes around
// those rather than making 10s (which the base's floors count as a defect).
constexpr double kHighValenceCost = 8.0;
std::vector<EH> closed_walk(const SurfaceMesh& mesh, const std::vector<uint64_t>& crossing, VH start,
                            uint64_t target, const std::vector<uint8_t>& allowed) {
  struct Visit {
    State from;
    EH edge;
    double cost;
    bool settled;
  };
  struct Item {
    double cost;
    uint64_t order;  // ties in insertion order: deterministic
    State state;
    bool operator>(const Item& o) const { return cost != o.cost ? cost > o.cost : order > o.order; }
  };
  std::unordered_map<State, Visit, StateHash> seen;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  uint64_t order = 0;
  const State first{start.idx(), 0};
  seen.emplace(first, Visit{first, EH(), 0.0, false});
  queue.push({0.0, order++, first});
  const State goal{start.idx(), target};
  while (!queue.empty() && seen.size() < kMaxStates) {
    const Item item = queue.top();
    queue.pop();
    Visit& here = seen.at(item.state);
    if (here.settled) continue;
    here.settled = true;
    const State s = item.state;
    if (s == goal && !(s == first)) {
      std::vector<EH> walk;
      for (State at = goal; !(at == first);) {
        const Visit& v = seen.at(at);
        walk.push_back(v.edge);
        at = v.from;
      }
      std::reverse(walk.begin(), walk.end());
      return walk;
    }
    const VH u = mesh.vertex_handle(s.vertex);
    for (HH h : mesh.voh_range(u)) {
      if (mesh.is_boundary(h)) continue;
      const HH across = mesh.opposite_halfedge_handle(mesh.next_halfedge_handle(h));  // q -> p
      if (mesh.is_boundary(across)) continue;
      const HH to_apex = mesh.next_halfedge_handle(across);  // p -> w
      const VH w = mesh.to_vertex_handle(to_apex);
      if (w == u || !allowed[w.idx()]) continue;
      // The hop stands for the path u -> p -> w: it crosses what those two edges cross.
      const State next{w.idx(), s.mask ^ crossing[mesh.edge_handle(h).idx()] ^ crossing[mesh.edge_handle(to_apex).idx()]};
      const double cost = item.cost + 1.0 + (mesh.valence(w) >= 8 ? kHighValenceCost : 0.0);
      auto it = seen.find(next);
      if (it != seen.end() && (it->second.settled || it->second.cost <= cost)) continue;
      if (it == seen.end()) it = seen.emplace(next, Visit{s, EH(), cost, false}).first;
      it->second = Visit{s, mesh.edge_handle(across), cost, false};
      queue.push({cost, order++, next});
    }
  }
  return {};
}

}  // namespace

OddCycleStrip odd_cycle_strip(const SurfaceMesh& mesh) {
  OddCycleStrip out;
  const TreeCotree tree(mesh);
  out.generators = int64_t(tree.leftover.size());
  std::vector<size_t> odd;
  for (size_t k = 0; k < tree.leftover.size(); ++k) {
    const EH e = tree.leftover[k];
    const FH f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)), f1 = mesh.face_handle(mesh.halfedge_handle(e, 1));
    if (tree.colour(f0) == tree.colour(f1)) odd.push_back(k);
  }
  out.odd = int64_t(odd.size());
  if (odd.empty() || tree.leftover.size() > size_t(kMaxGenerators)) return out;
  // Which generators' dual cycles cross each edge: the generator's edge and its T* path.
  std::vector<uint64_t> crossing(mesh.n_edges(), 0);
  for (size_t k = 0; k < tree.leftover.size(); ++k) {
    const EH e = tree.leftover[k];
    const uint64_t bit = uint64_t(1) << k;
    crossing[e.idx()] ^= bit;
    const int32_t f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)).idx();
    const int32_t f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
    tree.faces.for_each_path_edge(f0, f1, [&](EH g) { crossing[g.idx()] ^= bit; });
  }
  // The primal loop of an odd generator (its edge and T's path) crosses that generator's dual cycle
  // once and no other: a walk near these loops that crosses exactly the odd generators is wanted. (One
  // generator alone can be out of reach: on a genus-1 bob with both odd, no closed walk crosses one.)
  uint64_t target = 0;
  std::vector<uint8_t> allowed(mesh.n_vertices(), 0);
  std::vector<VH> ring;
  for (size_t k : odd) {
    target |= uint64_t(1) << k;
    const EH a = tree.leftover[k];
    const VH x = mesh.from_vertex_handle(mesh.halfedge_handle(a, 0));
    const VH y = mesh.to_vertex_handle(mesh.halfedge_handle(a, 0));
    ring.push_back(x), ring.push_back(y);
    tree.vertices.for_each_path_edge(x.idx(), y.idx(), [&](EH g) {
      ring.push_back(mesh.from_vertex_handle(mesh.halfedge_handle(g, 0)));
      ring.push_back(mesh.to_vertex_handle(mesh.halfedge_handle(g, 0)));
    });
  }
  for (VH v : ring) allowed[v.idx()] = 1;
  // The walk starts (and ends) at a loop vertex of valence 6 or less where there is one: it gains 2.
  VH start = ring.front();
  for (VH v : ring)
    if (mesh.valence(v) <= 6 && !mesh.is_boundary(v)) {
      start = v;
      break;
    }
  for (int rings = 1; rings <= kMaxTubeRings + 1; ++rings) {
    if (rings <= kMaxTubeRings) {
      std::vector<VH> grown;
      for (VH v : ring)
        for (VH w : mesh.vv_range(v))
          if (!allowed[w.idx()]) allowed[w.idx()] = 1, grown.push_back(w);
      ring.insert(ring.end(), grown.begin(), grown.end());
    } else {
      for (VH v : mesh.vertices()) allowed[v.idx()] = 1;
    }
    std::vector<EH> walk = closed_walk(mesh, crossing, start, target, allowed);
    if (walk.empty()) continue;
    // An edge split twice toggles nothing: keep the edges used an odd number of times, in walk order.
    std::unordered_map<int32_t, int> uses;
    for (EH e : walk) ++uses[e.idx()];
    for (EH e : walk)
      if (uses[e.idx()] & 1) out.edges.push_back(e), uses[e.idx()] = 0;
    return out;
  }
  return out;
}

}  // namespace surfsynth
