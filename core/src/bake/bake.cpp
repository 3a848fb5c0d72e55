#include "surfsynth/bake/bake.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/synthesis/coherent/copy_frames.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/bake/texel_axes.hpp"
#include "surfsynth/base/vec3.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
using Uvs = std::vector<std::array<std::array<float, 2>, 3>>;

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

void check_target(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces, const Uvs& uvs,
                  const BakeOptions& options) {
  check_mesh(positions, faces, "the target mesh");
  if (uvs.size() != faces.size()) throw InputError("target_uvs must have one (3, 2) entry per target face");
  if (options.size < 1 || options.size > limits::kMaxBakeSize)
    throw InputError("bake size must be 1.." + std::to_string(limits::kMaxBakeSize) + ", got " +
                     std::to_string(options.size));
  if (options.margin < 0 || options.margin > limits::kMaxBakeMargin)
    throw InputError("bake margin must be 0.." + std::to_string(limits::kMaxBakeMargin) + ", got " +
                     std::to_string(options.margin));
  if (!(options.seam_band >= 0.0 && options.seam_band <= 0.5))
    throw InputError("seam band must be between 0 and 0.5, got " + std::to_string(options.seam_band));
  for (size_t f = 0; f < uvs.size(); ++f)
    for (const auto& uv : uvs[f])
      if (!std::isfinite(uv[0]) || !std::isfinite(uv[1]))
        throw InputError("target_uvs of face " + std::to_string(f) + " are not finite");
}

// Where a texel lies on the target: its face and barycentric weights.
struct TexelSite {
  int32_t face = kNone;
  float weights[3] = {0, 0, 0};
};

// What a bake wants to know about every texel besides its 3-D point (each optional).
struct TexelExtras {
  std::vector<float>* footprint = nullptr;  // the side of the texel on the surface
  std::vector<TexelSite>* sites = nullptr;
  std::vector<int32_t>* target_face = nullptr;  // the target face the texel lies in
};

// Texel (x, y) has its centre at u = (x + 1/2) / n, v = 1 - (y + 1/2) / n. Sequential in face order, so
// where UV islands overlap the later face wins, always the same one. Fills out.filled and returns the
// 3-D point of every filled texel.
std::vector<Vec3> rasterise(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces, const Uvs& uvs,
                            BakeResult& out, const TexelExtras& extras) {
  const int32_t n = out.size;
  std::vector<Vec3> point(size_t(n) * n);
  std::vector<float>* footprint = extras.footprint;
  if (footprint) footprint->assign(size_t(n) * n, 0.0f);
  if (extras.sites) extras.sites->assign(size_t(n) * n, TexelSite{});
  if (extras.target_face) extras.target_face->assign(size_t(n) * n, kNone);
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& uv = uvs[f];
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
    const Vec3& a = positions[faces[f][0]];
    const Vec3& b = positions[faces[f][1]];
    const Vec3& c = positions[faces[f][2]];
    // The side of a texel on the surface: sqrt(3-D area / texel area).
    const float side = float(std::sqrt(length(cross(sub(b, a), sub(c, a))) / std::abs(area)));
    for (int32_t y = y0; y <= y1; ++y)
      for (int32_t x = x0; x <= x1; ++x) {
        // Barycentric coordinates; inclusive edges so that shared UV edges leave no gap.
        const double w1 = ((x - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (y - py[0])) / area;
        const double w2 = ((px[1] - px[0]) * (y - py[0]) - (x - px[0]) * (py[1] - py[0])) / area;
        const double w0 = 1 - w1 - w2;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const size_t t = size_t(y) * n + x;
        out.filled[t] = 1;
        if (footprint) (*footprint)[t] = side;
        if (extras.sites) (*extras.sites)[t] = TexelSite{int32_t(f), {float(w0), float(w1), float(w2)}};
        if (extras.target_face) (*extras.target_face)[t] = int32_t(f);
        for (int k = 0; k < 3; ++k) point[t][k] = w0 * a[k] + w1 * b[k] + w2 * c[k];
      }
  }
  return point;
}

