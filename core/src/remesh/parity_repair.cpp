#include "surfsynth/remesh/parity_repair.hpp"

#include "surfsynth/remesh/feature_marks.hpp"

#include <algorithm>
#include <functional>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "surfsynth/remesh/dual_cycles.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/remesh/mesh_predicates.hpp"

namespace surfsynth {
namespace {

// A face of two feature edges thinner than this (20 degrees) is a line sliver (flip_ok).
constexpr double kLineSliverRad = 20.0 * M_PI / 180.0;


using VH = OpenMesh::VertexHandle;
using HH = OpenMesh::HalfedgeHandle;
using EH = OpenMesh::EdgeHandle;

// The apex graph: nodes are interior vertices and boundary loops; an arc joins the two apexes of an
// edge (for a boundary edge: its apex and the edge's loop). Splitting the arc's edge toggles the
// parity of both ends.
class ApexGraph {
 public:
  // `reference` may be null when the graph is only inspected, never split.
  ApexGraph(SurfaceMesh& mesh, const ReferenceSurface* reference, uint64_t seed)
      : mesh_(mesh), reference_(reference), seed_(seed) {
    label_loops();
    mean_length_ = mesh_.n_edges() ? mean_edge_length(mesh_) : 1.0;
  }

  int32_t loop_count() const { return int32_t(loop_vertices_.size()); }
  int32_t node_of(VH v) const {
    const int32_t l = loop_of_[v.idx()];
    return l >= 0 ? encode_loop(l) : v.idx();
  }
  static int32_t encode_loop(int32_t l) { return -1 - l; }
  bool is_loop(int32_t node) const { return node < 0; }

  bool odd(int32_t node) const {
    if (!is_loop(node)) return mesh_.valence(mesh_.vertex_handle(node)) & 1;
    int64_t sum = 0;
    for (int32_t v : loop_vertices_[-1 - node]) sum += mesh_.valence(mesh_.vertex_handle(v));
    return sum & 1;
  }

  std::vector<int32_t> odd_nodes() const {
    std::vector<int32_t> out;
    for (auto v : mesh_.vertices())
      if (!mesh_.is_boundary(v) && (mesh_.valence(v) & 1)) out.push_back(v.idx());
    for (int32_t l = 0; l < loop_count(); ++l)
      if (odd(encode_loop(l))) out.push_back(encode_loop(l));
    return out;
  }

  // Calls f(target node, edge to split, cost) for every arc leaving `node`.
  template <class F>
  void for_each_arc(int32_t node, F&& f) const {
    auto from_vertex = [&](VH u, int32_t self) {
      for (auto h : mesh_.voh_range(u)) {
        if (mesh_.is_boundary(h)) continue;  // no face on this side
        const HH hn = mesh_.next_halfedge_handle(h);  // the edge opposite u in this face
        const HH ho = mesh_.opposite_halfedge_handle(hn);
        int32_t target;
        if (mesh_.is_boundary(ho)) {
          target = encode_loop(loop_of_[mesh_.to_vertex_handle(hn).idx()]);
        } else {
          target = node_of(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(ho)));
        }
        if (target == self) continue;
        f(target, mesh_.edge_handle(hn), arc_cost(target, mesh_.edge_handle(hn)));
      }
    };
    if (!is_loop(node)) {
      from_vertex(mesh_.vertex_handle(node), node);
    } else {
      for (int32_t v : loop_vertices_[-1 - node]) {
        const VH w = mesh_.vertex_handle(v);
        from_vertex(w, node);
        // The loop's own boundary edges: splitting one toggles the loop and the edge's apex.
        for (auto h : mesh_.voh_range(w)) {
          if (mesh_.is_boundary(h) || !mesh_.is_boundary(mesh_.opposite_halfedge_handle(h))) continue;
          const int32_t target = node_of(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
          if (target != node) f(target, mesh_.edge_handle(h), arc_cost(target, mesh_.edge_handle(h)));
        }
      }
    }
  }

