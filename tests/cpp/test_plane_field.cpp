// The plane field (G_A(k) read at any point of the sample plane, as copy frames render it) on the
// triangular lattice, where the answers are known: a face's own value at its centroid, the mean of
// its faces at a vertex, and any linear function of position reproduced exactly inside the lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "surfsynth/image/image_grid.hpp"
#include "surfsynth/synthesis/coherent/plane_field.hpp"

using namespace surfsynth;

namespace {

FaceValues random_values(const Level& level, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  FaceValues v(level.faces.size());
  for (Rgb& x : v) x = {u(rng), u(rng), u(rng)};
  return v;
}

// value = (x, y, 2x - 3y + 1): linear in position.
Rgb linear(double x, double y) { return {float(x), float(y), float(2 * x - 3 * y + 1)}; }

}  // namespace

TEST(PlaneField, AtEachCentroidItIsTheFaceValue) {
  std::vector<LatticeCells> cells;
  const Hierarchy h = build_lattice_hierarchy(24, 2, &cells);
  for (int k = 0; k < h.level_count(); ++k) {
    const Level& level = h.levels[k];
    const FaceValues values = random_values(level, 3);
    const PlaneField field(level, cells[k], values);
    for (int32_t f = 0; f < level.face_count(); ++f) {
      const Rgb got = field.at(level.centroids[f][0], level.centroids[f][1]);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], values[f][c], 1e-5) << "face " << f;
    }
  }
}

TEST(PlaneField, AtAVertexItIsTheMeanOfItsFaces) {
  std::vector<LatticeCells> cells;
  const Hierarchy h = build_lattice_hierarchy(24, 1, &cells);
  const Level& level = h.levels[0];
  const FaceValues values = random_values(level, 5);
  std::vector<Rgb> sum(level.positions.size(), Rgb{0, 0, 0});
  std::vector<int> count(level.positions.size(), 0);
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int32_t v : level.faces[f]) {
      for (int c = 0; c < 3; ++c) sum[v][c] += values[f][c];
      ++count[v];
    }
  const PlaneField field(level, cells[0], values);
  int interior = 0;
  for (size_t v = 0; v < level.positions.size(); ++v) {
    if (count[v] != 6) continue;
    ++interior;
    const Rgb got = field.at(level.positions[v][0], level.positions[v][1]);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], sum[v][c] / 6, 1e-5) << "vertex " << v;
  }
  EXPECT_GT(interior, 100);
}

TEST(PlaneField, ALinearFunctionIsReproducedInsideTheLattice) {
  // Interior vertices are the means of their six faces' centroids, so face values sampled from a
  // linear function make the field that function wherever all three corners of a face are interior.
  std::vector<LatticeCells> cells;
  const Hierarchy h = build_lattice_hierarchy(24, 1, &cells);
  const Level& level = h.levels[0];
  FaceValues values(level.faces.size());
  for (int32_t f = 0; f < level.face_count(); ++f) values[f] = linear(level.centroids[f][0], level.centroids[f][1]);
  const PlaneField field(level, cells[0], values);
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const Vec3& p : level.positions) x0 = std::min(x0, p[0]), y0 = std::min(y0, p[1]), x1 = std::max(x1, p[0]), y1 = std::max(y1, p[1]);
  const double margin = 0.25 * std::max(x1 - x0, y1 - y0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(x0 + margin, x1 - margin), uy(y0 + margin, y1 - margin);
  for (int n = 0; n < 2000; ++n) {
    const double x = ux(rng), y = uy(rng);
    const Rgb got = field.at(x, y), want = linear(x, y);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], 1e-4) << "at " << x << ", " << y;
  }
}

TEST(PlaneField, OffTheLatticeItReadsTheBorder) {
  std::vector<LatticeCells> cells;
  const Hierarchy h = build_lattice_hierarchy(16, 1, &cells);
  const Level& level = h.levels[0];
  const FaceValues values = random_values(level, 7);
  const PlaneField field(level, cells[0], values);
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const Vec3& c : level.centroids) x0 = std::min(x0, c[0]), y0 = std::min(y0, c[1]), x1 = std::max(x1, c[0]), y1 = std::max(y1, c[1]);
  const double ym = 0.5 * (y0 + y1), xm = 0.5 * (x0 + x1);
  const std::pair<std::array<double, 2>, std::array<double, 2>> cases[] = {
      {{x0 - 100, ym}, {x0, ym}}, {{x1 + 100, ym}, {x1, ym}}, {{xm, y0 - 100}, {xm, y0}}, {{xm, y1 + 100}, {xm, y1}}};
  for (const auto& [far, border] : cases) {
    const Rgb a = field.at(far[0], far[1]), b = field.at(border[0], border[1]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a[c], b[c]);
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(a[c]));
  }
  const Rgb nan = field.at(NAN, 0.5);
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(nan[c]));
}

TEST(PlaneField, FaceAtIsTheValueOfTheFaceUnderThePoint) {
  std::vector<LatticeCells> cells;
  const Hierarchy h = build_lattice_hierarchy(16, 1, &cells);
  const Level& level = h.levels[0];
  const FaceValues values = random_values(level, 9);
  const PlaneField field(level, cells[0], values);
  for (int32_t f = 0; f < level.face_count(); ++f) {
    // A point between the centroid and each corner, well inside the face.
    for (int32_t v : level.faces[f]) {
      const double x = 0.6 * level.centroids[f][0] + 0.4 * level.positions[v][0];
      const double y = 0.6 * level.centroids[f][1] + 0.4 * level.positions[v][1];
      const Rgb got = field.face_at(x, y);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(got[c], values[f][c]) << "face " << f;
    }
  }
}