// Closest synthesized face of every filled texel, texel rows in parallel; shade(t, hit, texel values).
template <class Shade>
void shade_texels(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                  const std::vector<Vec3>& point, BakeResult& out, Progress& progress, Shade&& shade) {
  const int32_t n = out.size;
  const ClosestPointTree tree(positions, faces);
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
        const ClosestHit hit = tree.closest(point[t], hint);
        hint = hit.primitive;
        shade(t, hit, out.image.data() + t * out.channels);
      }
    });
    progress.report("bake: closest points", row1, n);
  }
  out.texels_inside = std::count(out.filled.begin(), out.filled.end(), 1);
}

// Each ring takes the mean of its already-filled 8-neighbours (read from the previous ring only, so
// the result does not depend on the scan order).
void dilate(BakeResult& out, int32_t margin) {
  const int32_t n = out.size, channels = out.channels;
  std::vector<uint8_t> known = out.filled;
  std::vector<uint8_t> next = known;
  for (int32_t ring = 0; ring < margin; ++ring) {
    std::atomic<int64_t> added{0};
    tbb::parallel_for(int32_t(0), n, [&](int32_t y) {
      int64_t mine = 0;
      std::vector<double> acc(channels);
      for (int32_t x = 0; x < n; ++x) {
        const size_t t = size_t(y) * n + x;
        if (known[t]) continue;
        std::fill(acc.begin(), acc.end(), 0.0);
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int32_t xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= n || yy >= n) continue;
            const size_t s = size_t(yy) * n + xx;
            if (!known[s]) continue;
            for (int c = 0; c < channels; ++c) acc[c] += out.image[s * channels + c];
            ++count;
          }
        if (count == 0) continue;
        for (int c = 0; c < channels; ++c) out.image[t * channels + c] = float(acc[c] / count);
        next[t] = 1;
        ++mine;
      }
      added += mine;
    });
    if (added == 0) break;
    out.texels_margin += added;
    known = next;
  }
}

template <class Shade>
BakeResult bake_with(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                     const std::vector<Vec3>& target_positions, const std::vector<Triangle>& target_faces,
                     const Uvs& target_uvs, int32_t channels, const BakeOptions& options, Progress& progress,
                     Shade&& shade, const TexelExtras& extras = {}) {
  const int32_t n = options.size;
  BakeResult out;
  out.size = n;
  out.channels = channels;
  out.image.assign(size_t(n) * n * channels, 0.0f);
  out.filled.assign(size_t(n) * n, 0);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    auto t0 = Clock::now();
    progress.report("bake: rasterise", 0, 1, true);
    const std::vector<Vec3> point = rasterise(target_positions, target_faces, target_uvs, out, extras);
    out.seconds_raster = since(t0);
    auto t1 = Clock::now();
    shade_texels(source_positions, source_faces, point, out, progress, shade);
    out.seconds_closest = since(t1);
    auto t2 = Clock::now();
    dilate(out, options.margin);
    out.seconds_dilate = since(t2);
  });
  return out;
}

// Barycentric coordinates of p projected onto the plane of (a, b, c); outside the triangle some are
// negative (the face's own affine map, extended).
std::array<double, 3> barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = sub(b, a), v1 = sub(c, a), v2 = sub(p, a);
  const double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1), d20 = dot(v2, v0), d21 = dot(v2, v1);
  const double det = d00 * d11 - d01 * d01;
  if (!(std::abs(det) > 0)) return {1.0, 0.0, 0.0};
  const double v = (d11 * d20 - d01 * d21) / det, w = (d00 * d21 - d01 * d20) / det;
  return {1.0 - v - w, v, w};
}

// A face's copy as a similarity (rotation, uniform scale, and the reflection of image rows): surface
// point -> sample pixel. The affine map through the three corners would copy every surface triangle's
// distortion (semi-regular faces are not equilateral: 1.3x stretch at the median) into the texture;
// the best-fitting similarity keeps the sample undistorted, and the seam band hides the sub-pixel
// steps between neighbouring faces' maps.
struct SimilarityMap {
  FaceFrame frame;                    // the surface face's centroid and tangent frame
  double m[2][2] = {{0, 0}, {0, 0}};  // zero for a face without area: every point reads the centroid
  double centre[2] = {0, 0};          // sample centroid

