// The analysis lattice (§4.6; docs/design.md "Analysis side"): sizes, nesting, colours, sample preparation.
#include <gtest/gtest.h>

#include <cmath>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/image/image_grid.hpp"

using namespace surfsynth;

TEST(Lattice, FaceCountsMatchThePaperAndTheNotes) {
  EXPECT_EQ(build_lattice_hierarchy(12, 3).face_counts(), (std::vector<int64_t>{12, 48, 192}));
  EXPECT_EQ(build_lattice_hierarchy(128, 4).face_counts(), (std::vector<int64_t>{416, 1664, 6656, 26624}));
  EXPECT_EQ(build_lattice_hierarchy(256, 4).face_counts().front(), 1728);
}

TEST(Lattice, InvariantsHoldOnEveryLevel) {
  const Hierarchy h = build_lattice_hierarchy(64, 4);
  EXPECT_EQ(check_hierarchy(h), std::vector<std::string>{});
  EXPECT_TRUE(h.has_parity());
  for (int k = 0; k + 1 < h.level_count(); ++k) {
    const Level& parent = h.levels[k];
    const Level& child = h.levels[k + 1];
    for (int32_t f = 0; f < parent.face_count(); ++f) {
      // On the flat grid the centre child (the medial triangle) shares the parent's centroid.
      const Vec3& pc = parent.centroids[f];
      const Vec3& cc = child.centroids[parent.children[f][kCentre]];
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(pc[c], cc[c], 1e-9);
      EXPECT_NEAR(child.areas[parent.children[f][kCentre]] * 4, parent.areas[f], 1e-9);
    }
  }
}

TEST(Lattice, AllFacesAreEquilateralAndCcwInsideTheSquare) {
  const int32_t m = 32;
  const Hierarchy h = build_lattice_hierarchy(m, 3);
  const Level& fine = h.levels.back();
  const double s = 2.0 / std::sqrt(3.0);
  for (const Triangle& t : fine.faces) {
    const Vec3 &a = fine.positions[t[0]], &b = fine.positions[t[1]], &c = fine.positions[t[2]];
    const double cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    EXPECT_GT(cross, 0);
    EXPECT_NEAR(std::hypot(b[0] - a[0], b[1] - a[1]), s, 1e-9);
    EXPECT_NEAR(std::hypot(c[0] - b[0], c[1] - b[1]), s, 1e-9);
    for (const Vec3* p : {&a, &b, &c}) {
      EXPECT_GE((*p)[0], -1e-9);
      EXPECT_LE((*p)[0], m + 1e-9);
      EXPECT_GE((*p)[1], -1e-9);
      EXPECT_LE((*p)[1], m + 1e-9);
    }
  }
}

TEST(Lattice, RotatedGridHoldsTheRotatedImage) {
  SampleImage img;
  img.width = img.height = 16;
  img.pixels.resize(256);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) img.pixels[y * 16 + x] = {float(x) / 15, float(y) / 15, 0.5f};
  const AnalysisGrids grids = build_analysis_grids(img, 2);
  const Level& fine = grids.hierarchy.levels.back();
  for (int32_t f = 0; f < fine.face_count(); ++f) {
    const Vec3& c = fine.centroids[f];
    const double u = std::clamp(c[0] - 0.5, 0.0, 15.0), v = std::clamp(16 - c[1] - 0.5, 0.0, 15.0);
    // Bilinear interpolation of a linear ramp is exact.
    EXPECT_NEAR(grids.finest_values[0][f][0], u / 15, 1e-5);
    EXPECT_NEAR(grids.finest_values[0][f][1], v / 15, 1e-5);
    // rotated(x, y) = original(m - 1 - y, x)
    EXPECT_NEAR(grids.finest_values[1][f][0], (15 - v) / 15, 1e-5);
    EXPECT_NEAR(grids.finest_values[1][f][1], u / 15, 1e-5);
  }
}

TEST(PrepareSample, CropsResamplesAndSaysSo) {
  std::vector<float> rgba(100 * 70 * 4, 0.25f);
  SampleOptions options;
  options.levels = 3;
  options.max_size = 64;
  const PreparedSample s = prepare_sample(rgba.data(), 70, 100, 4, options);
  EXPECT_EQ(s.image.width, 64);
  EXPECT_EQ(s.image.height, 64);
  ASSERT_EQ(s.notes.size(), 3u);  // alpha dropped, square crop, downscale
  for (const Rgb& p : s.image.pixels) EXPECT_NEAR(p[0], 0.25f, 1e-6);

  std::vector<float> grey(50 * 50, 0.5f);
  const PreparedSample g = prepare_sample(grey.data(), 50, 50, 1, options);
  EXPECT_EQ(g.image.width, 48);  // a multiple of 2^(3-1)
}

TEST(PrepareSample, RejectsBadInputWithAClearMessage) {
  std::vector<float> img(64 * 64 * 3, 0.5f);
  SampleOptions options;
  EXPECT_THROW(prepare_sample(img.data(), 0, 64, 3, options), InputError);
  EXPECT_THROW(prepare_sample(img.data(), 64, 64, 5, options), InputError);
  options.levels = 0;
  EXPECT_THROW(prepare_sample(img.data(), 64, 64, 3, options), InputError);
  options.levels = 7;
  try {
    prepare_sample(img.data(), 64, 64, 3, options);
    FAIL() << "a 64 px sample cannot carry 7 levels";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too small"), std::string::npos) << e.what();
  }
  options.levels = 4;
  img[7] = std::nanf("");
  EXPECT_THROW(prepare_sample(img.data(), 64, 64, 3, options), InputError);
}

TEST(LatticeCells, EveryFaceIsFoundInItsCellAndUnderItsCentroid) {
  std::vector<LatticeCells> cells;
  const Hierarchy h = build_lattice_hierarchy(40, 3, &cells);
  ASSERT_EQ(int(cells.size()), h.level_count());
  for (int k = 0; k < h.level_count(); ++k) {
    const Level& level = h.levels[k];
    const LatticeCells& c = cells[k];
    ASSERT_EQ(c.face_count(), level.face_count());
    const double row_height = c.edge() * std::sqrt(3.0) / 2;
    for (int32_t f = 0; f < level.face_count(); ++f) {
      // The cell's corners are the face's corners, in the face's order.
      const auto corners = c.of(f).corners();
      for (int v = 0; v < 3; ++v) {
        const Vec3& p = level.positions[level.faces[f][v]];
        EXPECT_NEAR(p[0], (double(corners[v][0]) + double(corners[v][1]) / 2) * c.edge(), 1e-9);
        EXPECT_NEAR(p[1], double(corners[v][1]) * row_height, 1e-9);
      }
      EXPECT_EQ(c.face_at(level.centroids[f][0], level.centroids[f][1]), f);
    }
    // Off the level, and not a number: no face.
    EXPECT_EQ(c.face_at(-5 * c.edge(), -5 * c.edge()), kNone);
    EXPECT_EQ(c.face_at(std::nan(""), 0), kNone);
    EXPECT_EQ(c.face_at(1e300, 0), kNone);
  }
}
