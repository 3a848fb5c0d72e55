#include "surfsynth/hierarchy/pyramid.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/random.hpp"

namespace surfsynth {

UpsampleMode parse_upsample_mode(const std::string& name) {
  if (name == "paper") return UpsampleMode::Paper;
  if (name == "centre" || name == "center") return UpsampleMode::Centre;
  throw InputError("upsample must be 'paper' or 'centre', got '" + name + "'");
}

const char* to_string(UpsampleMode mode) { return mode == UpsampleMode::Paper ? "paper" : "centre"; }

PyramidOperators::PyramidOperators(std::shared_ptr<const Hierarchy> h, bool build, KernelWidth kernel_width)
    : hierarchy(std::move(h)), width(kernel_width) {
  SURFSYNTH_CHECK(hierarchy && hierarchy->level_count() >= 1, "empty hierarchy");
  kernels.resize(hierarchy->level_count());
  if (build)
    for (int k = 1; k < hierarchy->level_count(); ++k) ensure_kernel(k);
}

void PyramidOperators::ensure_kernel(int k) {
  SURFSYNTH_CHECK(k >= 1 && k < hierarchy->level_count(), "kernel level out of range");
  if (kernels[k].offsets.empty()) kernels[k] = build_kernel(hierarchy->levels[k], 3.0, width);
}

void PyramidOperators::release_kernel(int k) { kernels.at(k) = Kernel{}; }

namespace {

void check_values(const PyramidOperators& ops, int k, const FaceValues& values, const char* what) {
  SURFSYNTH_CHECK(k >= 0 && k < ops.hierarchy->level_count(), "level out of range");
  if (values.size() != ops.hierarchy->levels[k].faces.size())
    throw InputError(std::string(what) + " has " + std::to_string(values.size()) + " values, level " +
                     std::to_string(k) + " has " + std::to_string(ops.hierarchy->levels[k].faces.size()) +
                     " faces");
}

// S(j) of eq. 7 at level k >= 1.
bool inherits(const Hierarchy& h, int k, int32_t j, UpsampleMode mode) {
  const Level& level = h.levels[k];
  if (mode == UpsampleMode::Paper) return level.parity[j] == kWhite;
  return h.levels[k - 1].children[level.parents[j]][kCentre] == j;
}

// expand() at face i of level k (eq. 7-8): the inheriting faces of its kernel row, or its own parent's
// value when the row has none (every support holds one; a safe fallback).
template <class Inherits>
Rgb expand_face(const Kernel& kernel, int32_t row, const Level& level, int32_t i, const FaceValues& coarse,
                Inherits inherits) {
  Rgb out = coarse[level.parents[i]];
  weighted_mean(kernel, row, inherits, [&](int32_t j) -> const Rgb& { return coarse[level.parents[j]]; }, out);
  return out;
}

}  // namespace

FaceValues reduce(const PyramidOperators& ops, int k, const FaceValues& gaussian_k) {
  SURFSYNTH_CHECK(k >= 1, "reduce needs a level above 0");
  check_values(ops, k, gaussian_k, "gaussian level");
  const Level& coarse = ops.hierarchy->levels[k - 1];
  FaceValues out(coarse.faces.size());
  if (!ops.kernels[k].offsets.empty()) {
    tbb::parallel_for(int32_t(0), coarse.face_count(), [&](int32_t p) {
      out[p] = convolve_face(ops.kernels[k], gaussian_k, coarse.children[p][kCentre]);
    });
    return out;
  }
  // No kernel held: only the centre children's rows are read, a quarter of the level, built a block
  // of parents at a time (the same rows, so the same values).
  constexpr int32_t kBlock = 1 << 16;
  const Level& level = ops.hierarchy->levels[k];
  const KernelShape shape = kernel_shape(level, 3.0, ops.width);
  std::vector<int32_t> centres;
  for (int32_t b = 0; b < coarse.face_count(); b += kBlock) {
    const int32_t end = std::min(coarse.face_count(), b + kBlock);
    centres.clear();
    for (int32_t p = b; p < end; ++p) centres.push_back(coarse.children[p][kCentre]);
    const Kernel rows = build_kernel_rows_at(level, shape, centres);
    tbb::parallel_for(b, end, [&](int32_t p) { out[p] = convolve_face(rows, gaussian_k, p - b); });
  }
  return out;
}

FaceValues expand(const PyramidOperators& ops, int k, const FaceValues& coarse,
                    UpsampleMode mode) {
  SURFSYNTH_CHECK(k >= 1, "expand needs a level above 0");
  check_values(ops, k - 1, coarse, "coarse level");
  const Hierarchy& h = *ops.hierarchy;
  if (mode == UpsampleMode::Paper && !(h.levels[k].has_parity()))
    throw InputError("upsample='paper' needs a 2-coloured hierarchy; use 'centre'");
  const Level& level = h.levels[k];
  std::vector<uint8_t> s(level.faces.size());
  tbb::parallel_for(int32_t(0), level.face_count(), [&](int32_t j) { s[j] = inherits(h, k, j, mode); });
  FaceValues out(level.faces.size());
  auto rows = [&](const Kernel& kernel) {
    tbb::parallel_for(kernel.first_row, kernel.first_row + kernel.face_count(), [&](int32_t i) {
      out[i] = expand_face(kernel, i, level, i, coarse, [&](int32_t j) { return s[j] != 0; });
    });
  };
  if (!ops.kernels[k].offsets.empty()) {
    rows(ops.kernels[k]);
  } else {
    // No kernel held: its rows are built a block at a time (the same rows, so the same values).
    constexpr int32_t kBlock = 1 << 16;
    const KernelShape shape = kernel_shape(level, 3.0, ops.width);
    for (int32_t b = 0; b < level.face_count(); b += kBlock)
      rows(build_kernel_rows(level, shape, b, std::min(level.face_count(), b + kBlock)));
  }
  return out;
}

Pyramid build_pyramid(const PyramidOperators& ops, const FaceValues& finest, UpsampleMode mode) {
  const int levels = ops.hierarchy->level_count();
  check_values(ops, levels - 1, finest, "finest values");
  Pyramid p;
  p.gaussian.resize(levels);
  p.laplacian.resize(levels);
  p.gaussian[levels - 1] = finest;
  for (int k = levels - 1; k >= 1; --k) p.gaussian[k - 1] = reduce(ops, k, p.gaussian[k]);
  for (int k = 1; k < levels; ++k) {
    const FaceValues predicted = expand(ops, k, p.gaussian[k - 1], mode);
    FaceValues& lap = p.laplacian[k];
    lap.resize(predicted.size());
    for (size_t f = 0; f < lap.size(); ++f)
      for (int c = 0; c < 3; ++c) lap[f][c] = p.gaussian[k][f][c] - predicted[f][c];
  }
  return p;
}

std::vector<double> band_energies(const PyramidOperators& ops, const FaceValues& finest, UpsampleMode mode,
                                  int32_t faces, uint64_t seed) {
  const Hierarchy& h = *ops.hierarchy;
  const int levels = h.level_count();
  check_values(ops, levels - 1, finest, "finest values");
  SURFSYNTH_CHECK(faces >= 1, "band energies need at least one face per level");
  if (mode == UpsampleMode::Paper && !h.levels[levels - 1].has_parity())
    throw InputError("upsample='paper' needs a 2-coloured hierarchy; use 'centre'");
  std::vector<FaceValues> gaussian(levels);
  gaussian[levels - 1] = finest;
  for (int k = levels - 1; k >= 1; --k) gaussian[k - 1] = reduce(ops, k, gaussian[k]);
  std::vector<double> out;
  for (int k = 1; k < levels; ++k) {
    const Level& level = h.levels[k];
    std::vector<int32_t> drawn = Random(seed + uint64_t(k)).permutation(level.face_count());
    if (int32_t(drawn.size()) > faces) drawn.resize(faces);
    std::sort(drawn.begin(), drawn.end());
    const Kernel rows = ops.kernels[k].offsets.empty()
                            ? build_kernel_rows_at(level, kernel_shape(level, 3.0, ops.width), drawn)
                            : Kernel{};
    const FaceValues& coarse = gaussian[k - 1];
    std::vector<double> weighted(drawn.size());
    tbb::parallel_for(size_t(0), drawn.size(), [&](size_t r) {
      const int32_t i = drawn[r];
      const Kernel& kernel = rows.offsets.empty() ? ops.kernels[k] : rows;
      const int32_t row = rows.offsets.empty() ? i : int32_t(r);
      const Rgb predicted = expand_face(kernel, row, level, i, coarse, [&](int32_t j) { return inherits(h, k, j, mode); });
      double e = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = double(gaussian[k][i][c]) - predicted[c];
        e += d * d;
      }
      weighted[r] = level.areas[i] * e;
    });
    double sum = 0, area = 0;
    for (size_t r = 0; r < drawn.size(); ++r) {
      sum += weighted[r];
      area += level.areas[drawn[r]];
    }
    out.push_back(area > 0 ? sum / (3 * area) : 0.0);
  }
  return out;
}

FaceValues inverse_step(const PyramidOperators& ops, int k, const FaceValues& laplacian_k,
                         const FaceValues& gaussian_k_minus_1, UpsampleMode mode) {
  check_values(ops, k, laplacian_k, "laplacian level");
  FaceValues out = expand(ops, k, gaussian_k_minus_1, mode);
  for (size_t f = 0; f < out.size(); ++f)
    for (int c = 0; c < 3; ++c) out[f][c] += laplacian_k[f][c];
  return out;
}

FaceValues reconstruct(const PyramidOperators& ops, const Pyramid& pyramid, UpsampleMode mode) {
  FaceValues g = pyramid.gaussian.at(0);
  for (int k = 1; k < ops.hierarchy->level_count(); ++k) g = inverse_step(ops, k, pyramid.laplacian.at(k), g, mode);
  return g;
}

}  // namespace surfsynth