  // Whether the copy lays the texels' u direction (a surface direction) along a pixel axis of the
  // sample, within 2 degrees: then whole pixels can be copied.
  bool grid_aligned(const Vec3& texel_u) const {
    const double u = dot(texel_u, frame.t1), v = dot(texel_u, frame.t2);
    const double angle = pmath::atan2(m[1][0] * u + m[1][1] * v, m[0][0] * u + m[0][1] * v) * 180.0 / M_PI;
    const double off = std::abs(angle - 90.0 * std::round(angle / 90.0));
    return off < 2.0;
  }

  void apply(const Vec3& p, double& x, double& y) const {
    const Vec3 d = sub(p, frame.origin);
    const double u = dot(d, frame.t1), v = dot(d, frame.t2);
    x = centre[0] + m[0][0] * u + m[0][1] * v;
    y = centre[1] + m[1][0] * u + m[1][1] * v;
  }
};

// The similarity of face f of `surface` that best maps its corners onto `sample`; scale > 0 replaces
// the fitted scale (sample pixels per surface unit).
SimilarityMap fit_similarity(const Level& surface, int32_t f, const std::array<std::array<float, 2>, 3>& sample,
                             double scale) {
  SimilarityMap map;
  map.frame = face_frame(surface, f);
  for (int c = 0; c < 3; ++c) map.centre[0] += sample[c][0] / 3.0, map.centre[1] += sample[c][1] / 3.0;
  if (!(surface.areas[f] > 0)) return map;
  double q[3][2], s[3][2];
  for (int c = 0; c < 3; ++c) {
    const Vec3& corner = surface.positions[surface.faces[f][c]];
    const FaceFrame& fr = map.frame;
    const Vec3 d = sub(corner, fr.origin);
    q[c][0] = dot(d, fr.t1);
    q[c][1] = dot(d, fr.t2);
    s[c][0] = sample[c][0] - map.centre[0];
    s[c][1] = sample[c][1] - map.centre[1];
  }
  // The corner map's orientation decides between a rotation and a reflection (image rows run down).
  const double qdet = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
  const double sdet = (s[1][0] - s[0][0]) * (s[2][1] - s[0][1]) - (s[2][0] - s[0][0]) * (s[1][1] - s[0][1]);
  const double flip = qdet * sdet < 0 ? -1.0 : 1.0;
  double qq = 0, dot = 0, cross = 0;
  for (int c = 0; c < 3; ++c) {
    const double u = q[c][0], v = flip * q[c][1];
    qq += u * u + v * v;
    dot += u * s[c][0] + v * s[c][1];
    cross += u * s[c][1] - v * s[c][0];
  }
  if (!(qq > 0)) return map;
  double a = dot / qq, b = cross / qq;
  const double fitted = pmath::hypot(a, b);
  if (scale > 0 && fitted > 0) a *= scale / fitted, b *= scale / fitted;
  // x = a u - b v', y = b u + a v', with v' = flip * v.
  map.m[0][0] = a, map.m[0][1] = -b * flip;
  map.m[1][0] = b, map.m[1][1] = a * flip;
  return map;
}

// Nearest-pixel read: where a texel is about one sample pixel, a copy reads whole pixels as 2-D
// synthesizers do; interpolating there would resample every copy (a half-pixel shift alone loses
// a fifth of granite's finest band).
void read_nearest(const ChannelImage& img, double x, double y, double weight, double* acc) {
  const int32_t px = std::clamp(int32_t(std::floor(x)), 0, img.width - 1);
  const int32_t py = std::clamp(int32_t(std::floor(y)), 0, img.height - 1);
  const float* p = img.values + (size_t(py) * img.width + px) * size_t(img.channels);
  for (int k = 0; k < img.channels; ++k) acc[k] += weight * p[k];
}

// Bilinear read with pixel centres at (x + 1/2, y + 1/2), clamped; adds weight * value to acc.
void read_bilinear(const ChannelImage& img, double x, double y, double weight, double* acc) {
  const double u = std::clamp(x - 0.5, 0.0, double(img.width - 1));
  const double v = std::clamp(y - 0.5, 0.0, double(img.height - 1));
  const int32_t x0 = std::min(int32_t(u), img.width - 1), y0 = std::min(int32_t(v), img.height - 1);
  const int32_t x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const double fx = u - x0, fy = v - y0;
  const size_t c = size_t(img.channels);
  const float* p00 = img.values + (size_t(y0) * img.width + x0) * c;
  const float* p10 = img.values + (size_t(y0) * img.width + x1) * c;
  const float* p01 = img.values + (size_t(y1) * img.width + x0) * c;
  const float* p11 = img.values + (size_t(y1) * img.width + x1) * c;
  for (size_t k = 0; k < c; ++k)
    acc[k] += weight * ((p00[k] * (1 - fx) + p10[k] * fx) * (1 - fy) + (p01[k] * (1 - fx) + p11[k] * fx) * fy);
}