  // Cost of an arc: one split, plus a little for splitting a short edge (small triangles) and for
  // raising an already high valence (the path's inner vertices gain two edges).
  double arc_cost(int32_t target, EH e) const {
    double c = 1.0;
    const double len = mesh_.calc_edge_length(e);
    c += 0.5 * std::max(0.0, mean_length_ / std::max(len, 1e-300) - 1.0);
    if (!is_loop(target)) c += 0.25 * std::max(0, int(mesh_.valence(mesh_.vertex_handle(target))) - 6);
    // An interior endpoint of valence 4 can be removed instead of adding a vertex: much cheaper.
    const HH h = mesh_.halfedge_handle(e, 0);
    for (const VH v : {mesh_.from_vertex_handle(h), mesh_.to_vertex_handle(h)})
      if (cheap_unsplits_ && !mesh_.is_boundary(v) && mesh_.valence(v) == 4 && !mesh_.is_boundary(e))
        c = std::min(c, 0.25);
    return c;
  }

  // Dijkstra from `source`; stops once `want` nodes accepted by `is_goal` are settled (or all).
  // Returns the settled goals with distances, in order of distance. If `first_arc` is set it
  // receives, for the first goal, the first edge of the path and the node after the source.
  std::vector<std::pair<int32_t, double>> search(int32_t source, size_t want,
                                                 const std::function<bool(int32_t)>& is_goal,
                                                 std::pair<EH, int32_t>* first_arc = nullptr,
                                                 double radius = std::numeric_limits<double>::infinity()) {
    const size_t size = mesh_.n_vertices() + loop_vertices_.size();
    if (stamp_.size() < size) stamp_.resize(size, 0), dist_.resize(size), first_.resize(size), pred_.resize(size);
    ++current_stamp_;
    auto index = [&](int32_t node) { return node >= 0 ? size_t(node) : mesh_.n_vertices() + size_t(-1 - node); };
    struct Item {
      double d;
      uint64_t tie;
      int32_t node;
      bool operator>(const Item& o) const { return d != o.d ? d > o.d : (tie != o.tie ? tie > o.tie : node > o.node); }
    };
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    auto tie = [&](int32_t node) { return mix_seed(seed_ ^ uint64_t(uint32_t(node))); };
    const size_t s = index(source);
    stamp_[s] = current_stamp_, dist_[s] = 0, first_[s] = {EH(), source};
    queue.push({0.0, tie(source), source});
    std::vector<std::pair<int32_t, double>> goals;
    if (settled_.size() < size) settled_.resize(size, 0);
    while (!queue.empty() && goals.size() < want) {
      const Item it = queue.top();
      queue.pop();
      const size_t i = index(it.node);
      if (it.d > dist_[i]) continue;
      if (it.d > radius) break;
      if (settled_[i] == current_stamp_) continue;
      settled_[i] = current_stamp_;
      if (it.node != source && is_goal(it.node)) {
        if (goals.empty() && first_arc) *first_arc = first_[i];
        goals.push_back({it.node, it.d});
        continue;  // paths do not pass through a goal (it would be toggled twice)
      }
      for_each_arc(it.node, [&](int32_t target, EH e, double cost) {
        const size_t j = index(target);
        const double nd = it.d + cost;
        if (stamp_[j] != current_stamp_ || nd < dist_[j]) {
          stamp_[j] = current_stamp_;
          dist_[j] = nd;
          first_[j] = it.node == source ? std::make_pair(e, target) : first_[i];
          pred_[j] = {e, it.node};
          queue.push({nd, tie(target), target});
        }
      });
    }
    return goals;
  }

  // Distance of `node` in the last search (infinite if it was not settled).
  double settled_distance(int32_t node) const {
    const size_t i = node >= 0 ? size_t(node) : mesh_.n_vertices() + size_t(-1 - node);
    return i < settled_.size() && settled_[i] == current_stamp_ ? dist_[i] : std::numeric_limits<double>::infinity();
  }

  // Valence energy of a vertex: squared distance from the regular valence (6 inside, 4 on the boundary).
  double energy(VH v, int valence) const {
    const double d = valence - (mesh_.is_boundary(v) ? 4 : 6);
    return mesh_.is_boundary(v) ? 0.5 * d * d : d * d;
  }
  double delta(VH v, int change) const {
    const int k = int(mesh_.valence(v));
    return energy(v, k + change) - energy(v, k);
  }

