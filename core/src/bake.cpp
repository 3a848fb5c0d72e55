#include "surfsynth/bake.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "surfsynth/closest_point.hpp"
#include "surfsynth/errors.hpp"

namespace surfsynth {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void check_mesh(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces, const char* what) {
  if (faces.empty()) throw InputError(std::string(what) + " has no faces");
  for (size_t v = 0; v < positions.size(); ++v)
    for (double x : positions[v])
      if (!std::isfinite(x)) throw InputError(std::string(what) + " vertex " + std::to_string(v) + " is not finite");
  for (size_t f = 0; f < faces.size(); ++f)
    for (int32_t v : faces[f])
      if (v < 0 || size_t(v) >= positions.size())
        throw InputError(std::string(what) + " face " + std::to_string(f) + " refers to a missing vertex " +
                         std::to_string(v));
}

}  // namespace

BakeResult bake(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                const FaceColours& source_colours, const std::vector<Vec3>& target_positions,
                const std::vector<Triangle>& target_faces,
                const std::vector<std::array<std::array<float, 2>, 3>>& target_uvs, const BakeOptions& options,
                Progress& progress) {
  check_mesh(source_positions, source_faces, "the synthesized surface");
  check_mesh(target_positions, target_faces, "the target mesh");
  if (source_colours.size() != source_faces.size())
    throw InputError("source_colors must have one row per source face");
  if (target_uvs.size() != target_faces.size()) throw InputError("target_uvs must have one (3, 2) entry per target face");
  if (options.size < 1 || options.size > 16384) throw InputError("bake size must be 1..16384, got " + std::to_string(options.size));
  if (options.margin < 0 || options.margin > 1024) throw InputError("bake margin must be 0..1024, got " + std::to_string(options.margin));
  for (size_t f = 0; f < target_uvs.size(); ++f)
    for (const auto& uv : target_uvs[f])
      if (!std::isfinite(uv[0]) || !std::isfinite(uv[1]))
        throw InputError("target_uvs of face " + std::to_string(f) + " are not finite");

  const int32_t n = options.size;
  BakeResult out;
  out.size = n;
  out.image.assign(size_t(n) * n, Rgb{0, 0, 0});
  out.filled.assign(size_t(n) * n, 0);
  std::vector<Vec3> point(size_t(n) * n);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    // 1. Rasterise the UV triangles: texel (x, y) has its centre at u = (x + 1/2) / n, v = 1 - (y + 1/2) / n.
    //    Sequential in face order, so where UV islands overlap the later face wins, always the same one.
    auto t0 = Clock::now();
    progress.report("bake: rasterise", 0, 1, true);
    for (size_t f = 0; f < target_faces.size(); ++f) {
      const auto& uv = target_uvs[f];
      double px[3], py[3];
      for (int c = 0; c < 3; ++c) {
        px[c] = double(uv[c][0]) * n - 0.5;
        py[c] = (1.0 - double(uv[c][1])) * n - 0.5;
      }
      const double area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
      if (area == 0) continue;
      const int32_t x0 = std::max<int32_t>(0, int32_t(std::ceil(std::min({px[0], px[1], px[2]}))));
      const int32_t x1 = std::min<int32_t>(n - 1, int32_t(std::floor(std::max({px[0], px[1], px[2]}))));
      const int32_t y0 = std::max<int32_t>(0, int32_t(std::ceil(std::min({py[0], py[1], py[2]}))));
      const int32_t y1 = std::min<int32_t>(n - 1, int32_t(std::floor(std::max({py[0], py[1], py[2]}))));
      const Vec3& a = target_positions[target_faces[f][0]];
      const Vec3& b = target_positions[target_faces[f][1]];
      const Vec3& c = target_positions[target_faces[f][2]];
      for (int32_t y = y0; y <= y1; ++y)
        for (int32_t x = x0; x <= x1; ++x) {
          // Barycentric coordinates; inclusive edges so that shared UV edges leave no gap.
          const double w1 = ((x - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (y - py[0])) / area;
          const double w2 = ((px[1] - px[0]) * (y - py[0]) - (x - px[0]) * (py[1] - py[0])) / area;
          const double w0 = 1 - w1 - w2;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const size_t t = size_t(y) * n + x;
          out.filled[t] = 1;
          for (int k = 0; k < 3; ++k) point[t][k] = w0 * a[k] + w1 * b[k] + w2 * c[k];
        }
    }
    out.seconds_raster = since(t0);

    // 2. The colour of the closest synthesized face, texel rows in parallel.
    auto t1 = Clock::now();
    const ClosestPointTree tree(source_positions, source_faces);
    const int32_t chunk = std::max<int32_t>(1, 32768 / n);
    for (int32_t row0 = 0; row0 < n; row0 += chunk) {
      const int32_t row1 = std::min(n, row0 + chunk);
      tbb::parallel_for(row0, row1, [&](int32_t y) {
        // Neighbouring texels have neighbouring closest faces: the previous answer in the row bounds
        // the search from the start (rows are independent, so threads do not change the result).
        int32_t hint = kNone;
        for (int32_t x = 0; x < n; ++x) {
          const size_t t = size_t(y) * n + x;
          if (!out.filled[t]) continue;
          hint = tree.closest(point[t], hint).primitive;
          out.image[t] = source_colours[hint];
        }
      });
      progress.report("bake: closest points", row1, n);
    }
    out.texels_inside = std::count(out.filled.begin(), out.filled.end(), 1);
    out.seconds_closest = since(t1);

    // 3. Dilation: each ring takes the mean of its already-filled 8-neighbours (read from the previous
    //    ring only, so the result does not depend on the scan order).
    auto t2 = Clock::now();
    std::vector<uint8_t> known = out.filled;
    std::vector<uint8_t> next = known;
    for (int32_t ring = 0; ring < options.margin; ++ring) {
      std::atomic<int64_t> added{0};
      tbb::parallel_for(int32_t(0), n, [&](int32_t y) {
        int64_t mine = 0;
        for (int32_t x = 0; x < n; ++x) {
          const size_t t = size_t(y) * n + x;
          if (known[t]) continue;
          double acc[3] = {0, 0, 0};
          int count = 0;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int32_t xx = x + dx, yy = y + dy;
              if (xx < 0 || yy < 0 || xx >= n || yy >= n) continue;
              const size_t s = size_t(yy) * n + xx;
              if (!known[s]) continue;
              for (int c = 0; c < 3; ++c) acc[c] += out.image[s][c];
              ++count;
            }
          if (count == 0) continue;
          out.image[t] = {float(acc[0] / count), float(acc[1] / count), float(acc[2] / count)};
          next[t] = 1;
          ++mine;
        }
        added += mine;
      });
      if (added == 0) break;
      out.texels_margin += added;
      known = next;
    }
    out.seconds_dilate = since(t2);
  });
  return out;
}

}  // namespace surfsynth