// Catmull-Rom bicubic read with pixel centres at (x + 1/2, y + 1/2), clamped to the image, each
// channel kept within its four nearest pixels (no ringing); adds weight * value to acc. Copies land at
// fractional pixel offsets (the lattice's rows are not pixel columns), where bilinear reads would blur
// every copy by up to half a pixel.
void read_bicubic(const ChannelImage& img, double x, double y, double weight, double* acc) {
  const double u = std::clamp(x - 0.5, 0.0, double(img.width - 1));
  const double v = std::clamp(y - 0.5, 0.0, double(img.height - 1));
  const int32_t x0 = std::min(int32_t(u), img.width - 1), y0 = std::min(int32_t(v), img.height - 1);
  const double fx = u - x0, fy = v - y0;
  auto weights = [](double t, double w[4]) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2 * t2 - t);
    w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
    w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
  };
  double wx[4], wy[4];
  weights(fx, wx);
  weights(fy, wy);
  const int channels = img.channels;
  auto at = [&](int32_t px, int32_t py) {
    px = std::clamp(px, 0, img.width - 1);
    py = std::clamp(py, 0, img.height - 1);
    return img.values + (size_t(py) * img.width + px) * size_t(channels);
  };
  for (int k = 0; k < channels; ++k) {
    double value = 0;
    for (int j = 0; j < 4; ++j) {
      double row = 0;
      for (int i = 0; i < 4; ++i) row += wx[i] * at(x0 - 1 + i, y0 - 1 + j)[k];
      value += wy[j] * row;
    }
    const float a = at(x0, y0)[k], b = at(x0 + 1, y0)[k], c = at(x0, y0 + 1)[k], d = at(x0 + 1, y0 + 1)[k];
    value = std::clamp(value, double(std::min({a, b, c, d})), double(std::max({a, b, c, d})));
    acc[k] += weight * value;
  }
}


// The target's tangent frame at a texel, for normal maps: tangent, bitangent and normal, orthonormal.
struct TangentFrame {
  Vec3 t{}, b{}, n{};
};

// Tangent frames of the target at its texels, from the given corner tangents and normals or, where
// missing, the documented fallbacks (bake.hpp: BakeTarget).
class TargetFrames {
 public:
  explicit TargetFrames(const BakeTarget& target) : target_(target) {
    const auto& positions = *target.positions;
    const auto& faces = *target.faces;
    const auto& uvs = *target.uvs;
    if (!target.normals) {
      vertex_normals_.assign(positions.size(), Vec3{0, 0, 0});
      for (const Triangle& f : faces) {  // area-weighted: the cross product's length is twice the area
        const Vec3 n = cross(sub(positions[f[1]], positions[f[0]]), sub(positions[f[2]], positions[f[0]]));
        for (int32_t v : f) vertex_normals_[v] = add(vertex_normals_[v], n);
      }
      for (Vec3& n : vertex_normals_) n = normalised(n, {0, 0, 1});
    }
    if (!target.tangents) {
      face_tangents_.resize(faces.size());
      for (size_t f = 0; f < faces.size(); ++f) {
        // dP/du from the two edge vectors and their UV differences; the sign says whether v runs
        // along n x t (as MikkTSpace's bitangent) or against it (a mirrored UV island).
        const Vec3& p0 = positions[faces[f][0]];
        const Vec3 e1 = sub(positions[faces[f][1]], p0), e2 = sub(positions[faces[f][2]], p0);
        const double du1 = uvs[f][1][0] - uvs[f][0][0], du2 = uvs[f][2][0] - uvs[f][0][0];
        const double dv1 = uvs[f][1][1] - uvs[f][0][1], dv2 = uvs[f][2][1] - uvs[f][0][1];
        const double det = du1 * dv2 - du2 * dv1;
        const Vec3 normal = cross(e1, e2);
        Vec3 dpdu{1, 0, 0}, dpdv{0, 1, 0};
        if (det != 0) {
          dpdu = uv_u_direction(p0, positions[faces[f][1]], positions[faces[f][2]], uvs[f][0], uvs[f][1], uvs[f][2]);
          dpdv = scaled(sub(scaled(e2, du1), scaled(e1, du2)), 1.0 / det);
        }
        const float sign = dot(cross(normal, dpdu), dpdv) < 0 ? -1.0f : 1.0f;
        face_tangents_[f] = {float(dpdu[0]), float(dpdu[1]), float(dpdu[2]), sign};
      }
    }
  }