  // One step of the walk from `cur` towards `goal`: among the moves that toggle `cur` and a node x
  // strictly closer to `goal` and not in `visited` (split or collapse of an edge whose apexes are cur and x, or a pair of
  // flips with the same toggles and a -2/+2 side effect), performs the one of least valence energy
  // change plus `distance_weight` times x's distance and sets `next` = x. False if no move is possible.
  bool step(int32_t cur, int32_t goal, double distance_weight, const std::vector<int32_t>& visited, int32_t& next) {
    // Search from the goal until cur settles: every node closer than cur is then settled too.
    search(goal, 1, [&](int32_t n) { return n == cur; });
    const double here = settled_distance(cur);
    if (!std::isfinite(here)) return false;
    struct Move {
      double score;
      int kind;  // 0 split, 1 collapse, 2 double flip, 3 unsplit
      EH edge;
      int variant;
      int32_t next;
    };
    std::vector<Move> moves;
    std::vector<std::pair<EH, int32_t>> arcs;
    for_each_arc(cur, [&](int32_t x, EH e, double) { arcs.push_back({e, x}); });
    for (const auto& [g, x] : arcs) {
      const double dx = settled_distance(x);
      if (!(dx < here - 1e-9)) continue;
      // Returning to a node of this walk is discouraged: the changed graph could otherwise let a move
      // undo the previous one.
      const bool again = std::find(visited.begin(), visited.end(), x) != visited.end();
      const double tail = distance_weight * dx + (again ? 12.0 : 0.0);
      const HH h0 = mesh_.halfedge_handle(g, 0), h1 = mesh_.halfedge_handle(g, 1);
      const VH a = mesh_.from_vertex_handle(h0), b = mesh_.to_vertex_handle(h0);
      if (mesh_.is_boundary(g)) {
        const HH hf = mesh_.is_boundary(h0) ? h1 : h0;
        const VH apex = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(hf));
        moves.push_back({delta(apex, +1) + 0.5 + tail, 0, g, 0, x});
        continue;
      }
      const VH c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h0));
      const VH d = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h1));
      const bool a_in = !mesh_.is_boundary(a), b_in = !mesh_.is_boundary(b);
      // Split: both apexes +1, a new vertex of valence 4.
      moves.push_back({delta(c, +1) + delta(d, +1) + 4.0 + tail, 0, g, 0, x});
      // Unsplit: an endpoint of valence 4 is removed (collapsed onto the other endpoint), the inverse
      // of a split: both apexes -1 and one valence-4 vertex fewer.
      for (int end = 0; end < 2; ++end) {
        const VH v = end ? b : a;
        if (mesh_.is_boundary(v) || mesh_.valence(v) != 4 || mesh_.status(v).locked()) continue;
        if (mesh_.valence(c) < 4 || mesh_.valence(d) < 4) continue;
        moves.push_back({delta(c, -1) + delta(d, -1) - energy(v, 4) + tail, 3, g, end, x});
      }
      // Collapse: apexes -1, a and b merge into one vertex of valence va + vb - 4.
      // Collapses merge a and b: only even ones, so no odd node still waiting for its partner is lost.
      const bool even_ends = !(mesh_.valence(a) & 1) && !(mesh_.valence(b) & 1);
      if (a_in && b_in && !mesh_.is_boundary(c) && !mesh_.is_boundary(d)) {
        const int merged = int(mesh_.valence(a) + mesh_.valence(b)) - 4;
        const double e = delta(c, -1) + delta(d, -1) + energy(a, merged) - energy(a, int(mesh_.valence(a))) -
                         energy(b, int(mesh_.valence(b)));
        if (even_ends && mesh_.valence(c) > 4 && mesh_.valence(d) > 4) moves.push_back({e + tail, 1, g, 0, x});
        // Double flips: first flip (end, apex), then (end, other end of g). Net: apex -1, the other
        // apex +1, end -2, and the far apex of (end, apex) +2.
        for (int variant = 0; variant < 4; ++variant) {
          const VH end = variant & 1 ? b : a;
          const VH first = variant & 2 ? d : c, other = variant & 2 ? c : d;
          const HH fe = mesh_.find_halfedge(end, first);
          if (!fe.is_valid() || mesh_.is_boundary(mesh_.edge_handle(fe)) || mesh_.is_boundary(end)) continue;
          // Far apex of edge (end, first): the apex that is not the other end of g.
          const VH ga = end == a ? b : a;
          VH far;
          for (const HH side : {fe, mesh_.opposite_halfedge_handle(fe)}) {
            const VH ap = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(side));
            if (ap != ga) far = ap;
          }
          if (!far.is_valid() || mesh_.valence(end) < 6) continue;
          const double e2 = delta(first, -1) + delta(other, +1) + delta(end, -2) + delta(far, +2);
          moves.push_back({e2 + tail, 2, g, variant, x});
        }
      }
    }
    std::sort(moves.begin(), moves.end(), [](const Move& p, const Move& q) {
      return p.score != q.score ? p.score < q.score
                                : (p.kind != q.kind ? p.kind < q.kind
                                                    : (p.edge.idx() != q.edge.idx() ? p.edge.idx() < q.edge.idx()
                                                                                    : p.variant < q.variant));
    });
    for (const Move& m : moves) {
      const bool done = m.kind == 0   ? (split(m.edge), true)
                        : m.kind == 1 ? collapse(m.edge)
                        : m.kind == 2 ? double_flip(m.edge, m.variant)
                                      : unsplit(m.edge, m.variant);
      if (done) {
        ++moves_made[m.kind];
        next = m.next;
        return true;
      }
    }
    return false;
  }

  // The apex nodes of edge e (for a boundary edge: its apex and its loop).
  std::pair<int32_t, int32_t> apex_nodes(EH e) const {
    const HH h0 = mesh_.halfedge_handle(e, 0), h1 = mesh_.halfedge_handle(e, 1);
    auto side = [&](HH h) {
      return mesh_.is_boundary(h) ? encode_loop(loop_of_[mesh_.from_vertex_handle(h).idx()])
                                  : node_of(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
    };
    return {side(h0), side(h1)};
  }

  // Joins cur and goal by splits along a shortest path planned once (and re-planned where an
  // earlier split changed a later diamond). Splits always apply, so this ends unless goal is unreachable.
  bool split_path(int32_t cur, int32_t goal) {
    cheap_unsplits_ = false;  // plain splits: plan by the cost of splits only
    struct Restore {
      bool& flag;
      ~Restore() { flag = true; }
    } restore{cheap_unsplits_};
    for (int replan = 0; replan < 16 && cur != goal; ++replan) {
      if (search(cur, 1, [&](int32_t n) { return n == goal; }).empty()) return false;
      std::vector<std::pair<EH, int32_t>> path;  // (edge, node reached), goal first
      for (int32_t n = goal; n != cur;) {
        const size_t i = n >= 0 ? size_t(n) : mesh_.n_vertices() + size_t(-1 - n);
        path.push_back({pred_[i].first, n});
        n = pred_[i].second;
      }
      std::reverse(path.begin(), path.end());
      for (const auto& [e, n] : path) {
        if (mesh_.status(e).deleted()) break;
        const auto [p, q] = apex_nodes(e);
        if (!((p == cur && q == n) || (p == n && q == cur))) break;  // changed by an earlier split
        split(e);
        ++moves_made[0];
        cur = n;
      }
    }
    return cur == goal;
  }

  int64_t moves_made[4] = {0, 0, 0, 0};  // splits, collapses, double flips, unsplits

  // Collapses interior edge e into its midpoint (projected) if that keeps the mesh valid.
  bool collapse(EH e) {
    SURFSYNTH_CHECK(reference_ != nullptr, "apex graph without a reference surface cannot collapse");
    for (int dir = 0; dir < 2; ++dir) {
      const HH h = mesh_.halfedge_handle(e, dir);
      const VH from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
      if (mesh_.status(from).locked() || mesh_.status(to).locked()) return false;
      // The midpoint of an edge touching a feature line is off the line.
      if (on_feature(mesh_, from) || on_feature(mesh_, to)) return false;
      if (!mesh_.is_collapse_ok(h)) continue;
      const Point mid = (mesh_.point(from) + mesh_.point(to)) * 0.5;
      const Vec3 q = reference_->surface.closest(to_vec(mid)).point;
      const Point target = to_point(q);
      if (moves_flip(from, target, to) || moves_flip(to, target, from)) return false;
      collapse_keeping_features(mesh_, h);
      mesh_.set_point(to, target);
      return true;
    }
    return false;
  }

  // Removes the valence-4 endpoint (variant 0: from, 1: to of halfedge 0) of edge e by collapsing it
  // onto the other endpoint, if that keeps the mesh valid.
  bool unsplit(EH e, int variant) {
    const HH h = mesh_.halfedge_handle(e, variant ? 1 : 0);  // from = the valence-4 vertex
    const VH v = mesh_.from_vertex_handle(h), other = mesh_.to_vertex_handle(h);
    if (on_feature(mesh_, v) || !mesh_.is_collapse_ok(h) || moves_flip(v, mesh_.point(other), other)) return false;
    collapse_keeping_features(mesh_, h);
    return true;
  }

  // The pair of flips of variant  // The pair of flips of variant `variant` around interior edge g (see step); undone if the second
  // flip is not possible.
  bool double_flip(EH g, int variant) {
    const HH h0 = mesh_.halfedge_handle(g, 0), h1 = mesh_.halfedge_handle(g, 1);
    const VH a = mesh_.from_vertex_handle(h0), b = mesh_.to_vertex_handle(h0);
    const VH c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h0));
    const VH d = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h1));
    const VH end = variant & 1 ? b : a, other_end = variant & 1 ? a : b;
    const VH first = variant & 2 ? d : c;
    const HH fe = mesh_.find_halfedge(end, first);
    if (!fe.is_valid()) return false;
    const EH e1 = mesh_.edge_handle(fe);
    if (!flip_ok(e1)) return false;
    mesh_.flip(e1);
    const HH se = mesh_.find_halfedge(end, other_end);
    if (se.is_valid() && flip_ok(mesh_.edge_handle(se))) {
      mesh_.flip(mesh_.edge_handle(se));
      return true;
    }
    mesh_.flip(e1);  // back to where it was
    return false;
  }

  // An interior edge whose flip keeps both new faces well oriented and not too thin, and makes no thin
  // face of two feature edges (three consecutive vertices of a curved line, as thin as half its turning:
  // even_out_line_slivers in remesh.cpp flips them away, and a repair that flipped them back undid it
  // round after round).
  bool flip_ok(EH e) const {
    if (mesh_.is_boundary(e) || is_feature(mesh_, e) || !mesh_.is_flip_ok(e)) return false;
    const HH h0 = mesh_.halfedge_handle(e, 0);
    const VH a = mesh_.from_vertex_handle(h0), b = mesh_.to_vertex_handle(h0);
    if (mesh_.valence(a) <= 3 || mesh_.valence(b) <= 3) return false;
    const VH c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h0));
    const VH d = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(mesh_.halfedge_handle(e, 1)));
    auto feature_edge = [&](VH u, VH w) {
      const HH h = mesh_.find_halfedge(u, w);
      return h.is_valid() && is_feature(mesh_, mesh_.edge_handle(h));
    };
    for (VH end : {a, b})  // (two lines meeting at a corner make a fair face: only thin ones count)
      if (feature_edge(end, c) && feature_edge(end, d) &&
          smallest_corner_angle(mesh_.point(end), mesh_.point(c), mesh_.point(d)) < kLineSliverRad)
        return false;
    const FlipNormals f = flip_normals(mesh_, e);
    if (f.l1 <= 0 || f.l2 <= 0 || f.lo <= 0) return false;
    return cos_above(f.n1, f.l1, f.n2, f.l2, kRepairMinCos) && cos_above(f.n1, f.l1, f.old, f.lo, kRepairMinCos) &&
           cos_above(f.n2, f.l2, f.old, f.lo, kRepairMinCos);
  }

  // Would moving v to `target` flip a face around v (faces with `ignore` excepted)?
  bool moves_flip(VH v, const Point& target, VH ignore) const {
    for (auto h : mesh_.voh_range(v)) {
      if (mesh_.is_boundary(h)) continue;
      const VH b = mesh_.to_vertex_handle(h), c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
      if (b == ignore || c == ignore) continue;
      const Point n0 = triangle_normal(mesh_.point(v), mesh_.point(b), mesh_.point(c));
      const Point n1 = triangle_normal(target, mesh_.point(b), mesh_.point(c));
      if (!cos_above(n0, n0.norm(), n1, n1.norm(), kRepairMinCos)) return true;
    }
    return false;
  }

  // Splits edge e at its midpoint, projected onto the reference; keeps the loop labels current.
  void split(EH e) {
    const HH h = mesh_.halfedge_handle(e, 0);
    const VH a = mesh_.from_vertex_handle(h), b = mesh_.to_vertex_handle(h);
    const bool boundary = mesh_.is_boundary(e);
    const int32_t loop = boundary ? loop_of_[a.idx()] : -1;
    Point mid = (mesh_.point(a) + mesh_.point(b)) * 0.5;
    SURFSYNTH_CHECK(reference_ != nullptr, "apex graph without a reference surface cannot split");
    Vec3 q;
    if (is_feature(mesh_, e) && !reference_->features.empty()) {
      q = reference_->features.midpoint(to_vec(mesh_.point(a)), to_vec(mesh_.point(b)));
    } else if (boundary && !reference_->boundary.empty()) {
      // Halfway along the input boundary curve, in the loop's direction (that of the face's edge).
      const bool forward = !mesh_.is_boundary(h);
      const VH p0 = forward ? a : b, p1 = forward ? b : a;
      q = reference_->arc_midpoint(to_vec(mesh_.point(p0)), to_vec(mesh_.point(p1)));
    } else {
      q = reference_->surface.closest(to_vec(mid)).point;
    }
    const VH v = split_keeping_features(mesh_, e, to_point(q));
    loop_of_.push_back(loop);
    SURFSYNTH_CHECK(size_t(v.idx()) + 1 == loop_of_.size(), "vertex numbering changed during repair");
    if (loop >= 0) loop_vertices_[loop].push_back(v.idx());
  }

 private:
  void label_loops() {
    loop_of_.assign(mesh_.n_vertices(), -1);
    for (auto h : mesh_.halfedges()) {
      if (!mesh_.is_boundary(h) || loop_of_[mesh_.from_vertex_handle(h).idx()] >= 0) continue;
      const int32_t l = int32_t(loop_vertices_.size());
      loop_vertices_.emplace_back();
      HH g = h;
      do {
        const VH v = mesh_.from_vertex_handle(g);
        loop_of_[v.idx()] = l;
        loop_vertices_[l].push_back(v.idx());
        g = mesh_.next_halfedge_handle(g);
      } while (g != h && loop_vertices_[l].size() <= mesh_.n_vertices());
    }
  }

  SurfaceMesh& mesh_;
  const ReferenceSurface* reference_;
  uint64_t seed_;
  double mean_length_ = 1.0;
  bool cheap_unsplits_ = true;  // arcs through a valence-4 endpoint cost little (step can unsplit)
  std::vector<int32_t> loop_of_;                    // per vertex: its boundary loop, or -1
  std::vector<std::vector<int32_t>> loop_vertices_;  // per loop: its vertices
  std::vector<uint32_t> stamp_, settled_;
  uint32_t current_stamp_ = 0;
  std::vector<double> dist_;
  std::vector<std::pair<EH, int32_t>> first_;
  std::vector<std::pair<EH, int32_t>> pred_;  // per node: edge and node it was reached from
};

