#include "surfsynth/search.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "surfsynth/errors.hpp"

namespace surfsynth {

namespace {

constexpr int32_t kLeafSize = 32;
constexpr int32_t kCovarianceSample = 8192;  // any orthonormal basis gives valid bounds: a sample will do

struct ProjectedQuery {
  std::array<std::array<float, kFineDims>, 3> y;  // per rotation
  std::array<float, 3> residual_coarse, residual_fine;
  double norm2 = 0;  // largest |q - mean|^2 over the rotations
};

ProjectedQuery project_query(const SearchIndex& index, const Query& q) {
  ProjectedQuery p;
  thread_local std::vector<double> d;
  d.resize(index.stride);
  for (int rho = 0; rho < 3; ++rho) {
    const float* x = q.rotated[rho].data();
    double n2 = 0;
    for (int i = 0; i < index.stride; ++i) {
      d[i] = double(x[i]) - index.mean[i];
      n2 += d[i] * d[i];
    }
    double head = 0, all = 0;
    for (int k = 0; k < kFineDims; ++k) {
      const double* b = index.basis.data() + size_t(k) * index.stride;
      double acc[4] = {0, 0, 0, 0};  // independent lanes: vectorised, and the same sum every time
      for (int i = 0; i < index.stride; i += 4)
        for (int l = 0; l < 4; ++l) acc[l] += b[i + l] * d[i + l];
      const double y = (acc[0] + acc[1]) + (acc[2] + acc[3]);
      p.y[rho][k] = float(y);
      all += y * y;
      if (k < kCoarseDims) head += y * y;
    }
    p.residual_coarse[rho] = float(std::sqrt(std::max(0.0, n2 - head)));
    p.residual_fine[rho] = float(std::sqrt(std::max(0.0, n2 - all)));
    p.norm2 = std::max(p.norm2, n2);
  }
  return p;
}

// Bounds of every leaf, times its smallest penalty: for each rotation, the distance from the query to
// the leaf's box in the 8 coordinates plus that of its residual norm to the leaf's range.
__attribute__((target_clones("avx2", "default"))) void leaf_bounds(const SearchIndex& index,
                                                                    const ProjectedQuery& p, float slack,
                                                                    float* __restrict out) {
  constexpr int K = kCoarseDims + 1;
  const int32_t n = int32_t(index.leaves.size());
  const float* __restrict lo = index.leaf_lo.data();
  const float* __restrict hi = index.leaf_hi.data();
  const float* __restrict f = index.leaf_factor.data();
  for (int32_t i = 0; i < n; ++i) out[i] = std::numeric_limits<float>::infinity();
  for (int rho = 0; rho < 3; ++rho) {
    float x[K];
    for (int k = 0; k < kCoarseDims; ++k) x[k] = p.y[rho][k];
    x[kCoarseDims] = p.residual_coarse[rho];
    for (int32_t l = 0; l < n; ++l) {
      float s = 0;
#pragma GCC unroll 33
      for (int k = 0; k < K; ++k) {
        // max(0, t) = (t + |t|) / 2 exactly; written so because it vectorises without fast-math.
        const float below = lo[size_t(k) * n + l] - x[k], above = x[k] - hi[size_t(k) * n + l];
        const float d = 0.5f * (below + std::fabs(below)) + 0.5f * (above + std::fabs(above));
        s += d * d;
      }
      out[l] = s < out[l] ? s : out[l];
    }
  }
  for (int32_t l = 0; l < n; ++l) out[l] = (out[l] - slack) * f[l];
}

// Coarse bounds of one leaf's members (positions begin..end), times their penalties, into out.
__attribute__((target_clones("avx2", "default"))) void coarse_bounds(const SearchIndex& index,
                                                                      const ProjectedQuery& p, float slack,
                                                                      int32_t begin, int32_t end, float* out) {
  float yq[3][kCoarseDims], rq[3];
  for (int rho = 0; rho < 3; ++rho) {
    for (int k = 0; k < kCoarseDims; ++k) yq[rho][k] = p.y[rho][k];
    rq[rho] = p.residual_coarse[rho];
  }
  const float* r = index.residual_coarse.data();
  const float* f = index.factor.data();
  const float* c[kCoarseDims];
  for (int k = 0; k < kCoarseDims; ++k) c[k] = index.coarse[k].data();
  for (int32_t s = begin; s < end; ++s) {
    float best = std::numeric_limits<float>::infinity();
    for (int rho = 0; rho < 3; ++rho) {
      const float e = rq[rho] - r[s];
      float acc = e * e;
      for (int k = 0; k < kCoarseDims; ++k) {
        const float d = yq[rho][k] - c[k][s];
        acc += d * d;
      }
      best = acc < best ? acc : best;
    }
    out[s - begin] = (best - slack) * f[s];
  }
}

float fine_bound(const SearchIndex& index, const ProjectedQuery& p, int32_t s) {
  const float* y = index.fine.data() + size_t(s) * kFineDims;
  float best = std::numeric_limits<float>::infinity();
  for (int rho = 0; rho < 3; ++rho) {
    const float e = p.residual_fine[rho] - index.residual_fine[s];
    float acc[8] = {e * e, 0, 0, 0, 0, 0, 0, 0};
    for (int k = 0; k < kFineDims; k += 8)
      for (int l = 0; l < 8; ++l) {
        const float d = p.y[rho][k + l] - y[k + l];
        acc[l] += d * d;
      }
    best = std::min(best, ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])));
  }
  return best;
}