  TangentFrame at(const TexelSite& site) const {
    const int32_t f = site.face;
    Vec3 n{0, 0, 0}, t{0, 0, 0};
    float sign = 1.0f;
    float heaviest = -1.0f;
    for (int c = 0; c < 3; ++c) {
      const double w = site.weights[c];
      if (target_.normals) {
        const auto& nc = (*target_.normals)[f][c];
        n = axpy(n, w, Vec3{nc[0], nc[1], nc[2]});
      } else {
        n = axpy(n, w, vertex_normals_[(*target_.faces)[f][c]]);
      }
      if (target_.tangents) {
        const auto& tc = (*target_.tangents)[f][c];
        t = axpy(t, w, Vec3{tc[0], tc[1], tc[2]});
        if (site.weights[c] > heaviest) heaviest = site.weights[c], sign = tc[3] < 0 ? -1.0f : 1.0f;
      }
    }
    if (!target_.tangents) {
      const auto& tf = face_tangents_[f];
      t = {tf[0], tf[1], tf[2]};
      sign = tf[3];
    }
    TangentFrame frame;
    frame.n = normalised(n, {0, 0, 1});
    // Gram-Schmidt against the interpolated normal, as the renderer does; a tangent along the normal
    // (degenerate UVs) falls back to any direction in the tangent plane.
    Vec3 in_plane = axpy(t, -dot(t, frame.n), frame.n);
    if (!(length(in_plane) > 1e-12)) {
      const Vec3 any = std::abs(frame.n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
      in_plane = axpy(any, -dot(any, frame.n), frame.n);
    }
    frame.t = normalised(in_plane);
    frame.b = scaled(cross(frame.n, frame.t), sign);
    return frame;
  }

 private:
  const BakeTarget& target_;
  std::vector<Vec3> vertex_normals_;
  std::vector<std::array<float, 4>> face_tangents_;
};

// The sample's right and up directions (image x, and image -y) on a surface face under its copy.
struct SampleAxes {
  Vec3 right{}, up{};
};

SampleAxes sample_axes(const SimilarityMap& map) {
  const double det = map.m[0][0] * map.m[1][1] - map.m[0][1] * map.m[1][0];
  if (!(std::abs(det) > 0)) return {map.frame.t1, map.frame.t2};
  // (u, v) = m^-1 (x, y): image +x is m^-1's first column, image +y (down) its second.
  const double ru = map.m[1][1] / det, rv = -map.m[1][0] / det;
  const double du = -map.m[0][1] / det, dv = map.m[0][0] / det;
  return {normalised(add(scaled(map.frame.t1, ru), scaled(map.frame.t2, rv))),
          normalised(scaled(add(scaled(map.frame.t1, du), scaled(map.frame.t2, dv)), -1.0))};
}

// Turns the sample-frame normal n (x right, y up, z out of the image) copied through `axes` into the
// target's tangent frame: the copy's axes are laid into the target's tangent plane, so the bump is
// relative to the normal the renderer shades with, not the synthesized surface's facet.
void rotate_normal(float* n, const SampleAxes& axes, const TangentFrame& target) {
  const Vec3 right = normalised(axpy(axes.right, -dot(axes.right, target.n), target.n), target.t);
  const Vec3 up = normalised(axpy(axes.up, -dot(axes.up, target.n), target.n), target.b);
  const Vec3 world = add(add(scaled(right, n[0]), scaled(up, n[1])), scaled(target.n, n[2]));
  n[0] = float(dot(world, target.t));
  n[1] = float(dot(world, target.b));
  n[2] = float(dot(world, target.n));
}

}  // namespace

