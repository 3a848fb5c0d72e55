#include "surfsynth/synthesis/coherent/coherence_sets.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <limits>
#include <queue>

#include "surfsynth/base/errors.hpp"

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

void gather_rotated(const Neighbourhoods& n, int32_t face, const FaceValues& values, int rho, float* out) {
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

float distance_in_place(const float* x, const float* weight, const Neighbourhoods& n, int32_t face,
                        const FaceValues& values, float limit) {
  const int32_t* nb = n.of(face);
  float acc = 0;
  for (int e = 0; e < n.size; e += 6) {  // 12 or 36 entries
    for (int i = e; i < e + 6; ++i) {
      const Rgb& a = values[nb[i]];
      const float d0 = x[3 * i] - a[0], d1 = x[3 * i + 1] - a[1], d2 = x[3 * i + 2] - a[2];
      const float d = d0 * d0 + d1 * d1 + d2 * d2;
      acc += weight ? weight[3 * i] * d : d;
    }
    if (acc > limit) return acc;
  }
  return acc;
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

struct CoherenceSets::Index {
  const Neighbourhoods* n = nullptr;
  const EligibleFaces* eligible = nullptr;
  std::array<const FaceValues*, 2> gaussian{};
  CoherenceSetOptions options;
  int dims = 0, p = 0;
  std::vector<float> basis, centre;
  Tree tree;
  mutable std::vector<int32_t> members;
  mutable std::vector<int8_t> rotations;
  mutable std::unique_ptr<std::atomic<uint8_t>[]> state;  // 0 not found, 1 being found, 2 found

  int32_t face_of(int32_t m) const { return eligible->faces[m % eligible->per_grid()]; }
  const FaceValues& values_of(int32_t m) const { return *gaussian[m / eligible->per_grid()]; }
  void project(const float* v, float* y) const {
    for (int k = 0; k < p; ++k) {
      float acc = 0;
      const float* b = basis.data() + size_t(k) * dims;
      for (int d = 0; d < dims; ++d) acc += b[d] * (v[d] - centre[d]);
      y[k] = acc;
    }
  }
};

CoherenceSets::CoherenceSets(const Neighbourhoods& n, const EligibleFaces& eligible,
                             const std::array<const FaceValues*, 2>& gaussian, const CoherenceSetOptions& options)
    : k_(options.k), index_(std::make_unique<Index>()) {
  if (options.k < 1 || options.k > 64) throw InputError("coherence k must be 1..64, got " + std::to_string(options.k));
  Index& ix = *index_;
  ix.n = &n;
  ix.eligible = &eligible;
  ix.gaussian = gaussian;
  ix.options = options;
  const int32_t count = eligible.count();
  ix.dims = 3 * n.size;
  ix.p = std::min(options.projected_dims, ix.dims);
  const int dims = ix.dims, p = ix.p;
  ix.members.assign(size_t(count) * k_, kNone);
  ix.rotations.assign(size_t(count) * k_, 0);
  ix.state = std::make_unique<std::atomic<uint8_t>[]>(size_t(count));
  for (int32_t m = 0; m < count; ++m) ix.state[m].store(0, std::memory_order_relaxed);
  if (count < 2) return;

  // Principal directions of the neighbourhoods (all three rotations) from an evenly spread subsample.
  const int32_t step = std::max<int32_t>(1, count / 6000);
  std::vector<int32_t> sample;
  for (int32_t m = 0; m < count; m += step) sample.push_back(m);
  Eigen::MatrixXd x(dims, 3 * sample.size());
  std::vector<float> buffer(dims);
  for (size_t s = 0; s < sample.size(); ++s)
    for (int rho = 0; rho < 3; ++rho) {
      gather_rotated(n, ix.face_of(sample[s]), ix.values_of(sample[s]), rho, buffer.data());
      for (int d = 0; d < dims; ++d) x(d, 3 * s + rho) = buffer[d];
    }
  const Eigen::VectorXd mean = x.rowwise().mean();
  x.colwise() -= mean;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(x * x.transpose());
  ix.basis.resize(size_t(p) * dims);
  for (int k = 0; k < p; ++k)
    for (int d = 0; d < dims; ++d) ix.basis[size_t(k) * dims + d] = float(eigen.eigenvectors()(d, dims - 1 - k));
  ix.centre.resize(dims);
  for (int d = 0; d < dims; ++d) ix.centre[d] = float(mean[d]);

  // Unrotated candidates in the tree; each candidate queries it three times, once per rotation.
  std::vector<float> y(size_t(count) * p);
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, count, 1024), [&](const tbb::blocked_range<int32_t>& r) {
    std::vector<float> v(dims);
    for (int32_t m = r.begin(); m < r.end(); ++m) {
      gather_rotated(n, ix.face_of(m), ix.values_of(m), 0, v.data());
      ix.project(v.data(), y.data() + size_t(m) * p);
    }
  });
  ix.tree.build(y, count, p);
}