void consider(const CandidateSet& candidates, const Query& q, const std::vector<double>& factor, int32_t m,
              Choice& best) {
  float d[3];
  distances(q, candidates.vectors.data() + size_t(m) * candidates.stride, d);
  for (int rho = 0; rho < 3; ++rho) {
    const Choice c{double(d[rho]) * factor[m], m, rho};
    if (c < best) best = c;
  }
}

// Median splits on the widest of the 8 coordinates until leaves hold at most kLeafSize candidates.
void split(SearchIndex& index, const std::vector<std::array<float, kCoarseDims>>& y, int32_t begin, int32_t end) {
  std::array<float, kCoarseDims> lo, hi;
  lo.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  for (int32_t s = begin; s < end; ++s)
    for (int k = 0; k < kCoarseDims; ++k) {
      lo[k] = std::min(lo[k], y[index.order[s]][k]);
      hi[k] = std::max(hi[k], y[index.order[s]][k]);
    }
  if (end - begin <= kLeafSize) {
    index.leaves.push_back({begin, end});
    return;
  }
  int axis = 0;
  for (int k = 1; k < kCoarseDims; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  const int32_t mid = begin + (end - begin) / 2;
  std::nth_element(index.order.begin() + begin, index.order.begin() + mid, index.order.begin() + end,
                   [&](int32_t a, int32_t b) { return y[a][axis] != y[b][axis] ? y[a][axis] < y[b][axis] : a < b; });
  split(index, y, begin, mid);
  split(index, y, mid, end);
}

}  // namespace

