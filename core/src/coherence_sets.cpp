#include "surfsynth/coherence_sets.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <queue>

#include "surfsynth/errors.hpp"

namespace surfsynth {

EligibleFaces eligible_candidates(const Level& lattice, const Neighbourhoods& n) {
  const std::vector<uint8_t> eligible = eligible_faces(lattice, n);
  EligibleFaces out;
  out.index_of.assign(lattice.faces.size(), kNone);
  for (int32_t f = 0; f < lattice.face_count(); ++f)
    if (eligible[f]) {
      out.index_of[f] = out.per_grid();
      out.faces.push_back(f);
    }
  return out;
}

void gather_rotated(const Neighbourhoods& n, int32_t face, const FaceColours& values, int rho, float* out) {
  const int p = n.block();
  const int32_t* nb = n.of(face);
  for (int t = 0; t < 3; ++t)
    for (int i = 0; i < p; ++i) {
      const int32_t g = nb[((t + rho) % 3) * p + i];
      float* o = out + 3 * (t * p + i);
      if (g == kNone) {
        o[0] = o[1] = o[2] = 0.0f;
      } else {
        o[0] = values[g][0], o[1] = values[g][1], o[2] = values[g][2];
      }
    }
}

namespace {

constexpr int kLeafSize = 32;

float squared(const float* a, const float* b, int n) {
  float acc = 0;
  for (int i = 0; i < n; ++i) {
    const float e = a[i] - b[i];
    acc += e * e;
  }
  return acc;
}

// A k-d tree over P-dimensional points with median splits; node n has children 2n and 2n + 1.
struct Tree {
  int dims = 0;
  std::vector<int32_t> order;   // point of each slot, leaves contiguous
  std::vector<float> points;    // slot-ordered copies, dims per slot
  struct Node {
    int32_t lo = 0, hi = 0;
    int8_t axis = -1;  // -1: leaf
    float split = 0;
  };
  std::vector<Node> nodes;

  void build(const std::vector<float>& y, int32_t count, int p) {
    dims = p;
    order.resize(count);
    for (int32_t i = 0; i < count; ++i) order[i] = i;
    int32_t leaves = 1;
    while (int64_t(leaves) * kLeafSize < count) leaves *= 2;
    nodes.assign(size_t(4) * leaves, Node{});
    split(y, 1, 0, count, 0);
    points.resize(size_t(count) * p);
    tbb::parallel_for(int32_t(0), count, [&](int32_t s) {
      std::copy_n(y.data() + size_t(order[s]) * p, p, points.data() + size_t(s) * p);
    });
  }