uint64_t pair_key(int32_t a, int32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// Greedy pairing by increasing distance, then 2-opt exchanges between pairs using known distances:
// an approximation of the minimum-weight perfect matching that is good on these sparse sets.
std::vector<std::pair<int32_t, int32_t>> pair_odd_nodes(ApexGraph& graph, const std::vector<int32_t>& odd) {
  std::unordered_map<uint64_t, double> known;
  std::unordered_map<int32_t, int> is_odd;
  for (int32_t n : odd) is_odd[n] = 1;
  struct Candidate {
    double d;
    int32_t a, b;
  };
  std::vector<Candidate> candidates;
  for (int32_t s : odd) {
    const auto goals = graph.search(s, 8, [&](int32_t n) { return is_odd.count(n) > 0; });
    for (const auto& [t, d] : goals) {
      const uint64_t k = pair_key(s, t);
      if (!known.count(k)) known[k] = d, candidates.push_back({d, std::min(s, t), std::max(s, t)});
    }
  }
  std::unordered_map<int32_t, int32_t> mate;
  auto greedy = [&](std::vector<Candidate>& c) {
    std::sort(c.begin(), c.end(), [](const Candidate& x, const Candidate& y) {
      return x.d != y.d ? x.d < y.d : (x.a != y.a ? x.a < y.a : x.b < y.b);
    });
    for (const Candidate& x : c)
      if (!mate.count(x.a) && !mate.count(x.b)) mate[x.a] = x.b, mate[x.b] = x.a;
  };
  greedy(candidates);
  // Leftovers: search further, among unmatched nodes only, until all are matched or unreachable.
  for (int round = 0; round < 64; ++round) {
    std::vector<int32_t> left;
    for (int32_t n : odd)
      if (!mate.count(n)) left.push_back(n);
    if (left.size() < 2) break;
    std::vector<Candidate> more;
    for (int32_t s : left) {
      const auto goals = graph.search(s, 1, [&](int32_t n) { return is_odd.count(n) && !mate.count(n); });
      for (const auto& [t, d] : goals) {
        known[pair_key(s, t)] = d;
        more.push_back({d, std::min(s, t), std::max(s, t)});
      }
    }
    if (more.empty()) break;
    greedy(more);
  }
  std::vector<std::pair<int32_t, int32_t>> pairs;
  for (int32_t n : odd)
    if (mate.count(n) && n < mate[n]) pairs.push_back({n, mate[n]});
  // 2-opt: replace (a,b),(c,d) by (a,c),(b,d) or (a,d),(b,c) when both new distances are known and
  // the sum is smaller.
  auto dist = [&](int32_t a, int32_t b) {
    auto it = known.find(pair_key(a, b));
    return it == known.end() ? std::numeric_limits<double>::infinity() : it->second;
  };
  std::unordered_map<int32_t, std::vector<std::pair<int32_t, double>>> near;
  for (const auto& [key, d] : known) {
    const int32_t x = int32_t(uint32_t(key >> 32)), y = int32_t(uint32_t(key));
    near[x].push_back({y, d});
    near[y].push_back({x, d});
  }
  for (auto& [n, list] : near) std::sort(list.begin(), list.end());  // deterministic scan order
  for (int sweep = 0; sweep < 8; ++sweep) {
    bool improved = false;
    std::unordered_map<int32_t, size_t> pair_of;
    for (size_t i = 0; i < pairs.size(); ++i) pair_of[pairs[i].first] = pair_of[pairs[i].second] = i;
    for (size_t i = 0; i < pairs.size(); ++i) {
      bool swapped = false;
      for (int side = 0; side < 2 && !swapped; ++side) {
        const int32_t a = side ? pairs[i].second : pairs[i].first;
        const int32_t b = side ? pairs[i].first : pairs[i].second;
        for (const auto& [c, dac] : near[a]) {
          auto pc = pair_of.find(c);
          if (pc == pair_of.end() || pc->second == i) continue;
          const size_t j = pc->second;
          const int32_t d = pairs[j].first == c ? pairs[j].second : pairs[j].first;
          if (dac + dist(b, d) + 1e-9 < dist(a, b) + dist(c, d)) {
            pairs[i] = {std::min(a, c), std::max(a, c)};
            pairs[j] = {std::min(b, d), std::max(b, d)};
            pair_of[a] = pair_of[c] = i;
            pair_of[b] = pair_of[d] = j;
            improved = swapped = true;
            break;
          }
        }
      }
    }
    if (!improved) break;
  }
  std::sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) {
    const double dx = dist(x.first, x.second), dy = dist(y.first, y.second);
    return dx != dy ? dx < dy : x < y;
  });
  return pairs;
}

}  // namespace

