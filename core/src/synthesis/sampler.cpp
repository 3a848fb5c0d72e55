#include "surfsynth/synthesis/sampler.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cstring>

#include "surfsynth/base/cpu_features.hpp"
#include "surfsynth/base/errors.hpp"

namespace surfsynth {

namespace {

// 9p floats padded to whole 8-float lanes: padding is zero on both sides, so it adds nothing.
int padded_stride(int size) { return (size * 3 + 7) / 8 * 8; }

}  // namespace

CandidateSet gather_candidates(int k, const Level& level, const std::array<const FaceValues*, 2>& gaussian,
                               const std::array<const FaceValues*, 2>& laplacian_next,
                               bool include_ineligible) {
  CandidateSet set;
  set.size = neighbourhood_size(k);
  set.stride = padded_stride(set.size);
  const Neighbourhoods n = build_neighbourhoods(level, set.size);
  const std::vector<uint8_t> eligible = eligible_faces(level, n);
  const int32_t nf = level.face_count();
  std::vector<int32_t> faces;
  for (int32_t f = 0; f < nf; ++f)
    if (include_ineligible || eligible[f]) faces.push_back(f);
  const int32_t per_grid = static_cast<int32_t>(faces.size());
  const bool has_children = laplacian_next[0] != nullptr;
  set.ids.resize(2 * per_grid);
  set.values.resize(2 * per_grid);
  set.vectors.assign(static_cast<size_t>(2 * per_grid) * set.stride, 0.0f);
  if (has_children) set.children.resize(2 * per_grid);
  tbb::parallel_for(int32_t(0), 2 * per_grid, [&](int32_t m) {
    const int g = m / per_grid;
    const int32_t f = faces[m % per_grid];
    const FaceValues& values = *gaussian[g];
    set.ids[m] = g * nf + f;
    set.values[m] = values[f];
    float* v = set.vectors.data() + static_cast<size_t>(m) * set.stride;
    const int32_t* nb = n.of(f);
    for (int q = 0; q < set.size; ++q)
      if (nb[q] != kNone)
        for (int c = 0; c < 3; ++c) v[3 * q + c] = values[nb[q]][c];
    if (has_children)
      for (int s = 0; s < 4; ++s) set.children[m][s] = (*laplacian_next[g])[level.children[f][s]];
  });
  return set;
}

void gather_query(const Neighbourhoods& n, int32_t face, const FaceValues& values, int stride, Query& q) {
  const int p = n.block();
  q.stride = stride;
  q.complete = true;
  const int32_t* nb = n.of(face);
  for (int rho = 0; rho < 3; ++rho) {
    q.rotated[rho].assign(stride, 0.0f);
    q.weight[rho].assign(stride, 0.0f);
    for (int t = 0; t < 3; ++t)
      for (int i = 0; i < p; ++i) {
        const int32_t g = nb[((t + rho) % 3) * p + i];
        if (g == kNone) {
          q.complete = false;
          continue;
        }
        const int x = 3 * (t * p + i);
        for (int c = 0; c < 3; ++c) {
          q.rotated[rho][x + c] = values[g][c];
          q.weight[rho][x + c] = 1.0f;
        }
      }
  }
}

namespace {

[[gnu::always_inline]] inline void distances_body(const Query& q, const float* a, float out[3]) {
  // Eight independent lanes in a fixed order: vectorisable and the same sum on every run.
  for (int rho = 0; rho < 3; ++rho) {
    const float* x = q.rotated[rho].data();
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    if (q.complete) {
      for (int i = 0; i < q.stride; i += 8)
        for (int l = 0; l < 8; ++l) {
          const float e = x[i + l] - a[i + l];
          acc[l] += e * e;
        }
    } else {
      const float* w = q.weight[rho].data();
      for (int i = 0; i < q.stride; i += 8)
        for (int l = 0; l < 8; ++l) {
          const float e = x[i + l] - a[i + l];
          acc[l] += w[i + l] * (e * e);
        }
    }
    out[rho] = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  }
}

// The loop above compiled for the baseline and for AVX2 (the compiler vectorises it), picked once.
void distances_portable(const Query& q, const float* a, float out[3]) { distances_body(q, a, out); }
#ifdef SURFSYNTH_X86_64
__attribute__((target("avx2"))) void distances_avx2(const Query& q, const float* a, float out[3]) {
  distances_body(q, a, out);
}
#endif
using Distances = void (*)(const Query&, const float*, float*);
const Distances distances_picked = SURFSYNTH_PICK_AVX2(distances);

}  // namespace

void distances(const Query& q, const float* a, float out[3]) { distances_picked(q, a, out); }

Choice best_candidate(const CandidateSet& candidates, const Query& q, const std::vector<double>& factor) {
  SURFSYNTH_CHECK(candidates.count() > 0, "no candidates");
  Choice none;
  none.score = std::numeric_limits<double>::infinity();
  none.candidate = std::numeric_limits<int32_t>::max();
  const Choice best = tbb::parallel_reduce(
      tbb::blocked_range<int32_t>(0, candidates.count(), 512), none,
      [&](const tbb::blocked_range<int32_t>& r, Choice best) {
        float d[3];
        for (int32_t m = r.begin(); m < r.end(); ++m) {
          distances(q, candidates.vectors.data() + static_cast<size_t>(m) * candidates.stride, d);
          for (int rho = 0; rho < 3; ++rho) {
            const Choice c{double(d[rho]) * factor[m], m, rho};
            if (c < best) best = c;
          }
        }
        return best;
      },
      [](const Choice& a, const Choice& b) { return b < a ? b : a; });
  return best;
}

void copy_children(const Level& level, int32_t face, const std::array<Rgb, 4>& theirs, int rotation,
                   FaceValues& laplacian_next) {
  const auto& mine = level.children[face];
  laplacian_next[mine[kCentre]] = theirs[kCentre];
  for (int v = 0; v < 3; ++v) laplacian_next[mine[1 + v]] = theirs[1 + (v + rotation) % 3];
}

void copy_children(const Level& level, int32_t face, const CandidateSet& candidates, const Choice& c,
                   FaceValues& laplacian_next) {
  copy_children(level, face, candidates.children[c.candidate], c.rotation, laplacian_next);
}

}  // namespace surfsynth
