#include "surfsynth/image/image_grid.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <unordered_map>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/base/vec3.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"

namespace surfsynth {

namespace {

std::string size_text(int64_t w, int64_t h) { return std::to_string(w) + " x " + std::to_string(h); }

// Area-weighted resampling of one axis: output sample o covers input [o * n / t, (o + 1) * n / t).
SampleImage resample_axis(const SampleImage& in, int32_t target, bool horizontal) {
  const int32_t n = horizontal ? in.width : in.height;
  SampleImage out;
  out.width = horizontal ? target : in.width;
  out.height = horizontal ? in.height : target;
  out.pixels.assign(static_cast<size_t>(out.width) * out.height, Rgb{0, 0, 0});
  const double scale = double(n) / target;
  tbb::parallel_for(int32_t(0), target, [&](int32_t o) {
    const double lo = o * scale, hi = (o + 1) * scale;
    const int32_t first = static_cast<int32_t>(std::floor(lo));
    const int32_t last = std::min(n - 1, static_cast<int32_t>(std::ceil(hi)) - 1);
    const int32_t lines = horizontal ? in.height : in.width;
    for (int32_t line = 0; line < lines; ++line) {
      double acc[3] = {0, 0, 0};
      for (int32_t s = first; s <= last; ++s) {
        const double w = std::min<double>(s + 1, hi) - std::max<double>(s, lo);
        const Rgb& p = horizontal ? in.at(s, line) : in.at(line, s);
        for (int c = 0; c < 3; ++c) acc[c] += w * p[c];
      }
      Rgb& q = horizontal ? out.pixels[static_cast<size_t>(line) * out.width + o]
                          : out.pixels[static_cast<size_t>(o) * out.width + line];
      for (int c = 0; c < 3; ++c) q[c] = static_cast<float>(acc[c] / (hi - lo));
    }
  });
  return out;
}

SampleImage crop(const SampleImage& in, int32_t x0, int32_t y0, int32_t w, int32_t h) {
  SampleImage out;
  out.width = w;
  out.height = h;
  out.pixels.resize(static_cast<size_t>(w) * h);
  for (int32_t y = 0; y < h; ++y)
    for (int32_t x = 0; x < w; ++x) out.pixels[static_cast<size_t>(y) * w + x] = in.at(x0 + x, y0 + y);
  return out;
}

int64_t lattice_key(int64_t i, int64_t j) { return (i << 32) ^ (j & 0xffffffffLL); }

// Lattice vertex V(i, j) = i e1 + j e2 at a level with edge length s and row height h.
Vec3 lattice_point(int64_t i, int64_t j, double s, double h) {
  return {double(i) * s + double(j) * (s / 2), double(j) * h, 0.0};
}

// Children of a lattice face in the doubled lattice, in slot order {centre, corner@v0, @v1, @v2}
// (§4.6; docs/design.md "Analysis side").
std::array<LatticeCell, 4> lattice_children(const LatticeCell& f) {
  const int64_t I = 2 * f.i, J = 2 * f.j;
  if (f.down == 0) return {{{I, J, 1}, {I, J, 0}, {I + 1, J, 0}, {I, J + 1, 0}}};
  return {{{I + 1, J + 1, 0}, {I + 1, J, 1}, {I + 1, J + 1, 1}, {I, J + 1, 1}}};
}

Level make_lattice_level(const std::vector<LatticeCell>& lattice, double s, double h) {
  Level level;
  std::unordered_map<int64_t, int32_t> vertex_of;
  level.faces.reserve(lattice.size());
  for (const LatticeCell& f : lattice) {
    Triangle tri;
    const auto corners = f.corners();
    for (int c = 0; c < 3; ++c) {
      const int64_t key = lattice_key(corners[c][0], corners[c][1]);
      auto [it, fresh] = vertex_of.try_emplace(key, level.vertex_count());
      if (fresh) level.positions.push_back(lattice_point(corners[c][0], corners[c][1], s, h));
      tri[c] = it->second;
    }
    level.faces.push_back(tri);
  }
  complete_level(level);
  return level;
}

Rgb bilinear(const SampleImage& img, double u, double v) {
  u = std::clamp(u, 0.0, double(img.width - 1));
  v = std::clamp(v, 0.0, double(img.height - 1));
  const int32_t x0 = std::min(static_cast<int32_t>(u), img.width - 1), y0 = std::min(static_cast<int32_t>(v), img.height - 1);
  const int32_t x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const double fx = u - x0, fy = v - y0;
  Rgb out;
  for (int c = 0; c < 3; ++c) {
    const double top = img.at(x0, y0)[c] * (1 - fx) + img.at(x1, y0)[c] * fx;
    const double bottom = img.at(x0, y1)[c] * (1 - fx) + img.at(x1, y1)[c] * fx;
    out[c] = static_cast<float>(top * (1 - fy) + bottom * fy);
  }
  return out;
}

bool every_level_has_candidates(const Hierarchy& h) {
  for (int k = 0; k < h.level_count(); ++k) {
    const Level& level = h.levels[k];
    const auto eligible = eligible_faces(level, build_neighbourhoods(level, neighbourhood_size(k)));
    if (std::find(eligible.begin(), eligible.end(), 1) == eligible.end()) return false;
  }
  return true;
}

}  // namespace

int32_t minimum_sample_size(int levels) {
  if (levels < 1 || levels > limits::kMaxLevels)
    throw InputError("levels must be between 1 and " + std::to_string(limits::kMaxLevels) + ", got " +
                     std::to_string(levels));
  // Eligibility only depends on the number of level-0 rows r; levels 0 and 1 are the hardest.
  // Computed once per level count; atomic because callers release the GIL and may run concurrently.
  static std::atomic<int32_t> cached[limits::kMaxLevels + 1] = {};
  int32_t r = cached[levels].load();
  if (r == 0) {
    r = 1;
    while (!every_level_has_candidates(build_lattice_hierarchy(levels == 1 ? r : 2 * r, levels == 1 ? 1 : 2))) ++r;
    cached[levels].store(r);
  }
  return r << (levels - 1);
}

int32_t prepared_sample_size(int64_t height, int64_t width, const SampleOptions& options) {
  int64_t side = std::min(height, width);
  if (options.max_size != 0 && side > options.max_size) side = options.max_size;
  const int64_t step = int64_t(1) << (options.levels - 1);
  return static_cast<int32_t>(side / step * step);
}

PreparedSample prepare_sample(const float* values, int64_t height, int64_t width, int64_t channels,
                              const SampleOptions& options) {
  const int levels = options.levels;
  const int32_t min_size = minimum_sample_size(levels);  // validates levels
  if (height <= 0 || width <= 0) throw InputError("image is empty (" + size_text(width, height) + " pixels)");
  if (channels < 1 || channels > 4)
    throw InputError("image must have 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA) channels, got " +
                     std::to_string(channels));
  if (std::min(height, width) < min_size)
    throw InputError("image of " + size_text(width, height) + " pixels is too small for levels=" +
                     std::to_string(levels) + ": it needs at least " + std::to_string(min_size) + " x " +
                     std::to_string(min_size) + " (use fewer levels or a larger sample)");
  if (options.max_size != 0 && options.max_size < min_size)
    throw InputError("max_size " + std::to_string(options.max_size) + " is below the smallest sample " +
                     std::to_string(min_size) + " px that levels=" + std::to_string(levels) +
                     " needs (raise max_size or use fewer levels)");
  if (height * width > (int64_t(1) << 28)) throw InputError("image of " + size_text(width, height) + " pixels is too large");

  PreparedSample out;
  SampleImage& img = out.image;
  img.width = static_cast<int32_t>(width);
  img.height = static_cast<int32_t>(height);
  img.pixels.resize(static_cast<size_t>(width) * height);
  bool outside_unit = false;
  for (int64_t p = 0; p < width * height; ++p) {
    const float* px = values + p * channels;
    for (int64_t c = 0; c < channels; ++c)
      if (!std::isfinite(px[c]))
        throw InputError("image has a non-finite value (NaN or infinity) at row " + std::to_string(p / width) +
                         ", column " + std::to_string(p % width));
    Rgb rgb = channels >= 3 ? Rgb{px[0], px[1], px[2]} : Rgb{px[0], px[0], px[0]};
    for (float v : rgb) outside_unit |= v < 0.0f || v > 1.0f;
    img.pixels[p] = rgb;
  }
  if (channels == 1 || channels == 2) out.notes.push_back("grey sample expanded to RGB");
  if (channels == 2 || channels == 4) out.notes.push_back("alpha channel dropped");
  if (outside_unit) out.notes.push_back("sample values outside [0, 1] kept as they are");

  out.frame.input_width = static_cast<int32_t>(width);
  out.frame.input_height = static_cast<int32_t>(height);
  if (width != height) {
    const int32_t side = static_cast<int32_t>(std::min(width, height));
    out.frame.offset_x = (img.width - side) / 2;
    out.frame.offset_y = (img.height - side) / 2;
    img = crop(img, (img.width - side) / 2, (img.height - side) / 2, side, side);
    out.notes.push_back("centre-cropped from " + size_text(width, height) + " to " + size_text(side, side) +
                        " (the sample must be square)");
  }
  if (options.max_size != 0 && img.width > options.max_size) {
    const int32_t before = img.width;
    img = resample_axis(resample_axis(img, options.max_size, true), options.max_size, false);
    out.frame.scale = double(before) / img.width;
    out.notes.push_back("downscaled from " + size_text(before, before) + " to " +
                        size_text(img.width, img.height) + " (max_size)");
  }
  const int32_t step = int32_t(1) << (levels - 1);
  const int32_t m = img.width / step * step;
  if (m != img.width) {
    const int32_t before = img.width;
    img = crop(img, (before - m) / 2, (before - m) / 2, m, m);
    out.frame.offset_x += (before - m) / 2 * out.frame.scale;
    out.frame.offset_y += (before - m) / 2 * out.frame.scale;
    out.notes.push_back("centre-cropped from " + size_text(before, before) + " to " + size_text(m, m) +
                        " (a multiple of 2^(levels-1) = " + std::to_string(step) + ")");
  }
  return out;
}

Hierarchy build_lattice_hierarchy(int32_t m, int levels, std::vector<LatticeCells>* cells) {
  SURFSYNTH_CHECK(m > 0 && levels >= 1, "bad lattice size");
  // Finest row height is 1 px, so level k has row height 2^(K-1-k) and edge 2/sqrt(3) times that.
  const double h0 = std::ldexp(1.0, levels - 1);
  const double s0 = h0 * 2.0 / std::sqrt(3.0);
  const double eps = 1e-9 * m;
  auto inside = [&](const LatticeCell& f) {
    for (const auto& c : f.corners()) {
      const Vec3 p = lattice_point(c[0], c[1], s0, h0);
      if (p[0] < -eps || p[0] > m + eps || p[1] < -eps || p[1] > m + eps) return false;
    }
    return true;
  };
  std::vector<LatticeCell> lattice;
  const int64_t rows = static_cast<int64_t>(std::floor(m / h0 + 1e-9));
  const int64_t span = static_cast<int64_t>(std::ceil(m / s0)) + rows + 2;
  for (int64_t j = 0; j < rows; ++j)
    for (int64_t i = -span; i <= span; ++i)
      for (int t = 0; t < 2; ++t)
        if (inside({i, j, t})) lattice.push_back({i, j, t});

  Hierarchy h;
  double s = s0, hh = h0;
  for (int k = 0; k < levels; ++k) {
    Level level = make_lattice_level(lattice, s, hh);
    if (cells) {  // the edge as the level's geometry gives it: face 0's first edge is a lattice edge
      const Triangle& t0 = level.faces[0];
      cells->emplace_back(lattice, length(sub(level.positions[t0[1]], level.positions[t0[0]])));
    }
    if (k == 0) {
      level.parents.assign(lattice.size(), kNone);
      level.parity.resize(lattice.size());
      for (size_t f = 0; f < lattice.size(); ++f) level.parity[f] = lattice[f].down == 0 ? kWhite : kBlack;
    } else {
      level.parents.resize(lattice.size());
      for (size_t f = 0; f < lattice.size(); ++f) level.parents[f] = static_cast<int32_t>(f / 4);
      inherit_parity(h.levels.back(), level);
    }
    h.levels.push_back(std::move(level));
    if (k + 1 == levels) break;
    // Children of face f are faces 4f .. 4f+3 of the next level, in slot order.
    std::vector<LatticeCell> finer;
    finer.reserve(lattice.size() * 4);
    Level& parent = h.levels.back();
    parent.children.resize(lattice.size());
    for (size_t f = 0; f < lattice.size(); ++f) {
      const auto ch = lattice_children(lattice[f]);
      for (int c = 0; c < 4; ++c) {
        parent.children[f][c] = static_cast<int32_t>(finer.size());
        finer.push_back(ch[c]);
      }
    }
    lattice = std::move(finer);
    s /= 2;
    hh /= 2;
  }
  return h;
}

AnalysisGrids build_analysis_grids(const SampleImage& square, int levels) {
  SURFSYNTH_CHECK(square.width == square.height && square.width > 0, "sample is not square");
  const int32_t m = square.width;
  // The 90-degree copy is an exact pixel permutation: rotated(x, y) = original(m - 1 - y, x).
  SampleImage rotated = square;
  for (int32_t y = 0; y < m; ++y)
    for (int32_t x = 0; x < m; ++x) rotated.pixels[static_cast<size_t>(y) * m + x] = square.at(m - 1 - y, x);

  AnalysisGrids grids;
  grids.hierarchy = build_lattice_hierarchy(m, levels, &grids.cells);
  const Level& finest = grids.hierarchy.levels.back();
  for (int g = 0; g < 2; ++g) {
    const SampleImage& img = g == 0 ? square : rotated;
    FaceValues& values = grids.finest_values[g];
    values.resize(finest.faces.size());
    tbb::parallel_for(int32_t(0), finest.face_count(), [&](int32_t f) {
      // Plane point (X, Y) is pixel (X - 1/2, m - Y - 1/2) in pixel-centre coordinates.
      const Vec3& c = finest.centroids[f];
      values[f] = bilinear(img, c[0] - 0.5, (m - c[1]) - 0.5);
    });
  }
  return grids;
}

}  // namespace surfsynth