BakeOptions::Filter parse_bake_filter(const std::string& name) {
  if (name == "auto") return BakeOptions::Filter::Auto;
  if (name == "nearest") return BakeOptions::Filter::Nearest;
  if (name == "bilinear") return BakeOptions::Filter::Bilinear;
  if (name == "bicubic") return BakeOptions::Filter::Bicubic;
  throw InputError("filter must be 'auto', 'nearest', 'bilinear' or 'bicubic', got '" + name + "'");
}

BakeResult bake(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                const FaceValues& source_colours, const std::vector<Vec3>& target_positions,
                const std::vector<Triangle>& target_faces, const Uvs& target_uvs, const BakeOptions& options,
                Progress& progress) {
  check_mesh(source_positions, source_faces, "the synthesized surface");
  if (source_colours.size() != source_faces.size())
    throw InputError("source_colors must have one row per source face");
  check_target(target_positions, target_faces, target_uvs, options);
  return bake_with(source_positions, source_faces, target_positions, target_faces, target_uvs, 3, options, progress,
                   [&](size_t, const ClosestHit& hit, float* texel) {
                     const Rgb& c = source_colours[hit.primitive];
                     texel[0] = c[0], texel[1] = c[1], texel[2] = c[2];
                   });
}

namespace {

// Everything bake_sample reads, checked before any work.
void check_sample_bake(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                       const CornerCoordinates& coords, const ChannelImage& sample, const BakeTarget& target,
                       const BakeOptions& options) {
  check_mesh(source_positions, source_faces, "the synthesized surface");
  if (coords.size() != source_faces.size())
    throw InputError("source_coords must have one (3, 2) entry per source face");
  if (sample.width < 1 || sample.height < 1 || sample.channels < 1 || sample.channels > 64 || !sample.values)
    throw InputError("the sample image must be a non-empty H x W x C image with 1..64 channels");
  for (size_t f = 0; f < coords.size(); ++f)
    for (const auto& p : coords[f])
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
        throw InputError("source_coords of face " + std::to_string(f) + " are not finite");
  check_target(*target.positions, *target.faces, *target.uvs, options);
  const int32_t nc = options.normal_channel;
  const bool normals = nc >= 0;
  if (normals && nc + 3 > sample.channels)
    throw InputError("the normal map's channels " + std::to_string(nc) + ".." + std::to_string(nc + 2) +
                     " are not all in the sample's " + std::to_string(sample.channels));
  if (target.tangents && target.tangents->size() != target.faces->size())
    throw InputError("target_tangents must have one (3, 4) entry per target face");
  if (target.normals && target.normals->size() != target.faces->size())
    throw InputError("target_normals must have one (3, 3) entry per target face");
  if (target.tangents)
    for (size_t f = 0; f < target.tangents->size(); ++f)
      for (const auto& t : (*target.tangents)[f])
        if (!std::isfinite(t[0]) || !std::isfinite(t[1]) || !std::isfinite(t[2]) || !std::isfinite(t[3]))
          throw InputError("target_tangents of face " + std::to_string(f) + " are not finite");
  if (target.normals)
    for (size_t f = 0; f < target.normals->size(); ++f)
      for (const auto& n : (*target.normals)[f])
        if (!std::isfinite(n[0]) || !std::isfinite(n[1]) || !std::isfinite(n[2]))
          throw InputError("target_normals of face " + std::to_string(f) + " are not finite");
}

// Where a surface point p of face f reads in the sample: through the face's corner coordinates
// (continuous across an edge whose two faces continue one copy), or through the face's similarity
// (undistorted, a small step at every edge).
struct CopyReader {
  const std::vector<Vec3>& positions;
  const std::vector<Triangle>& faces;
  const CornerCoordinates& coords;
  const std::vector<SimilarityMap>& maps;
  BakeOptions::Map map;

