#include "surfsynth/hierarchy/convolution.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {

namespace {

double distance(const Vec3& a, const Vec3& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

constexpr int32_t kChunk = 2048;
constexpr size_t kMaxRowFaces = 65536;  // the smallest cap on a kernel row (see build_kernel_rows)

}  // namespace

double max_adjacent_centroid_distance(const Level& level) {
  return tbb::parallel_reduce(
      tbb::blocked_range<int32_t>(0, level.face_count()), 0.0,
      [&](const tbb::blocked_range<int32_t>& r, double best) {
        for (int32_t f = r.begin(); f < r.end(); ++f)
          for (int32_t t : level.twins[f])
            if (t != kNone) best = std::max(best, distance(level.centroids[f], level.centroids[t / 3]));
        return best;
      },
      [](double a, double b) { return std::max(a, b); });
}

double mean_adjacent_centroid_distance(const Level& level) {
  struct Sum {
    double total = 0;
    int64_t count = 0;
  };
  // Summed per fixed block and then in block order, so the mean is the same for any thread count.
  constexpr int32_t kBlock = 4096;
  const int32_t blocks = (level.face_count() + kBlock - 1) / kBlock;
  std::vector<Sum> sums(blocks);
  tbb::parallel_for(int32_t(0), blocks, [&](int32_t b) {
    for (int32_t f = b * kBlock; f < std::min(level.face_count(), (b + 1) * kBlock); ++f)
      for (int32_t t : level.twins[f])
        if (t != kNone) {
          sums[b].total += distance(level.centroids[f], level.centroids[t / 3]);
          ++sums[b].count;
        }
  });
  Sum all;
  for (const Sum& s : sums) {
    all.total += s.total;
    all.count += s.count;
  }
  return all.count > 0 ? all.total / double(all.count) : 0.0;
}

KernelWidth parse_kernel_width(const std::string& name) {
  if (name == "largest") return KernelWidth::Largest;
  if (name == "mean") return KernelWidth::Mean;
  throw InputError("kernel_width must be 'largest' or 'mean', got '" + name + "'");
}

KernelShape kernel_shape(const Level& level, double support_sigmas, KernelWidth width) {
  KernelShape shape;
  const int32_t nf = level.face_count();
  shape.sigma = width == KernelWidth::Mean ? mean_adjacent_centroid_distance(level) : max_adjacent_centroid_distance(level);
  shape.radius = support_sigmas * shape.sigma;
  // The lattice has faces at exactly 3 sigma, which the largest distance (rounded up) keeps; the mean
  // rounds either way, so it gets a hair of slack to keep them too and give the lattice's own rows.
  if (width == KernelWidth::Mean) shape.radius *= 1.0 + 1e-9;
  const double mean_area = nf > 0 ? std::accumulate(level.areas.begin(), level.areas.end(), 0.0) / nf : 1.0;
  shape.area_scale = mean_area > 0 ? 1.0 / mean_area : 1.0;
  return shape;
}

Kernel build_kernel(const Level& level, double support_sigmas, KernelWidth width) {
  return build_kernel_rows(level, kernel_shape(level, support_sigmas, width), 0, level.face_count());
}

namespace {

// Rows 0..rows-1 of a kernel, row r centred on face_of(r).
template <class FaceOf>
Kernel build_rows(const Level& level, const KernelShape& shape, int32_t rows, FaceOf face_of) {
  Kernel kernel;
  const int32_t nf = level.face_count();
  kernel.sigma = shape.sigma;
  const double radius = shape.radius, area_scale = shape.area_scale;

  // Rows are built per fixed chunk of faces and concatenated in order, so the layout (and every sum
  // later taken over it) is the same for any number of threads.
  const int32_t chunks = (rows + kChunk - 1) / kChunk;
  std::vector<std::vector<int32_t>> chunk_indices(chunks);
  std::vector<std::vector<float>> chunk_weights(chunks);
  std::vector<int64_t> row_size(rows, 0);
  struct Scratch {
    std::vector<int32_t> stamp;
    std::vector<int32_t> queue;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  // sigma is the largest centroid distance of adjacent faces: one face far longer than the rest (a
  // needle left by a bad remesh) widens every row to most of the level and would exhaust the memory.
  // Such a row is refused instead (typical rows hold tens to a few hundred faces).
  const size_t row_cap = std::max<size_t>(kMaxRowFaces, size_t(nf) / 16);
  std::atomic<bool> too_wide{false};
  tbb::parallel_for(int32_t(0), chunks, [&](int32_t chunk) {
    if (too_wide.load(std::memory_order_relaxed)) return;
    Scratch& s = scratch.local();
    if (s.stamp.size() != size_t(nf)) s.stamp.assign(nf, -1);
    auto& idx = chunk_indices[chunk];
    auto& wts = chunk_weights[chunk];
    for (int32_t r = chunk * kChunk; r < std::min(rows, (chunk + 1) * kChunk); ++r) {
      const int32_t i = face_of(r);
      s.queue.clear();
      s.queue.push_back(i);
      s.stamp[i] = r;  // stamped by row: a face may head several rows
      for (size_t q = 0; q < s.queue.size(); ++q) {
        const int32_t j = s.queue[q];
        const double d = distance(level.centroids[i], level.centroids[j]);
        const double x = kernel.sigma > 0 ? d / kernel.sigma : 0.0;
        idx.push_back(j);
        wts.push_back(static_cast<float>(pmath::exp(-0.5 * x * x) * level.areas[j] * area_scale));
        for (int32_t t : level.twins[j]) {
          if (t == kNone) continue;
          const int32_t g = t / 3;
          if (s.stamp[g] == r) continue;
          s.stamp[g] = r;
          if (distance(level.centroids[i], level.centroids[g]) <= radius) s.queue.push_back(g);
        }
        if (s.queue.size() > row_cap) {
          too_wide = true;
          return;
        }
      }
      row_size[r] = static_cast<int64_t>(s.queue.size());
    }
  });
  if (too_wide)
    throw InputError("the surface's faces are too uneven for the pyramid: adjacent faces up to " +
                     std::to_string(kernel.sigma) + " apart make a kernel reach over " + std::to_string(row_cap) +
                     " faces (a needle-thin face from remeshing); try more base faces, another seed or "
                     "features=\"off\"");
  kernel.offsets.assign(rows + 1, 0);
  for (int32_t i = 0; i < rows; ++i) kernel.offsets[i + 1] = kernel.offsets[i] + row_size[i];
  kernel.indices.reserve(kernel.offsets[rows]);
  kernel.weights.reserve(kernel.offsets[rows]);
  for (int32_t c = 0; c < chunks; ++c) {
    kernel.indices.insert(kernel.indices.end(), chunk_indices[c].begin(), chunk_indices[c].end());
    kernel.weights.insert(kernel.weights.end(), chunk_weights[c].begin(), chunk_weights[c].end());
  }
  return kernel;
}

}  // namespace

Kernel build_kernel_rows(const Level& level, const KernelShape& shape, int32_t begin, int32_t end) {
  SURFSYNTH_CHECK(0 <= begin && begin <= end && end <= level.face_count(), "kernel rows out of range");
  Kernel kernel = build_rows(level, shape, end - begin, [begin](int32_t r) { return begin + r; });
  kernel.first_row = begin;
  return kernel;
}

Kernel build_kernel_rows_at(const Level& level, const KernelShape& shape, const std::vector<int32_t>& faces) {
  for (int32_t f : faces) SURFSYNTH_CHECK(0 <= f && f < level.face_count(), "kernel row face out of range");
  return build_rows(level, shape, int32_t(faces.size()), [&faces](int32_t r) { return faces[r]; });
}

Rgb convolve_face(const Kernel& kernel, const FaceValues& values, int32_t face) {
  Rgb out{0, 0, 0};
  weighted_mean(kernel, face, [](int32_t) { return true; }, [&](int32_t j) -> const Rgb& { return values[j]; }, out);
  return out;
}

FaceValues convolve(const Kernel& kernel, const FaceValues& values) {
  FaceValues out(values.size());
  tbb::parallel_for(kernel.first_row, kernel.first_row + kernel.face_count(),
                    [&](int32_t f) { out[f] = convolve_face(kernel, values, f); });
  return out;
}

}  // namespace surfsynth