SearchIndex build_search_index(const CandidateSet& candidates) {
  SearchIndex index;
  const int D = candidates.stride;
  const int32_t M = candidates.count();
  index.stride = D;
  SURFSYNTH_CHECK(M > 0 && D >= kFineDims, "search index needs candidates of at least 32 values");
  auto row = [&](int32_t m) { return candidates.vectors.data() + size_t(m) * D; };

  // Mean and covariance of an evenly spaced sample: deterministic, and exact bounds need no optimality.
  const int32_t step = std::max<int32_t>(1, M / kCovarianceSample);
  std::vector<int32_t> sample;
  for (int32_t m = 0; m < M; m += step) sample.push_back(m);
  index.mean.assign(D, 0.0);
  for (int32_t m : sample)
    for (int i = 0; i < D; ++i) index.mean[i] += row(m)[i];
  for (double& v : index.mean) v /= double(sample.size());
  Eigen::MatrixXd centred(D, sample.size());
  for (size_t s = 0; s < sample.size(); ++s)
    for (int i = 0; i < D; ++i) centred(i, s) = row(sample[s])[i] - index.mean[i];
  const Eigen::MatrixXd covariance = centred * centred.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  index.basis.resize(size_t(kFineDims) * D);
  for (int k = 0; k < kFineDims; ++k) {
    const Eigen::VectorXd v = eigen.eigenvectors().col(D - 1 - k);  // eigenvalues ascend
    for (int i = 0; i < D; ++i) index.basis[size_t(k) * D + i] = v(i);
  }

  // Projections of every candidate, in candidate order.
  std::vector<std::array<float, kFineDims>> y(M);
  std::vector<float> rc(M), rf(M);
  std::vector<double> norms(M);
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, M, 256), [&](const tbb::blocked_range<int32_t>& r) {
    std::vector<double> d(D);
    for (int32_t m = r.begin(); m < r.end(); ++m) {
      double n2 = 0;
      for (int i = 0; i < D; ++i) {
        d[i] = row(m)[i] - index.mean[i];
        n2 += d[i] * d[i];
      }
      double head = 0, all = 0;
      for (int k = 0; k < kFineDims; ++k) {
        const double* b = index.basis.data() + size_t(k) * D;
        double v = 0;
        for (int i = 0; i < D; ++i) v += b[i] * d[i];
        y[m][k] = float(v);
        all += v * v;
        if (k < kCoarseDims) head += v * v;
      }
      rc[m] = float(std::sqrt(std::max(0.0, n2 - head)));
      rf[m] = float(std::sqrt(std::max(0.0, n2 - all)));
      norms[m] = n2;
    }
  });
  index.max_norm2 = *std::max_element(norms.begin(), norms.end());

  // Leaves, then every per-candidate array in leaf order so that a leaf is contiguous in memory.
  std::vector<std::array<float, kCoarseDims>> head(M);
  for (int32_t m = 0; m < M; ++m) std::copy_n(y[m].begin(), kCoarseDims, head[m].begin());
  index.order.resize(M);
  std::iota(index.order.begin(), index.order.end(), 0);
  split(index, head, 0, M);
  index.position.resize(M);
  index.leaf_of.resize(M);
  for (auto& c : index.coarse) c.resize(M);
  index.residual_coarse.resize(M);
  index.residual_fine.resize(M);
  index.fine.resize(size_t(M) * kFineDims);
  for (size_t l = 0; l < index.leaves.size(); ++l) {
    const SearchLeaf& leaf = index.leaves[l];
    for (int32_t s = leaf.begin; s < leaf.end; ++s) {
      const int32_t m = index.order[s];
      index.position[m] = s;
      index.leaf_of[s] = int32_t(l);
      for (int k = 0; k < kCoarseDims; ++k) index.coarse[k][s] = y[m][k];
      std::copy(y[m].begin(), y[m].end(), index.fine.begin() + size_t(s) * kFineDims);
      index.residual_coarse[s] = rc[m];
      index.residual_fine[s] = rf[m];
    }
  }
  const size_t nl = index.leaves.size();
  index.leaf_lo.assign((kCoarseDims + 1) * nl, std::numeric_limits<float>::infinity());
  index.leaf_hi.assign((kCoarseDims + 1) * nl, -std::numeric_limits<float>::infinity());
  for (size_t l = 0; l < nl; ++l) {
    const SearchLeaf& leaf = index.leaves[l];
    for (int32_t s = leaf.begin; s < leaf.end; ++s) {
      const int32_t m = index.order[s];
      for (int k = 0; k <= kCoarseDims; ++k) {
        const float v = k < kCoarseDims ? y[m][k] : rc[m];
        index.leaf_lo[k * nl + l] = std::min(index.leaf_lo[k * nl + l], v);
        index.leaf_hi[k * nl + l] = std::max(index.leaf_hi[k * nl + l], v);
      }
    }
  }
  index.factor.assign(M, 1.0f);
  index.leaf_factor.assign(index.leaves.size(), 1.0f);
  return index;
}

void update_factors(SearchIndex& index, const std::vector<float>& factor_lower, int32_t changed) {
  auto refresh_leaf = [&](int32_t l) {
    const SearchLeaf& leaf = index.leaves[l];
    float lo = std::numeric_limits<float>::infinity();
    for (int32_t s = leaf.begin; s < leaf.end; ++s) lo = std::min(lo, index.factor[s]);
    index.leaf_factor[l] = lo;
  };
  if (changed >= 0) {
    const int32_t s = index.position[changed];
    index.factor[s] = factor_lower[changed];
    refresh_leaf(index.leaf_of[s]);
    return;
  }
  for (size_t s = 0; s < index.order.size(); ++s) index.factor[s] = factor_lower[index.order[s]];
  for (size_t l = 0; l < index.leaves.size(); ++l) refresh_leaf(int32_t(l));
}