  void position(int32_t f, const Vec3& p, double& x, double& y) const {
    if (map == BakeOptions::Map::Similarity) return maps[f].apply(p, x, y);
    const Triangle& t = faces[f];
    const auto b = barycentric(p, positions[t[0]], positions[t[1]], positions[t[2]]);
    x = b[0] * coords[f][0][0] + b[1] * coords[f][1][0] + b[2] * coords[f][2][0];
    y = b[0] * coords[f][0][1] + b[1] * coords[f][1][1] + b[2] * coords[f][2][1];
  }
};

// One scale for every face's copy (sample pixels per surface unit): the ratio of the copies' total
// area to the surface's. Per-face fits would copy each triangle's area error into the texture.
double pixels_per_unit(const Level& surface, const CornerCoordinates& coords) {
  double sample_area = 0, surface_area = 0;
  for (size_t f = 0; f < coords.size(); ++f) {
    const auto& c = coords[f];
    sample_area += 0.5 * std::abs((c[1][0] - c[0][0]) * (c[2][1] - c[0][1]) - (c[2][0] - c[0][0]) * (c[1][1] - c[0][1]));
    surface_area += surface.areas[f];
  }
  return surface_area > 0 ? std::sqrt(sample_area / surface_area) : 0.0;
}

// Edges where the two faces' maps disagree (a cut between copies, or a step between neighbouring
// faces of one copy) by more than a hundredth of a pixel at the edge's midpoint: blended.
std::vector<std::array<uint8_t, 3>> find_cuts(const Level& surface, const CopyReader& reader) {
  constexpr double kAgree = 1e-2;  // pixels
  std::vector<std::array<uint8_t, 3>> cut(surface.faces.size(), {0, 0, 0});
  tbb::parallel_for(int32_t(0), surface.face_count(), [&](int32_t f) {
    for (int e = 0; e < 3; ++e) {
      const int32_t t = surface.twins[f][e];
      if (t == kNone) continue;
      Vec3 mid;
      const Vec3& a = surface.positions[surface.faces[f][e]];
      const Vec3& b = surface.positions[surface.faces[f][(e + 1) % 3]];
      for (int k = 0; k < 3; ++k) mid[k] = (a[k] + b[k]) / 2;
      double x0, y0, x1, y1;
      reader.position(f, mid, x0, y0);
      reader.position(t / 3, mid, x1, y1);
      cut[f][e] = pmath::hypot(x1 - x0, y1 - y0) > kAgree;
    }
  });
  return cut;
}

// Each target face's texel u direction on the surface (for the whole-pixel test without normals).
std::vector<Vec3> target_u_directions(const BakeTarget& target) {
  const auto& tp = *target.positions;
  const auto& tf = *target.faces;
  std::vector<Vec3> target_u(tf.size());
  for (size_t f = 0; f < tf.size(); ++f)
    target_u[f] = normalised(uv_u_direction(tp[tf[f][0]], tp[tf[f][1]], tp[tf[f][2]], (*target.uvs)[f][0],
                                            (*target.uvs)[f][1], (*target.uvs)[f][2]));
  return target_u;
}

}  // namespace

