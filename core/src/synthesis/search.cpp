#include "surfsynth/synthesis/search.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "surfsynth/base/cpu_features.hpp"
#ifdef SURFSYNTH_X86_64
#include <immintrin.h>
#endif

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "surfsynth/base/errors.hpp"

namespace surfsynth {

namespace {

constexpr int32_t kCovarianceSample = 8192;  // any orthonormal basis gives valid bounds: a sample will do
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kMaxBatch = 32;  // queries bounded together in SIMD lanes

// Candidate m's vector as seen by a query compared unrotated: the query's rotation rho puts its block
// (t + rho) mod 3 against block t of the candidate, so the candidate's block t moves to (t + rho) mod 3.
// A masked index keeps only the entries present in its pattern, as a masked query does.
void rotated_vector(const CandidateSet& candidates, const std::vector<uint8_t>& present, int32_t m, int rho,
                    double* out) {
  const float* a = candidates.vectors.data() + size_t(m) * candidates.stride;
  const int block = candidates.size;  // floats per block: p faces of RGB, 3p
  std::fill(out, out + candidates.stride, 0.0);
  for (int t = 0; t < 3; ++t)
    for (int i = 0; i < block; ++i) {
      const int to = ((t + rho) % 3) * block + i;
      if (present.empty() || present[to]) out[to] = a[t * block + i];
    }
}

struct Projection {
  std::array<float, kFineDims> y;
  float residual_box = 0, residual_coarse = 0, residual_fine = 0;
  double norm2 = 0;
};

// Stores the coordinates y (kFineDims) and the norms of what the first 8, 16 and all 32 directions
// leave out of p.norm2.
void set_coordinates(Projection& p, const double* y) {
  double box = 0, coarse = 0, all = 0;
  for (int k = 0; k < kFineDims; ++k) {
    p.y[k] = float(y[k]);
    all += y[k] * y[k];
    if (k < kBoxDims) box += y[k] * y[k];
    if (k < kCoarseDims) coarse += y[k] * y[k];
  }
  p.residual_box = float(std::sqrt(std::max(0.0, p.norm2 - box)));
  p.residual_coarse = float(std::sqrt(std::max(0.0, p.norm2 - coarse)));
  p.residual_fine = float(std::sqrt(std::max(0.0, p.norm2 - all)));
}

// y = basis (x - mean).
Projection project(const SearchIndex& index, const double* x) {
  thread_local std::vector<double> d;
  d.resize(index.stride);
  Projection p;
  for (int i = 0; i < index.stride; ++i) {
    d[i] = x[i] - index.mean[i];
    p.norm2 += d[i] * d[i];
  }
  double y[kFineDims];
  for (int k = 0; k < kFineDims; ++k) {
    const double* b = index.basis.data() + size_t(k) * index.stride;
    double acc[4] = {0, 0, 0, 0};  // independent lanes: vectorised, and the same sum every time
    for (int i = 0; i < index.stride; i += 4)
      for (int l = 0; l < 4; ++l) acc[l] += b[i + l] * d[i + l];
    y[k] = (acc[0] + acc[1]) + (acc[2] + acc[3]);
  }
  set_coordinates(p, y);
  return p;
}

// The query compared unrotated, reduced to the entries the index keeps.
Projection project_query(const SearchIndex& index, const Query& q) {
  thread_local std::vector<double> x;
  x.assign(q.rotated[0].begin(), q.rotated[0].end());
  if (!index.present.empty())
    for (int i = 0; i < index.stride; ++i)
      if (!index.present[i]) x[i] = 0;
  return project(index, x.data());
}

// The query's coordinates as the leaf boxes and the coarse rows see them.
void query_rows(const Projection& p, float* box, float* coarse) {
  for (int k = 0; k < kBoxDims; ++k) box[k] = p.y[k];
  box[kBoxDims] = p.residual_box;
  for (int k = 0; k < kCoarseDims; ++k) coarse[k] = p.y[k];
  coarse[kCoarseDims] = p.residual_coarse;
}

// Penalised bounds of every leaf: the distance from the query to the leaf's box in the 8 coordinates
// and the residual norm, less the slack, times the leaf's smallest penalty.
[[gnu::always_inline]] inline void leaf_bounds_body(const SearchIndex& index, const float* x, float slack,
                                                    float* __restrict out) {
  const int32_t n = index.leaf_count;
  const float* __restrict lo = index.leaf_lo.data();
  const float* __restrict hi = index.leaf_hi.data();
  const float* __restrict f = index.leaf_factor.data();
  for (int32_t l = 0; l < n; ++l) {
    float s = 0;
#pragma GCC unroll 9
    for (int k = 0; k < kBoxRows; ++k) {
      // max(0, t) = (t + |t|) / 2 exactly; written so because it vectorises without fast-math.
      const float below = lo[size_t(k) * n + l] - x[k], above = x[k] - hi[size_t(k) * n + l];
      const float d = 0.5f * (below + std::fabs(below)) + 0.5f * (above + std::fabs(above));
      s += d * d;
    }
    out[l] = (s - slack) * f[l];
  }
}

// The loop above compiled twice, for the baseline and for AVX2 (the compiler vectorises it), and picked
// once per process.
void leaf_bounds_portable(const SearchIndex& index, const float* x, float slack, float* __restrict out) {
  leaf_bounds_body(index, x, slack, out);
}
#ifdef SURFSYNTH_X86_64
__attribute__((target("avx2"))) void leaf_bounds_avx2(const SearchIndex& index, const float* x, float slack,
                                                      float* __restrict out) {
  leaf_bounds_body(index, x, slack, out);
}
#endif
using LeafBounds = void (*)(const SearchIndex&, const float*, float, float*);
const LeafBounds leaf_bounds = SURFSYNTH_PICK_AVX2(leaf_bounds);

// Penalised coarse bounds of the 32 points of one leaf into out, and the mask of those below limit; x
// holds the query's 16 coordinates and residual. Portable code and an AVX2 version picked at run time
// (only pruning depends on them: any version gives the same results).
uint32_t coarse_pass_portable(const float* __restrict rows, const float* __restrict factor, const float* x,
                              float slack, float limit, float* __restrict out) {
  float acc[kLeafSize];
  const float* r = rows + kCoarseDims * kLeafSize;  // the residual row
  for (int s = 0; s < kLeafSize; ++s) {
    const float e = x[kCoarseDims] - r[s];
    acc[s] = e * e;
  }
  for (int k = 0; k < kCoarseDims; ++k) {
    const float* c = rows + k * kLeafSize;
    for (int s = 0; s < kLeafSize; ++s) {
      const float d = x[k] - c[s];
      acc[s] += d * d;
    }
  }
  uint32_t mask = 0;
  for (int s = 0; s < kLeafSize; ++s) {
    out[s] = (acc[s] - slack) * factor[s];
    mask |= uint32_t(out[s] < limit) << s;
  }
  return mask;
}

#ifdef SURFSYNTH_X86_64
__attribute__((target("avx2"))) uint32_t coarse_pass_avx2(const float* __restrict rows,
                                                          const float* __restrict factor, const float* x,
                                                          float slack, float limit, float* __restrict out) {
  static_assert(kLeafSize == 32, "four lanes of eight");
  const __m256 sl = _mm256_set1_ps(slack), lim = _mm256_set1_ps(limit);
  __m256 acc[4];
  for (int v = 0; v < 4; ++v) acc[v] = _mm256_setzero_ps();
  // The first 8 coordinates alone already bound the distance: most leaves stop there. (Rows 8..16,
  // the last the residual, add the rest the same way.)
  for (int k = 0; k < kCoarseRows; ++k) {
    const __m256 xk = _mm256_set1_ps(x[k]);
    for (int v = 0; v < 4; ++v) {
      const __m256 d = _mm256_sub_ps(xk, _mm256_loadu_ps(rows + k * kLeafSize + 8 * v));
      acc[v] = _mm256_add_ps(acc[v], _mm256_mul_ps(d, d));
    }
    if (k + 1 == kBoxDims) {
      __m256 any = _mm256_setzero_ps();
      for (int v = 0; v < 4; ++v)
        any = _mm256_or_ps(
            any, _mm256_cmp_ps(_mm256_mul_ps(_mm256_sub_ps(acc[v], sl), _mm256_loadu_ps(factor + 8 * v)), lim,
                               _CMP_LT_OQ));
      if (_mm256_movemask_ps(any) == 0) {
        for (int v = 0; v < 4; ++v) _mm256_storeu_ps(out + 8 * v, lim);
        return 0;
      }
    }
  }
  uint32_t mask = 0;
  for (int v = 0; v < 4; ++v) {
    const __m256 b = _mm256_mul_ps(_mm256_sub_ps(acc[v], sl), _mm256_loadu_ps(factor + 8 * v));
    _mm256_storeu_ps(out + 8 * v, b);
    mask |= uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(b, lim, _CMP_LT_OQ))) << (8 * v);
  }
  return mask;
}