int64_t count_odd_nodes(const SurfaceMesh& mesh) {
  ApexGraph graph(const_cast<SurfaceMesh&>(mesh), nullptr, 0);
  return int64_t(graph.odd_nodes().size());
}

ParityRepairReport repair_parity(SurfaceMesh& mesh, const ReferenceSurface& reference, uint64_t seed) {
  ParityRepairReport report;
  ApexGraph graph(mesh, &reference, seed);
  std::vector<int32_t> odd = graph.odd_nodes();
  report.odd_nodes_before = int64_t(odd.size());
  const int64_t max_moves = 64 * std::max<int64_t>(1, report.odd_nodes_before) + 64;
  int64_t moves = 0;
  // Rounds of walks; the last two finish stuck walks by plain splits, whose far pairs are costly (bob
  // at 30,000 faces: 6 rounds left 230-330 splits, 12 rounds 145-152, and a better-shaped base).
  constexpr int kRounds = 12;
  for (int round = 0; round < kRounds && !odd.empty() && moves < max_moves; ++round) {
    const auto pairs = pair_odd_nodes(graph, odd);
    for (const auto& [s, t] : pairs) {
      // Walk from s to t one move at a time, re-planning on the changed mesh after each move.
      int32_t cur = s;
      std::vector<int32_t> visited = {s};
      // Bounded walk: a few steps more than the planned distance; a walk that circles (the changed
      // graph can let moves undo each other) stops early and is finished by plain splits.
      const auto plan = graph.search(s, 1, [&](int32_t n) { return n == t; });
      const int max_steps = plan.empty() ? 0 : 2 * int(std::ceil(plan[0].second)) + 6;
      for (int step = 0; step < max_steps && cur != t && moves < max_moves; ++step) {
        int32_t next = 0;
        if (!graph.step(cur, t, 3.0, visited, next)) break;
        ++moves;
        cur = next;
        if (std::count(visited.begin(), visited.end(), cur) >= 2) break;
        visited.push_back(cur);
      }
      // Stuck (every closer node already visited, or its moves invalid): finish by plain splits.
      // A stuck walk leaves its odd end for the next round, which pairs it afresh; only the last
      // rounds finish stuck walks by plain splits.
      if (cur != t && round >= kRounds - 2 && graph.split_path(cur, t)) cur = t;
      if (cur == t) ++report.pairs;
    }
    odd = graph.odd_nodes();
  }
  // Whatever the walks' move budget left is joined by plain splits, which always apply (moves blocked
  // by feature lines use the budget up faster: crease meshes at 11,500 faces were left uncoloured; the
  // shared smooth meshes' results at 2,000 and 8,000 faces are the same with and without this).
  if (!odd.empty()) {
    for (const auto& [s, t] : pair_odd_nodes(graph, odd))
      if (graph.split_path(s, t)) ++report.pairs;
    odd = graph.odd_nodes();
  }
  // Every valence even, a handle can still carry an odd dual cycle (dual_cycles.hpp): each round
  // splits a closed strip across one odd generator, then joins whatever odd nodes the strip's splits
  // left (two of its edges in one face) by plain splits.
  for (int round = 0; odd.empty(); ++round) {
    const OddCycleStrip strip = odd_cycle_strip(mesh);
    if (round == 0) report.odd_cycles_before = strip.odd;
    report.odd_cycles_after = strip.odd;
    if (strip.odd == 0 || strip.edges.empty() || round >= 2 * strip.generators + 4) break;
    for (const EH e : strip.edges) graph.split(e);
    report.cycle_splits += int64_t(strip.edges.size());
    odd = graph.odd_nodes();
    if (!odd.empty()) {
      for (const auto& [s, t] : pair_odd_nodes(graph, odd)) graph.split_path(s, t);
      odd = graph.odd_nodes();
    }
  }
  report.odd_nodes_after = int64_t(odd.size());
  report.splits = graph.moves_made[0] + report.cycle_splits;
  report.collapses = graph.moves_made[1];
  report.double_flips = graph.moves_made[2];
  report.unsplits = graph.moves_made[3];
  mesh.garbage_collection();
  return report;
}

}  // namespace surfsynth