BakeResult bake_sample(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                       const CornerCoordinates& coords, const ChannelImage& sample, const BakeTarget& target,
                       const BakeOptions& options, Progress& progress) {
  check_sample_bake(source_positions, source_faces, coords, sample, target, options);
  const int32_t nc = options.normal_channel;
  const bool normals = nc >= 0;

  Level surface;  // the synthesized surface's adjacency, centroids and areas
  surface.positions = source_positions;
  surface.faces = source_faces;
  complete_level(surface);
  const double scale = pixels_per_unit(surface, coords);
  std::vector<SimilarityMap> maps(source_faces.size());
  tbb::parallel_for(int32_t(0), surface.face_count(),
                    [&](int32_t f) { maps[f] = fit_similarity(surface, f, coords[f], scale); });
  std::vector<SampleAxes> axes;
  if (normals) {
    axes.resize(maps.size());
    tbb::parallel_for(int32_t(0), surface.face_count(), [&](int32_t f) { axes[f] = sample_axes(maps[f]); });
  }
  const TargetFrames target_frames(target);
  std::vector<TexelSite> sites;
  const CopyReader reader{source_positions, source_faces, coords, maps, options.map};
  const std::vector<std::array<uint8_t, 3>> cut = find_cuts(surface, reader);

  std::atomic<int64_t> blended{0};
  const int channels = sample.channels;
  const double band = options.seam_band;
  std::vector<float> footprint;  // surface units per texel, per texel
  // Auto reads whole pixels where a copy lays the texel grid on the pixel grid: it needs each texel's
  // u direction (from the tangent frame with normals, else from its target face's UVs).
  const bool whole_pixels = options.filter == BakeOptions::Filter::Auto;
  std::vector<int32_t> target_face;
  const std::vector<Vec3> target_u = whole_pixels && !normals ? target_u_directions(target) : std::vector<Vec3>{};
  auto shade = [&](size_t texel_index, const ClosestHit& hit, float* texel) {
    const int32_t f = hit.primitive;
    // About one sample pixel per texel: copies that lay the texel grid on the pixel grid read whole
    // pixels, the others bilinearly, as a rotation of the sample does; magnified: bicubic.
    const double pixels_per_texel = footprint[texel_index] * scale;
    const bool one_to_one = pixels_per_texel > 0.7 && pixels_per_texel < 1.5;
    TangentFrame frame;
    if (normals) frame = target_frames.at(sites[texel_index]);
    // The texels' u direction on the surface, for the whole-pixel test.
    const Vec3 texel_u = normals ? frame.t : whole_pixels ? target_u[target_face[texel_index]] : Vec3{0, 0, 0};
    auto read_through = [&](int32_t face, double x, double y, double w, double* acc) {
      using Filter = BakeOptions::Filter;
      Filter filter = options.filter;
      if (filter == Filter::Auto)
        filter = !one_to_one ? Filter::Bicubic : maps[face].grid_aligned(texel_u) ? Filter::Nearest : Filter::Bilinear;
      double value[64] = {};
      if (filter == Filter::Nearest) read_nearest(sample, x, y, 1.0, value);
      else if (filter == Filter::Bilinear) read_bilinear(sample, x, y, 1.0, value);
      else read_bicubic(sample, x, y, 1.0, value);
      if (normals) {  // each copy's normal turns with its own copy before two copies blend
        float n[3] = {float(value[nc]), float(value[nc + 1]), float(value[nc + 2])};
        rotate_normal(n, axes[face], frame);
        for (int k = 0; k < 3; ++k) value[nc + k] = n[k];
      }
      for (int k = 0; k < channels; ++k) acc[k] += w * value[k];
    };
    const Triangle& tri = source_faces[f];
    const auto b = barycentric(hit.point, source_positions[tri[0]], source_positions[tri[1]], source_positions[tri[2]]);
    double acc[64] = {};
    double own = 1.0;
    for (int e = 0; e < 3 && band > 0; ++e) {
      const double from_edge = b[(e + 2) % 3];  // 0 on edge e, 1 at the opposite corner
      if (!cut[f][e] || from_edge >= band) continue;
      // Both sides of the cut weigh 1/2 on the edge, fading to 0 at the band's end: continuous across it.
      const double w = 0.5 * (1.0 - from_edge / band);
      double x, y;
      const int32_t g = surface.twins[f][e] / 3;
      reader.position(g, hit.point, x, y);
      read_through(g, x, y, w, acc);
      own -= w;
    }
    if (own < 1.0) blended.fetch_add(1, std::memory_order_relaxed);
    double x, y;
    reader.position(f, hit.point, x, y);
    read_through(f, x, y, own, acc);
    // The normal keeps the length it was read with: filtered normal maps hold vectors shorter than
    // one (rock058's average 0.94), and normalising would tilt every texel's encoding away from the
    // sample's (the renderer normalises anyway). Only a vector without direction becomes the normal.
    if (normals && !(length(Vec3{acc[nc], acc[nc + 1], acc[nc + 2]}) > 1e-6))
      acc[nc] = 0, acc[nc + 1] = 0, acc[nc + 2] = 1;
    for (int k = 0; k < channels; ++k) texel[k] = float(acc[k]);
  };
  BakeResult out = bake_with(source_positions, source_faces, *target.positions, *target.faces, *target.uvs, channels,
                             options, progress, shade, TexelExtras{&footprint, normals ? &sites : nullptr, whole_pixels && !normals ? &target_face : nullptr});
  out.texels_blended = blended;
  out.tangents_given = normals && target.tangents != nullptr;
  return out;
}

}  // namespace surfsynth