#endif
using CoarsePass = uint32_t (*)(const float*, const float*, const float*, float, float, float*);
const CoarsePass coarse_pass = SURFSYNTH_PICK_AVX2(coarse_pass);

float fine_bound(const SearchIndex& index, const Projection& p, int32_t s) {
  const float* y = index.fine.data() + size_t(s) * kFineDims;
  const float e = p.residual_fine - index.residual_fine[s];
  float acc[8] = {e * e, 0, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < kFineDims; k += 8)
    for (int l = 0; l < 8; ++l) {
      const float d = p.y[k + l] - y[k + l];
      acc[l] += d * d;
    }
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// Inserts candidate m's choice unless the list already ranks it (a candidate is in the index three times).
void insert(RankedList& list, int top, const Ranked& r) {
  for (int i = 0; i < list.size; ++i)
    if (list.entries[i].choice.candidate == r.choice.candidate) {
      if (!(r.choice < list.entries[i].choice)) return;
      for (int j = i; j + 1 < list.size; ++j) list.entries[j] = list.entries[j + 1];  // re-inserted below
      --list.size;
      break;
    }
  if (list.size == top && !(r.choice < list.entries[top - 1].choice)) return;
  int i = std::min(list.size, top - 1);
  while (i > 0 && r.choice < list.entries[i - 1].choice) {
    list.entries[i] = list.entries[i - 1];
    --i;
  }
  list.entries[i] = r;
  list.size = std::min(list.size + 1, top);
}

double threshold(const RankedList& list, int top) {
  return list.size == top ? list.entries[top - 1].choice.score : std::numeric_limits<double>::infinity();
}

// The threshold as a float no smaller than it, for comparisons with float bounds.
float threshold_above(const RankedList& list, int top) {
  const double t = threshold(list, top);
  float f = float(t);
  if (double(f) < t) f = std::nextafter(f, kInf);
  return f;
}

// Visits leaf l for one query: points whose coarse, then fine bound can still beat the list's threshold
// get the exact distance. `limit` is at most threshold_above(list, top), kept current.
void visit_leaf(const CandidateSet& candidates, const SearchIndex& index, const Query& q, const Projection& p,
                const float* coarse, float slack, const std::vector<double>& factor, int top, int32_t l,
                RankedList& list, float& limit, SearchStats& stats) {
  float member[kLeafSize];
  ++stats.leaves_visited;
  stats.coarse_evaluations += kLeafSize;
  const uint32_t pass = coarse_pass(index.coarse.data() + size_t(l) * kCoarseRows * kLeafSize,
                                    index.factor.data() + size_t(l) * kLeafSize, coarse, slack, limit, member);
  // The survivors' fine rows are scattered in memory: fetch them all before using any.
  for (uint32_t bits = pass; bits; bits &= bits - 1) {
    const int32_t s = l * kLeafSize + __builtin_ctz(bits);
    __builtin_prefetch(index.fine.data() + size_t(s) * kFineDims);
    __builtin_prefetch(index.fine.data() + size_t(s) * kFineDims + 16);
    __builtin_prefetch(index.residual_fine.data() + s);
  }
  for (uint32_t bits = pass; bits; bits &= bits - 1) {
    const int lane = __builtin_ctz(bits);
    const int32_t s = l * kLeafSize + lane;
    if (!(member[lane] < limit)) continue;
    ++stats.fine_evaluations;
    if (!((fine_bound(index, p, s) - slack) * index.factor[s] < limit)) continue;
    ++stats.exact_evaluations;
    const int32_t m = index.point_candidate[s];
    const int rho = index.point_rotation[s];
    float d[3];
    distances(q, candidates.vectors.data() + size_t(m) * candidates.stride, d);
    insert(list, top, {{double(d[rho]) * factor[m], m, rho}, d[rho]});
    limit = std::min(limit, threshold_above(list, top));  // never above a limit passed in
  }
}

// Median splits of slots [begin, end) on the widest of the 8 coordinates, at multiples of a leaf; node
// `node` (heap numbering) records the split.
void split(SearchIndex& index, std::vector<int32_t>& order, const std::vector<Projection>& y, int32_t begin,
           int32_t end, int32_t node) {
  if (end - begin <= kLeafSize) {
    index.splits[node] = {-1, 0.0f, begin / kLeafSize};
    return;
  }
  std::array<float, kBoxDims> lo, hi;
  lo.fill(kInf);
  hi.fill(-kInf);
  for (int32_t s = begin; s < end; ++s)
    for (int k = 0; k < kBoxDims; ++k) {
      lo[k] = std::min(lo[k], y[order[s]].y[k]);
      hi[k] = std::max(hi[k], y[order[s]].y[k]);
    }
  int axis = 0;
  for (int k = 1; k < kBoxDims; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  const int32_t half_leaves = (end - begin + kLeafSize - 1) / kLeafSize / 2;
  const int32_t mid = begin + std::max<int32_t>(1, half_leaves) * kLeafSize;
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](int32_t a, int32_t b) {
    return y[a].y[axis] != y[b].y[axis] ? y[a].y[axis] < y[b].y[axis] : a < b;
  });
  index.splits[node] = {int8_t(axis), y[order[mid]].y[axis], -1};
  // The halves are disjoint: splitting them concurrently gives the same order.
  if (end - begin > 8192)
    tbb::parallel_invoke([&] { split(index, order, y, begin, mid, 2 * node); },
                         [&] { split(index, order, y, mid, end, 2 * node + 1); });
  else {
    split(index, order, y, begin, mid, 2 * node);
    split(index, order, y, mid, end, 2 * node + 1);
  }
}

}  // namespace