Choice fast_best_candidate(const CandidateSet& candidates, const SearchIndex& index, const Query& q,
                           const std::vector<double>& factor, SearchStats& stats) {
  if (!q.complete) return best_candidate(candidates, q, factor);
  ++stats.queries;
  const ProjectedQuery p = project_query(index, q);
  // Float rounding of the bounds stays far below this; it only lets a few more candidates through.
  const float slack = float(1e-5 * (1.0 + p.norm2 + index.max_norm2));
  const int32_t leaves = int32_t(index.leaves.size());
  thread_local std::vector<float> bound;
  thread_local std::vector<std::pair<float, int32_t>> ranked;
  bound.resize(leaves);
  leaf_bounds(index, p, slack, bound.data());

  Choice best;
  best.score = std::numeric_limits<double>::infinity();
  best.candidate = std::numeric_limits<int32_t>::max();
  // Visits one leaf: members whose coarse, then fine bound can still beat `best` get the exact distance.
  auto visit = [&](int32_t l, Choice& best, SearchStats& counts) {
    const SearchLeaf& leaf = index.leaves[l];
    float member[kLeafSize];
    ++counts.leaves_visited;
    counts.coarse_evaluations += leaf.end - leaf.begin;
    coarse_bounds(index, p, slack, leaf.begin, leaf.end, member);
    for (int32_t s = leaf.begin; s < leaf.end; ++s) {
      if (member[s - leaf.begin] > best.score) continue;
      ++counts.fine_evaluations;
      if ((fine_bound(index, p, s) - slack) * index.factor[s] > best.score) continue;
      ++counts.exact_evaluations;
      consider(candidates, q, factor, index.order[s], best);
    }
  };
  // Best-first: the most promising leaves give a tight score early; every other leaf whose bound can
  // still beat it is then visited in parallel. Each task prunes with its own best, which is always an
  // upper bound of the true minimum, so the minimum over the tasks is exact and independent of the
  // split (ties break by candidate and rotation).
  ranked.clear();
  for (int32_t l = 0; l < leaves; ++l) ranked.push_back({bound[l], l});
  const size_t head = std::min<size_t>(ranked.size(), 16);
  std::partial_sort(ranked.begin(), ranked.begin() + head, ranked.end());
  for (size_t i = 0; i < head && !(ranked[i].first > best.score); ++i) visit(ranked[i].second, best, stats);
  thread_local std::vector<int32_t> rest;
  rest.clear();
  for (size_t i = head; i < ranked.size(); ++i)
    if (!(ranked[i].first > best.score)) rest.push_back(ranked[i].second);
  struct Partial {
    Choice best;
    SearchStats counts;
  };
  // (thread_local names would mean another thread's copy inside the tasks: take plain references.)
  const std::vector<int32_t>& todo = rest;
  const float* leaf_bound_of = bound.data();
  const Partial start{best, {}};
  const Partial total = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, todo.size(), 32), start,
      [&](const tbb::blocked_range<size_t>& r, Partial acc) {
        for (size_t i = r.begin(); i < r.end(); ++i)
          if (!(leaf_bound_of[todo[i]] > acc.best.score)) visit(todo[i], acc.best, acc.counts);
        return acc;
      },
      [](Partial a, const Partial& b) {
        if (b.best < a.best) a.best = b.best;
        a.counts.leaves_visited += b.counts.leaves_visited;
        a.counts.coarse_evaluations += b.counts.coarse_evaluations;
        a.counts.fine_evaluations += b.counts.fine_evaluations;
        a.counts.exact_evaluations += b.counts.exact_evaluations;
        return a;
      });
  stats.leaves_visited += total.counts.leaves_visited;
  stats.coarse_evaluations += total.counts.coarse_evaluations;
  stats.fine_evaluations += total.counts.fine_evaluations;
  stats.exact_evaluations += total.counts.exact_evaluations;
  return total.best;
}

}  // namespace surfsynth