  void split(const std::vector<float>& y, size_t node, int32_t lo, int32_t hi, int depth) {
    Node& nd = nodes[node];
    nd.lo = lo, nd.hi = hi;
    if (hi - lo <= kLeafSize) return;
    // The axis of largest spread; ties go to the lower axis.
    int axis = 0;
    float best = -1;
    for (int d = 0; d < dims; ++d) {
      float a = std::numeric_limits<float>::infinity(), b = -a;
      for (int32_t s = lo; s < hi; ++s) {
        const float v = y[size_t(order[s]) * dims + d];
        a = std::min(a, v), b = std::max(b, v);
      }
      if (b - a > best) best = b - a, axis = d;
    }
    const int32_t mid = lo + (hi - lo) / 2;
    std::nth_element(order.begin() + lo, order.begin() + mid, order.begin() + hi, [&](int32_t u, int32_t v) {
      const float a = y[size_t(u) * dims + axis], b = y[size_t(v) * dims + axis];
      return a != b ? a < b : u < v;
    });
    nd.axis = int8_t(axis);
    nd.split = y[size_t(order[mid]) * dims + axis];
    if (depth < 6)
      tbb::parallel_invoke([&] { split(y, 2 * node, lo, mid, depth + 1); },
                           [&] { split(y, 2 * node + 1, mid, hi, depth + 1); });
    else {
      split(y, 2 * node, lo, mid, depth + 1);
      split(y, 2 * node + 1, mid, hi, depth + 1);
    }
  }
};

struct Hit {
  float d = 0;
  int32_t point = kNone;
  bool operator<(const Hit& o) const { return d != o.d ? d < o.d : point < o.point; }
};

}  // namespace

CoherenceSets build_coherence_sets(const Neighbourhoods& n, const EligibleFaces& eligible,
                                   const std::array<const FaceColours*, 2>& gaussian,
                                   const CoherenceSetOptions& options) {
  if (options.k < 1 || options.k > 64) throw InputError("coherence k must be 1..64, got " + std::to_string(options.k));
  const int32_t count = eligible.count(), per_grid = eligible.per_grid();
  const int dims = 3 * n.size;
  const int p = std::min(options.projected_dims, dims);
  CoherenceSets sets;
  sets.k = options.k;
  sets.members.assign(size_t(count) * sets.k, kNone);
  sets.rotations.assign(size_t(count) * sets.k, 0);
  if (count < 2) return sets;
  auto face_of = [&](int32_t m) { return eligible.faces[m % per_grid]; };
  auto values_of = [&](int32_t m) -> const FaceColours& { return *gaussian[m / per_grid]; };

  // Principal directions of the neighbourhoods (all three rotations) from an evenly spread subsample.
  const int32_t step = std::max<int32_t>(1, count / 6000);
  std::vector<int32_t> sample;
  for (int32_t m = 0; m < count; m += step) sample.push_back(m);
  Eigen::MatrixXd x(dims, 3 * sample.size());
  std::vector<float> buffer(dims);
  for (size_t s = 0; s < sample.size(); ++s)
    for (int rho = 0; rho < 3; ++rho) {
      gather_rotated(n, face_of(sample[s]), values_of(sample[s]), rho, buffer.data());
      for (int d = 0; d < dims; ++d) x(d, 3 * s + rho) = buffer[d];
    }
  const Eigen::VectorXd mean = x.rowwise().mean();
  x.colwise() -= mean;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(x * x.transpose());
  std::vector<float> basis(size_t(p) * dims);
  for (int k = 0; k < p; ++k)
    for (int d = 0; d < dims; ++d) basis[size_t(k) * dims + d] = float(eigen.eigenvectors()(d, dims - 1 - k));
  std::vector<float> centre(dims);
  for (int d = 0; d < dims; ++d) centre[d] = float(mean[d]);
  auto project = [&](const float* v, float* y) {
    for (int k = 0; k < p; ++k) {
      float acc = 0;
      const float* b = basis.data() + size_t(k) * dims;
      for (int d = 0; d < dims; ++d) acc += b[d] * (v[d] - centre[d]);
      y[k] = acc;
    }
  };

  // Unrotated candidates in the tree; each candidate queries it three times, once per rotation.
  std::vector<float> y(size_t(count) * p);
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, count, 1024), [&](const tbb::blocked_range<int32_t>& r) {
    std::vector<float> v(dims);
    for (int32_t m = r.begin(); m < r.end(); ++m) {
      gather_rotated(n, face_of(m), values_of(m), 0, v.data());
      project(v.data(), y.data() + size_t(m) * p);
    }
  });
  Tree tree;
  tree.build(y, count, p);
  y.clear();
  y.shrink_to_fit();

  const int shortlist = 2 * sets.k;
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, count, 256), [&](const tbb::blocked_range<int32_t>& r) {
    std::vector<float> v(dims), w(dims), q(p);
    std::vector<Hit> best;
    std::vector<std::pair<float, int32_t>> heap;  // (bound, node), a min-heap by bound
    std::vector<std::pair<Hit, int8_t>> ranked;
    for (int32_t m = r.begin(); m < r.end(); ++m) {
      ranked.clear();
      for (int rho = 0; rho < 3; ++rho) {
        gather_rotated(n, face_of(m), values_of(m), rho, v.data());
        project(v.data(), q.data());
        best.clear();
        heap.clear();
        heap.push_back({0.0f, 1});
        int visited = 0;
        while (!heap.empty() && visited < options.leaves) {
          std::pop_heap(heap.begin(), heap.end(), std::greater<>());
          size_t node = size_t(heap.back().second);
          const float bound = heap.back().first;
          heap.pop_back();
          if (best.size() == size_t(shortlist) && bound >= best.front().d) break;  // front: the worst kept
          while (tree.nodes[node].axis >= 0) {
            const auto& nd = tree.nodes[node];
            const float diff = q[nd.axis] - nd.split;
            const size_t near = diff < 0 ? 2 * node : 2 * node + 1;
            heap.push_back({std::max(bound, diff * diff), int32_t(near ^ 1)});
            std::push_heap(heap.begin(), heap.end(), std::greater<>());
            node = near;
          }
          ++visited;
          const auto& leaf = tree.nodes[node];
          for (int32_t s = leaf.lo; s < leaf.hi; ++s) {
            const int32_t other = tree.order[s];
            if (other == m) continue;
            const Hit h{squared(q.data(), tree.points.data() + size_t(s) * p, p), other};
            if (best.size() < size_t(shortlist)) {
              best.push_back(h);
              std::push_heap(best.begin(), best.end());
            } else if (h < best.front()) {
              std::pop_heap(best.begin(), best.end());
              best.back() = h;
              std::push_heap(best.begin(), best.end());
            }
          }
        }
        // Re-rank the shortlist by the full distance.
        for (const Hit& h : best) {
          gather_rotated(n, face_of(h.point), values_of(h.point), 0, w.data());
          ranked.push_back({Hit{squared(v.data(), w.data(), dims), h.point}, int8_t(rho)});
        }
      }
      std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
        return a.first < b.first || (!(b.first < a.first) && a.second < b.second);
      });
      int32_t* out = sets.members.data() + size_t(m) * sets.k;
      int8_t* rot = sets.rotations.data() + size_t(m) * sets.k;
      int filled = 0;
      for (const auto& [h, rho] : ranked) {
        if (filled == sets.k) break;
        if (std::find(out, out + filled, h.point) != out + filled) continue;  // its best rotation only
        out[filled] = h.point;
        rot[filled] = rho;
        ++filled;
      }
    }
  });
  return sets;
}

}  // namespace surfsynth