void SearchStats::add(const SearchStats& o) {
  queries += o.queries;
  leaves_visited += o.leaves_visited;
  coarse_evaluations += o.coarse_evaluations;
  fine_evaluations += o.fine_evaluations;
  exact_evaluations += o.exact_evaluations;
}

bool serves(const SearchIndex& index, const Query& q) {
  if (index.present.empty()) return q.complete;
  if (int(index.present.size()) != q.stride) return false;
  for (int i = 0; i < q.stride; ++i)
    if (index.present[i] && q.weight[0][i] == 0.0f) return false;
  return true;
}

SearchIndex build_search_index(const CandidateSet& candidates, const std::vector<uint8_t>& present, int rotations) {
  SURFSYNTH_CHECK(rotations == 1 || rotations == 3, "an index holds one or three rotations per candidate");
  SearchIndex index;
  index.present = present;
  index.rotations = rotations;
  const int D = candidates.stride;
  const int32_t M = candidates.count();
  const int32_t R = rotations;
  const int32_t points = R * M;
  index.stride = D;
  SURFSYNTH_CHECK(M > 0 && D >= kFineDims && D % 4 == 0, "search index needs candidates of at least 32 values");
  SURFSYNTH_CHECK(present.empty() || int(present.size()) == D, "wildcard pattern of the wrong length");

  // Mean and covariance of an evenly spaced sample of the points: deterministic, and exact bounds need
  // no optimal basis.
  const int32_t step = std::max<int32_t>(1, points / kCovarianceSample);
  std::vector<int32_t> sample;
  for (int32_t p = 0; p < points; p += step) sample.push_back(p);
  Eigen::MatrixXd centred(D, sample.size());
  std::vector<double> x(D);
  for (size_t s = 0; s < sample.size(); ++s) {
    rotated_vector(candidates, present, sample[s] / R, sample[s] % R, x.data());
    for (int i = 0; i < D; ++i) centred(i, s) = x[i];
  }
  const Eigen::VectorXd mean = centred.rowwise().mean();
  centred.colwise() -= mean;
  index.mean.assign(mean.data(), mean.data() + D);
  const Eigen::MatrixXd covariance = centred * centred.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  index.basis.resize(size_t(kFineDims) * D);
  for (int k = 0; k < kFineDims; ++k) {
    const Eigen::VectorXd v = eigen.eigenvectors().col(D - 1 - k);  // eigenvalues ascend
    for (int i = 0; i < D; ++i) index.basis[size_t(k) * D + i] = v(i);
  }

  // Projections of every point p = 3 m + rho, a block of points per matrix product.
  std::vector<Projection> y(points);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> basis(
      index.basis.data(), kFineDims, D);
  constexpr int32_t kBlock = 1024;
  tbb::parallel_for(int32_t(0), (points + kBlock - 1) / kBlock, [&](int32_t block) {
    const int32_t from = block * kBlock, count = std::min(kBlock, points - from);
    Eigen::MatrixXd x(D, count);
    for (int32_t c = 0; c < count; ++c)
      rotated_vector(candidates, present, (from + c) / R, (from + c) % R, x.col(c).data());
    x.colwise() -= mean;
    const Eigen::MatrixXd coordinates = basis * x;
    for (int32_t c = 0; c < count; ++c) {
      Projection& p = y[from + c];
      p.norm2 = x.col(c).squaredNorm();
      set_coordinates(p, coordinates.col(c).data());
    }
  });
  index.max_norm2 = 0;
  for (const Projection& p : y) index.max_norm2 = std::max(index.max_norm2, p.norm2);

  // Leaves, then every per-point array in slot order so that a leaf is contiguous in memory.
  std::vector<int32_t> order(points);
  std::iota(order.begin(), order.end(), 0);
  const int32_t leaves = (points + kLeafSize - 1) / kLeafSize;
  int32_t heap = 2;  // halves differ by at most a leaf: the depth is at most ceil(log2(leaves))
  while (heap < 2 * leaves) heap *= 2;
  index.splits.assign(2 * size_t(heap), SplitNode{});
  split(index, order, y, 0, points, 1);
  const int32_t slots = leaves * kLeafSize;
  index.leaf_count = leaves;
  index.point_candidate.assign(slots, -1);
  index.point_rotation.assign(slots, 0);
  index.slot_of.assign(M, {-1, -1, -1});
  index.coarse.assign(size_t(slots) * kCoarseRows, 0.0f);
  index.fine.assign(size_t(slots) * kFineDims, 0.0f);
  index.residual_fine.assign(slots, kInf);
  index.leaf_lo.assign(size_t(kBoxRows) * leaves, kInf);
  index.leaf_hi.assign(size_t(kBoxRows) * leaves, -kInf);
  tbb::parallel_for(int32_t(0), leaves, [&](int32_t l) {
    float* rows = index.coarse.data() + size_t(l) * kCoarseRows * kLeafSize;
    std::fill(rows + kCoarseDims * kLeafSize, rows + kCoarseRows * kLeafSize, kInf);  // padding never passes
    for (int32_t s = l * kLeafSize; s < std::min(points, (l + 1) * kLeafSize); ++s) {
      const int32_t p = order[s];
      const Projection& q = y[p];
      index.point_candidate[s] = p / R;
      index.point_rotation[s] = int8_t(p % R);
      index.slot_of[p / R][p % R] = s;
      const int lane = s - l * kLeafSize;
      for (int k = 0; k < kCoarseRows; ++k)
        rows[k * kLeafSize + lane] = k < kCoarseDims ? q.y[k] : q.residual_coarse;
      for (int k = 0; k < kBoxRows; ++k) {
        const float v = k < kBoxDims ? q.y[k] : q.residual_box;
        float& lo = index.leaf_lo[size_t(k) * leaves + l];
        float& hi = index.leaf_hi[size_t(k) * leaves + l];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      std::copy(q.y.begin(), q.y.end(), index.fine.begin() + size_t(s) * kFineDims);
      index.residual_fine[s] = q.residual_fine;
    }
  });
  index.factor.assign(slots, 1.0f);
  index.leaf_factor.assign(leaves, 1.0f);
  return index;
}

void update_factors(SearchIndex& index, const std::vector<float>& factor_lower, int32_t changed) {
  auto refresh_leaf = [&](int32_t l) {
    float lo = kInf;
    for (int32_t s = l * kLeafSize; s < (l + 1) * kLeafSize; ++s)
      if (index.point_candidate[s] >= 0) lo = std::min(lo, index.factor[s]);
    index.leaf_factor[l] = lo;
  };
  if (changed >= 0) {
    for (int32_t s : index.slot_of[changed])
      if (s >= 0) index.factor[s] = factor_lower[changed];
    for (int32_t s : index.slot_of[changed])
      if (s >= 0) refresh_leaf(s / kLeafSize);
    return;
  }
  tbb::parallel_for(int32_t(0), index.leaf_count, [&](int32_t l) {
    for (int32_t s = l * kLeafSize; s < (l + 1) * kLeafSize; ++s)
      if (index.point_candidate[s] >= 0) index.factor[s] = factor_lower[index.point_candidate[s]];
    refresh_leaf(l);
  });
}

namespace {

// q turned by rho: its rotation rho + t compared as rotation t (an unrotated index's query).
void turn_query(const Query& q, int rho, Query& out) {
  out.stride = q.stride;
  out.complete = q.complete;
  for (int t = 0; t < 3; ++t) {
    out.rotated[t] = q.rotated[(rho + t) % 3];
    out.weight[t] = q.weight[(rho + t) % 3];
  }
}

// The search as the index holds its points: the query unrotated against every (candidate, rotation)
// point. Only scores below `limit` are looked for (a list found so far can pass its threshold).
RankedList top_as_held(const CandidateSet& candidates, const SearchIndex& index, const Query& q,
                       const std::vector<double>& factor, int top, SearchStats& stats, float limit = kInf) {
  RankedList list;
  if (!serves(index, q)) {
    const Choice c = best_candidate(candidates, q, factor);
    float d[3];
    distances(q, candidates.vectors.data() + size_t(c.candidate) * candidates.stride, d);
    list.size = 1;
    list.entries[0] = {c, d[c.rotation]};
    return list;
  }
  ++stats.queries;
  const Projection p = project_query(index, q);
  float box[kBoxRows], coarse[kCoarseRows];
  query_rows(p, box, coarse);
  // Float rounding of the bounds stays far below this; it only lets a few more points through.
  const float slack = float(1e-5 * (1.0 + p.norm2 + index.max_norm2));
  thread_local std::vector<float> bound;
  bound.resize(index.leaf_count);
  leaf_bounds(index, box, slack, bound.data());

  auto visit = [&](int32_t l) { visit_leaf(candidates, index, q, p, coarse, slack, factor, top, l, list, limit, stats); };
  // The most promising leaf first gives a tight threshold early; then every leaf whose bound can still
  // beat it, in order. Scan order changes only the work, never the (totally ordered) result.
  const int32_t first = int32_t(std::min_element(bound.begin(), bound.end()) - bound.begin());
  visit(first);
  for (int32_t l = 0; l < index.leaf_count; ++l)
    if (l != first && bound[l] < limit) visit(l);
  return list;
}

}  // namespace

RankedList fast_top_candidates(const CandidateSet& candidates, const SearchIndex& index, const Query& q,
                               const std::vector<double>& factor, int top, SearchStats& stats) {
  SURFSYNTH_CHECK(top >= 1 && top <= kMaxTop, "ranked list length out of range");
  RankedList list;
  if (index.rotations == 1 && serves(index, q)) {
    // Candidates held unrotated: each rotation of the query is searched, below the threshold of the
    // lists merged so far; a candidate's best rotation is in that rotation's list whenever it belongs
    // in the merged one.
    thread_local Query turned;
    for (int rho = 0; rho < 3; ++rho) {
      turn_query(q, rho, turned);
      const RankedList part = top_as_held(candidates, index, turned, factor, top, stats, threshold_above(list, top));
      for (int e = 0; e < part.size; ++e) {
        Ranked r = part.entries[e];
        r.choice.rotation = rho;
        insert(list, top, r);
      }
    }
    return list;
  }
  return top_as_held(candidates, index, q, factor, top, stats);
}

namespace {

// One query of a batch: its projection, box coordinates, slack and ranked list so far.
struct BatchQuery {
  const Query* query = nullptr;
  Projection p;
  float box[kBoxRows], coarse[kCoarseRows];
  float slack = 0;
  RankedList list;
  float limit = kInf;  // threshold_above(list)
};

int32_t home_leaf(const SearchIndex& index, const float* box) {
  int32_t node = 1;
  while (index.splits[node].axis >= 0)
    node = 2 * node + (box[index.splits[node].axis] < index.splits[node].value ? 0 : 1);
  return index.splits[node].leaf;
}

// The mask of the batch's queries (at most 32, box rows by dimension: x[k * kMaxBatch + b]) for which
// the penalised bound of leaf l's box is below their limit. Padding queries have limit -inf.
uint32_t leaf_pass_portable(const SearchIndex& index, int32_t l, const float* __restrict x,
                            const float* __restrict slack, const float* __restrict limit) {
  const int32_t n = index.leaf_count;
  float acc[kMaxBatch] = {};
  for (int k = 0; k < kBoxRows; ++k) {
    const float lo = index.leaf_lo[size_t(k) * n + l], hi = index.leaf_hi[size_t(k) * n + l];
    const float* xk = x + k * kMaxBatch;
    for (int b = 0; b < kMaxBatch; ++b) {
      const float d = std::max(0.0f, lo - xk[b]) + std::max(0.0f, xk[b] - hi);
      acc[b] += d * d;
    }
  }
  const float f = index.leaf_factor[l];
  uint32_t mask = 0;
  for (int b = 0; b < kMaxBatch; ++b) mask |= uint32_t((acc[b] - slack[b]) * f < limit[b]) << b;
  return mask;
}

#ifdef SURFSYNTH_X86_64
__attribute__((target("avx2"))) uint32_t leaf_pass_avx2(const SearchIndex& index, int32_t l,
                                                        const float* __restrict x, const float* __restrict slack,
                                                        const float* __restrict limit) {
  static_assert(kMaxBatch == 32, "four lanes of eight");
  const int32_t n = index.leaf_count;
  const __m256 zero = _mm256_setzero_ps();
  __m256 acc[4] = {zero, zero, zero, zero};
  for (int k = 0; k < kBoxRows; ++k) {
    const __m256 lo = _mm256_set1_ps(index.leaf_lo[size_t(k) * n + l]);
    const __m256 hi = _mm256_set1_ps(index.leaf_hi[size_t(k) * n + l]);
    for (int v = 0; v < 4; ++v) {
      const __m256 xk = _mm256_loadu_ps(x + k * kMaxBatch + 8 * v);
      const __m256 d = _mm256_add_ps(_mm256_max_ps(zero, _mm256_sub_ps(lo, xk)), _mm256_max_ps(zero, _mm256_sub_ps(xk, hi)));
      acc[v] = _mm256_add_ps(acc[v], _mm256_mul_ps(d, d));
    }
  }
  const __m256 f = _mm256_set1_ps(index.leaf_factor[l]);
  uint32_t mask = 0;
  for (int v = 0; v < 4; ++v) {
    const __m256 b = _mm256_mul_ps(_mm256_sub_ps(acc[v], _mm256_loadu_ps(slack + 8 * v)), f);
    mask |= uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(b, _mm256_loadu_ps(limit + 8 * v), _CMP_LT_OQ))) << (8 * v);
  }
  return mask;
}

