// Convolution and pyramids (§4.5, §4.7; docs/design.md "Pyramids") on the analysis lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "surfsynth/hierarchy/convolution.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/image/image_grid.hpp"
#include "surfsynth/hierarchy/pyramid.hpp"

using namespace surfsynth;

namespace {

std::shared_ptr<const Hierarchy> lattice(int32_t m, int levels) {
  return std::make_shared<const Hierarchy>(build_lattice_hierarchy(m, levels));
}

FaceValues random_values(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  FaceValues v(n);
  for (Rgb& x : v) x = {u(rng), u(rng), u(rng)};
  return v;
}

}  // namespace

TEST(Convolution, SigmaOnTheLatticeIsTheAnalyticValue) {
  const auto h = lattice(64, 4);
  for (int k = 0; k < h->level_count(); ++k) {
    const double s = std::ldexp(1.0, 3 - k) * 2.0 / std::sqrt(3.0);  // edge length at level k
    EXPECT_NEAR(max_adjacent_centroid_distance(h->levels[k]), s / std::sqrt(3.0), 1e-9) << k;
  }
}

TEST(Convolution, TheMeanWidthGivesTheLatticeItsOwnKernels) {
  // Every adjacent-centroid distance of the lattice is the same, so the mean-width kernels (which
  // metrics.py measures surfaces with) are its paper kernels, row for row, faces at 3 sigma included.
  const auto h = lattice(64, 4);
  for (int k = 1; k < h->level_count(); ++k) {
    const Kernel largest = build_kernel(h->levels[k]);
    const Kernel mean = build_kernel(h->levels[k], 3.0, KernelWidth::Mean);
    EXPECT_NEAR(mean.sigma, largest.sigma, 1e-12 * largest.sigma) << k;
    ASSERT_EQ(mean.offsets, largest.offsets) << k;
    EXPECT_EQ(mean.indices, largest.indices) << k;
    for (size_t e = 0; e < largest.weights.size(); ++e) ASSERT_NEAR(mean.weights[e], largest.weights[e], 1e-6) << k;
  }
}

TEST(Convolution, OnAnUnevenMeshTheMeanWidthIsNarrowerThanTheLargest) {
  // Jittered vertices make a few adjacent centroids far apart: the largest distance, the paper's sigma,
  // follows them, the mean stays near the lattice's.
  const auto h = lattice(64, 2);
  Level level = h->levels.back();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (Vec3& p : level.positions) p = {p[0] + jitter(rng), p[1] + jitter(rng), p[2]};
  complete_level(level);
  const double even = max_adjacent_centroid_distance(h->levels.back());
  const double mean = mean_adjacent_centroid_distance(level), largest = max_adjacent_centroid_distance(level);
  EXPECT_NEAR(mean, even, 0.1 * even);
  EXPECT_GT(largest, 1.25 * mean);
  EXPECT_EQ(build_kernel(level, 3.0, KernelWidth::Mean).sigma, mean);
  EXPECT_THROW(parse_kernel_width("widest"), InputError);
  EXPECT_EQ(parse_kernel_width("mean"), KernelWidth::Mean);
}

TEST(Convolution, ANeedleFaceIsRefusedNotAllowedToExhaustMemory) {
  // One vertex of a 256 x 256 lattice level pulled far out makes its faces needles: sigma, the largest
  // adjacent centroid distance, then spans the level and every kernel row would hold all its faces.
  const auto h = lattice(256, 2);
  Level level = h->levels.back();
  ASSERT_GT(level.face_count(), 100000);  // above the smallest row cap (65536)
  level.positions[level.faces[level.face_count() / 2][0]][2] = 1e4;
  complete_level(level);
  EXPECT_THROW(build_kernel(level), InputError);
  EXPECT_NO_THROW(build_kernel(h->levels.back()));
}

TEST(Convolution, InteriorSupportHas25FacesAndWeightsNormalise) {
  const auto h = lattice(64, 3);
  const Level& level = h->levels[2];
  const Kernel kernel = build_kernel(level);
  int interior_checked = 0;
  for (int32_t f = 0; f < level.face_count(); ++f) {
    const int64_t n = kernel.offsets[f + 1] - kernel.offsets[f];
    const Vec3& c = level.centroids[f];
    if (c[0] > 8 && c[0] < 56 && c[1] > 8 && c[1] < 56) {
      EXPECT_EQ(n, 25);
      ++interior_checked;
    }
  }
  // Normalised weights sum to one: convolving a constant gives the constant.
  EXPECT_GT(interior_checked, 100);
  FaceValues ones(level.faces.size(), Rgb{1, 1, 1});
  for (const Rgb& v : convolve(kernel, ones)) EXPECT_NEAR(v[0], 1.0f, 1e-6);
}

TEST(Pyramid, ConstantStaysConstantAndLaplacianIsZero) {
  const auto h = lattice(64, 4);
  const PyramidOperators ops(h);
  for (UpsampleMode mode : {UpsampleMode::Paper, UpsampleMode::Centre}) {
    const FaceValues finest(h->levels.back().faces.size(), Rgb{0.3f, 0.6f, 0.9f});
    const Pyramid p = build_pyramid(ops, finest, mode);
    for (int k = 0; k < h->level_count(); ++k) {
      for (const Rgb& v : p.gaussian[k]) EXPECT_NEAR(v[1], 0.6f, 1e-6);
      if (k > 0) {
        for (const Rgb& v : p.laplacian[k]) EXPECT_NEAR(v[2], 0.0f, 1e-6);
      }
    }
  }
}