CoherenceSets::~CoherenceSets() = default;

int64_t CoherenceSets::found() const {
  int64_t n = 0;
  for (int32_t m = 0; m < index_->eligible->count(); ++m) n += index_->state[m].load(std::memory_order_relaxed) == 2;
  return n;
}

CoherenceSets::Set CoherenceSets::of(int32_t m, Scratch& scratch) const {
  const Index& ix = *index_;
  const size_t at = size_t(m) * k_;
  uint8_t s = ix.state[m].load(std::memory_order_acquire);
  if (s == 0 && ix.state[m].compare_exchange_strong(s, 1, std::memory_order_acq_rel)) {
    find(m, ix.members.data() + at, ix.rotations.data() + at);
    ix.state[m].store(2, std::memory_order_release);
    s = 2;
  }
  if (s == 2) return {ix.members.data() + at, ix.rotations.data() + at};
  scratch.members.resize(k_);
  scratch.rotations.resize(k_);
  find(m, scratch.members.data(), scratch.rotations.data());
  return {scratch.members.data(), scratch.rotations.data()};
}

void CoherenceSets::find(int32_t m, int32_t* out, int8_t* rot) const {
  const Index& ix = *index_;
  const Neighbourhoods& n = *ix.n;
  const int dims = ix.dims, p = ix.p;
  std::fill(out, out + k_, kNone);
  std::fill(rot, rot + k_, int8_t(0));
  if (ix.eligible->count() < 2) return;
  const int shortlist = k_ + 2;  // tree hits re-ranked per rotation
  thread_local std::vector<float> v, q;
  thread_local std::vector<Hit> best;
  thread_local std::vector<std::pair<float, int32_t>> heap;  // (bound, node), a min-heap by bound
  thread_local std::vector<std::pair<Hit, int8_t>> ranked;
  v.resize(dims);
  q.resize(p);
  ranked.clear();
  for (int rho = 0; rho < 3; ++rho) {
    gather_rotated(n, ix.face_of(m), ix.values_of(m), rho, v.data());
    ix.project(v.data(), q.data());
    best.clear();
    heap.clear();
    heap.push_back({0.0f, 1});
    int visited = 0;
    while (!heap.empty() && visited < ix.options.leaves) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      size_t node = size_t(heap.back().second);
      const float bound = heap.back().first;
      heap.pop_back();
      if (best.size() == size_t(shortlist) && bound >= best.front().d) break;  // front: the worst kept
      while (ix.tree.nodes[node].axis >= 0) {
        const auto& nd = ix.tree.nodes[node];
        const float diff = q[nd.axis] - nd.split;
        const size_t near = diff < 0 ? 2 * node : 2 * node + 1;
        heap.push_back({std::max(bound, diff * diff), int32_t(near ^ 1)});
        std::push_heap(heap.begin(), heap.end(), std::greater<>());
        node = near;
      }
      ++visited;
      const auto& leaf = ix.tree.nodes[node];
      for (int32_t s = leaf.lo; s < leaf.hi; ++s) {
        const int32_t other = ix.tree.order[s];
        if (other == m) continue;
        const Hit h{squared(q.data(), ix.tree.points.data() + size_t(s) * p, p), other};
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
    // Re-rank the shortlist by the full distance, read in place.
    for (const Hit& h : best) {
      const float d = distance_in_place(v.data(), nullptr, n, ix.face_of(h.point), ix.values_of(h.point));
      ranked.push_back({Hit{d, h.point}, int8_t(rho)});
    }
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (!(b.first < a.first) && a.second < b.second);
  });
  int filled = 0;
  for (const auto& [h, rho] : ranked) {
    if (filled == k_) break;
    if (std::find(out, out + filled, h.point) != out + filled) continue;  // its best rotation only
    out[filled] = h.point;
    rot[filled] = rho;
    ++filled;
  }
}

}  // namespace surfsynth