#endif
using LeafPass = uint32_t (*)(const SearchIndex&, int32_t, const float*, const float*, const float*);
const LeafPass leaf_pass = SURFSYNTH_PICK_AVX2(leaf_pass);

// The batch as the index holds its points (at most kMaxBatch queries).
void batch_as_held(const CandidateSet& candidates, const SearchIndex& index, const Query* const* queries, int count,
                   const std::vector<double>& factor, int top, RankedList* out, SearchStats& stats) {
  std::vector<BatchQuery> batch;
  std::vector<int> slot;  // batch member -> position in out
  for (int b = 0; b < count; ++b) {
    if (!serves(index, *queries[b])) {
      out[b] = RankedList{};
      continue;
    }
    BatchQuery bq;
    bq.query = queries[b];
    bq.p = project_query(index, *queries[b]);
    query_rows(bq.p, bq.box, bq.coarse);
    bq.slack = float(1e-5 * (1.0 + bq.p.norm2 + index.max_norm2));
    batch.push_back(bq);
    slot.push_back(b);
  }
  const int n = int(batch.size());
  if (n == 0) return;
  stats.queries += n;
  // Box coordinates by dimension, slacks and limits, for bounds over the whole batch in SIMD lanes.
  float x[kBoxRows * kMaxBatch] = {}, slack[kMaxBatch] = {}, limit[kMaxBatch];
  std::fill(limit, limit + kMaxBatch, -kInf);
  for (int b = 0; b < n; ++b) {
    BatchQuery& bq = batch[b];
    for (int k = 0; k < kBoxRows; ++k) x[k * kMaxBatch + b] = bq.box[k];
    slack[b] = bq.slack;
    // The leaf the query falls in gives a tight threshold before the sweep.
    visit_leaf(candidates, index, *bq.query, bq.p, bq.coarse, bq.slack, factor, top, home_leaf(index, bq.box), bq.list,
               bq.limit, stats);
    limit[b] = bq.limit;
  }
  // (A second visit of the home leaf changes nothing: insert() keeps candidates distinct.)
  for (int32_t l = 0; l < index.leaf_count; ++l)
    for (uint32_t bits = leaf_pass(index, l, x, slack, limit); bits; bits &= bits - 1) {
      const int b = __builtin_ctz(bits);
      BatchQuery& bq = batch[b];
      visit_leaf(candidates, index, *bq.query, bq.p, bq.coarse, bq.slack, factor, top, l, bq.list, bq.limit, stats);
      limit[b] = bq.limit;
    }
  for (int b = 0; b < n; ++b) out[slot[b]] = batch[b].list;
}

}  // namespace