TEST(Pyramid, ReconstructionIsExactInBothModes) {
  const auto h = lattice(64, 4);
  const PyramidOperators ops(h);
  const FaceValues finest = random_values(h->levels.back().faces.size(), 7);
  for (UpsampleMode mode : {UpsampleMode::Paper, UpsampleMode::Centre}) {
    const Pyramid p = build_pyramid(ops, finest, mode);
    const FaceValues back = reconstruct(ops, p, mode);
    double err = 0;
    for (size_t f = 0; f < back.size(); ++f)
      for (int c = 0; c < 3; ++c) err = std::max(err, double(std::abs(back[f][c] - finest[f][c])));
    EXPECT_LT(err, 1e-5) << to_string(mode);
  }
}

TEST(Pyramid, CentreModeUpsamplesIntoCentreChildrenOnly) {
  // With a delta at one coarse face, expand() in centre mode is a normalised Gaussian interpolation:
  // values stay within [0, 1] and peak at the face's centre child.
  const auto h = lattice(32, 2);
  const PyramidOperators ops(h);
  FaceValues coarse(h->levels[0].faces.size(), Rgb{0, 0, 0});
  const int32_t f = h->levels[0].face_count() / 2;
  coarse[f] = {1, 1, 1};
  const FaceValues fine = expand(ops, 1, coarse, UpsampleMode::Centre);
  const int32_t centre = h->levels[0].children[f][kCentre];
  for (const Rgb& v : fine) {
    EXPECT_GE(v[0], 0.0f);
    EXPECT_LE(v[0], fine[centre][0] + 1e-7f);
  }
}

TEST(Pyramid, PaperModeNeedsColours) {
  Hierarchy copy = build_lattice_hierarchy(32, 2);
  for (Level& l : copy.levels) l.parity.clear();
  const PyramidOperators ops(std::make_shared<const Hierarchy>(copy));
  const FaceValues coarse(copy.levels[0].faces.size(), Rgb{1, 1, 1});
  EXPECT_THROW(expand(ops, 1, coarse, UpsampleMode::Paper), std::invalid_argument);
  EXPECT_NO_THROW(expand(ops, 1, coarse, UpsampleMode::Centre));
}

TEST(Pyramid, ProjectWithoutAHeldKernelBuildsTheSameRowsBlockByBlock) {
  // 110,592 faces at the finest level: more than one block (65,536) of streamed rows.
  const auto h = lattice(256, 4);
  const PyramidOperators held(h);
  const PyramidOperators streamed(h, false);
  const int k = h->level_count() - 1;
  ASSERT_GT(h->levels[k].face_count(), 1 << 16);
  const FaceValues coarse = random_values(h->levels[k - 1].faces.size(), 3);
  for (UpsampleMode mode : {UpsampleMode::Paper, UpsampleMode::Centre}) {
    const FaceValues a = expand(held, k, coarse, mode);
    const FaceValues b = expand(streamed, k, coarse, mode);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(a == b) << to_string(mode);
  }
}

TEST(Pyramid, ReduceWithoutAHeldKernelReadsTheSameRows) {
  // 110,592 faces at the coarser level: more than one block (65,536) of parents.
  const auto h = lattice(512, 3);
  const PyramidOperators held(h);
  const PyramidOperators streamed(h, false);
  const int k = h->level_count() - 1;
  ASSERT_GT(h->levels[k - 1].face_count(), 1 << 16);
  const FaceValues fine = random_values(h->levels[k].faces.size(), 4);
  EXPECT_TRUE(reduce(held, k, fine) == reduce(streamed, k, fine));
}

namespace {

// Per level k >= 1, the area-weighted mean squared Laplacian of a whole pyramid.
std::vector<double> every_face_band_energies(const Hierarchy& h, const Pyramid& p) {
  std::vector<double> out;
  for (int k = 1; k < h.level_count(); ++k) {
    double sum = 0, area = 0;
    for (int32_t f = 0; f < h.levels[k].face_count(); ++f) {
      for (int c = 0; c < 3; ++c) sum += h.levels[k].areas[f] * double(p.laplacian[k][f][c]) * p.laplacian[k][f][c];
      area += h.levels[k].areas[f];
    }
    out.push_back(sum / (3 * area));
  }
  return out;
}

}  // namespace

TEST(Pyramid, BandEnergiesOnDrawnFacesEstimateTheWholePyramids) {
  const auto h = lattice(128, 4);
  // Smooth plus noise: every band carries energy.
  FaceValues fine = random_values(h->levels.back().faces.size(), 6);
  for (size_t f = 0; f < fine.size(); ++f)
    for (int c = 0; c < 3; ++c) fine[f][c] += float(std::sin(h->levels.back().centroids[f][0] * 20.0 + c));
  const PyramidOperators ops(h, true, KernelWidth::Mean);
  const PyramidOperators streamed(h, false, KernelWidth::Mean);
  for (UpsampleMode mode : {UpsampleMode::Paper, UpsampleMode::Centre}) {
    const std::vector<double> whole = every_face_band_energies(*h, build_pyramid(ops, fine, mode));
    const std::vector<double> all = band_energies(streamed, fine, mode, 1 << 30, 0);
    const std::vector<double> drawn = band_energies(streamed, fine, mode, 4000, 0);
    ASSERT_EQ(all.size(), whole.size());
    for (size_t b = 0; b < whole.size(); ++b) {
      EXPECT_NEAR(all[b] / whole[b], 1.0, 1e-9) << b;
      EXPECT_NEAR(drawn[b] / whole[b], 1.0, 0.08) << b;
    }
    EXPECT_EQ(drawn, band_energies(streamed, fine, mode, 4000, 0));  // seeded
    EXPECT_NE(drawn.back(), band_energies(streamed, fine, mode, 4000, 1).back());
    EXPECT_EQ(all, band_energies(ops, fine, mode, 1 << 30, 0));  // held kernels read alike
  }
}