void fast_top_candidates_batch(const CandidateSet& candidates, const SearchIndex& index,
                               const Query* const* queries, int count, const std::vector<double>& factor, int top,
                               RankedList* out, SearchStats& stats) {
  SURFSYNTH_CHECK(top >= 1 && top <= kMaxTop, "ranked list length out of range");
  if (index.rotations == 3) {
    for (int from = 0; from < count; from += kMaxBatch)
      batch_as_held(candidates, index, queries + from, std::min(kMaxBatch, count - from), factor, top, out + from, stats);
    return;
  }
  // Candidates held unrotated: each query's three rotations are members of one batch (each searched to
  // its own list, which holds a candidate's best rotation whenever the merged list does), then merged.
  constexpr int kPerBatch = kMaxBatch / 3;
  std::vector<Query> turned(3 * kPerBatch);
  std::array<const Query*, 3 * kPerBatch> members;
  std::array<RankedList, 3 * kPerBatch> lists;
  for (int from = 0; from < count; from += kPerBatch) {
    const int n = std::min(kPerBatch, count - from);
    for (int b = 0; b < n; ++b)
      for (int rho = 0; rho < 3; ++rho) {
        turn_query(*queries[from + b], rho, turned[3 * b + rho]);
        members[3 * b + rho] = &turned[3 * b + rho];
      }
    batch_as_held(candidates, index, members.data(), 3 * n, factor, top, lists.data(), stats);
    for (int b = 0; b < n; ++b) {
      RankedList& merged = out[from + b];
      merged = RankedList{};
      for (int rho = 0; rho < 3; ++rho)
        for (int e = 0; e < lists[3 * b + rho].size; ++e) {
          Ranked r = lists[3 * b + rho].entries[e];
          r.choice.rotation = rho;
          insert(merged, top, r);
        }
    }
  }
}

Choice fast_best_candidate(const CandidateSet& candidates, const SearchIndex& index, const Query& q,
                           const std::vector<double>& factor, SearchStats& stats) {
  return fast_top_candidates(candidates, index, q, factor, 1, stats).entries[0].choice;
}

}  // namespace surfsynth
