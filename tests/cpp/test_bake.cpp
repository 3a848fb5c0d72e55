// The bake through source coordinates (bake.hpp): texels read the sample where their face's copy
// puts them, and a normal map turns with the copy into the target's tangent frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "surfsynth/bake/bake.hpp"
#include "surfsynth/base/errors.hpp"

using namespace surfsynth;

namespace {

// The unit square in z = 0 (two faces, counter-clockwise from +z) as both the synthesized surface
// and the target, UV = (x, y).
struct Square {
  std::vector<Vec3> positions{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<Triangle> faces{{0, 1, 2}, {0, 2, 3}};
  std::vector<std::array<std::array<float, 2>, 3>> uvs;
  Square() {
    for (const Triangle& f : faces) {
      std::array<std::array<float, 2>, 3> uv;
      for (int c = 0; c < 3; ++c) uv[c] = {float(positions[f[c]][0]), float(positions[f[c]][1])};
      uvs.push_back(uv);
    }
  }
  // Corner coordinates of a copy: surface point (x, y) reads sample pixel map(x, y).
  template <class Map>
  CornerCoordinates copy(Map map) const {
    CornerCoordinates out;
    for (const Triangle& f : faces) {
      std::array<std::array<float, 2>, 3> c;
      for (int k = 0; k < 3; ++k) {
        const auto p = map(positions[f[k]][0], positions[f[k]][1]);
        c[k] = {float(p[0]), float(p[1])};
      }
      out.push_back(c);
    }
    return out;
  }
};

// A 40 x 40 sample whose every pixel holds the decoded normal n (x right, y up, z out).
std::vector<float> constant_normal(double x, double y, double z) {
  std::vector<float> v;
  for (int i = 0; i < 40 * 40; ++i) v.insert(v.end(), {float(x), float(y), float(z)});
  return v;
}

// The baked normal at the centre texel (every texel is the same for a constant normal).
std::array<double, 3> bake_centre(const Square& sq, const CornerCoordinates& coords, const std::vector<float>& sample,
                                  bool tangents) {
  CornerTangents t(2, {{{1, 0, 0, 1}, {1, 0, 0, 1}, {1, 0, 0, 1}}});
  CornerNormals n(2, {{{0, 0, 1}, {0, 0, 1}, {0, 0, 1}}});
  BakeTarget target{&sq.positions, &sq.faces, &sq.uvs, tangents ? &t : nullptr, tangents ? &n : nullptr};
  BakeOptions options;
  options.size = 16;
  options.margin = 0;
  options.normal_channel = 0;
  Progress progress;
  const BakeResult r = bake_sample(sq.positions, sq.faces, coords, ChannelImage{40, 40, 3, sample.data()}, target,
                                   options, progress);
  const size_t texel = (8 * 16 + 5) * 3;
  return {r.image[texel], r.image[texel + 1], r.image[texel + 2]};
}

const double kSin = std::sin(M_PI / 6), kCos = std::cos(M_PI / 6);

// A copy turned 90 degrees: image right runs along surface +y, image up along -x. A normal tilted
// towards image right tilts towards +y, which is the target's bitangent (N x T = z x x = y).
TEST(BakeNormals, TurnWithTheCopy) {
  const Square sq;
  const auto turned = sq.copy([](double x, double y) { return std::array<double, 2>{10 + 20 * y, 10 + 20 * x}; });
  for (bool tangents : {true, false}) {  // given tangents and the UV fallback agree on this square
    const auto n = bake_centre(sq, turned, constant_normal(kSin, 0, kCos), tangents);
    EXPECT_NEAR(n[0], 0, 1e-5);
    EXPECT_NEAR(n[1], kSin, 1e-5);
    EXPECT_NEAR(n[2], kCos, 1e-5);
    const auto m = bake_centre(sq, turned, constant_normal(0, kSin, kCos), tangents);  // towards image up: -x
    EXPECT_NEAR(m[0], -kSin, 1e-5);
    EXPECT_NEAR(m[1], 0, 1e-5);
  }
}

// An unturned copy keeps the normal as it is; a mirrored one (image up along +x, right along +y)
// mirrors it: the bump is the mirrored copy's bump.
TEST(BakeNormals, StraightAndMirroredCopies) {
  const Square sq;
  const auto straight = sq.copy([](double x, double y) { return std::array<double, 2>{10 + 20 * x, 30 - 20 * y}; });
  const auto n = bake_centre(sq, straight, constant_normal(kSin, 0, kCos), true);
  EXPECT_NEAR(n[0], kSin, 1e-5);
  EXPECT_NEAR(n[1], 0, 1e-5);
  const auto mirrored = sq.copy([](double x, double y) { return std::array<double, 2>{10 + 20 * y, 30 - 20 * x}; });
  const auto m = bake_centre(sq, mirrored, constant_normal(0, kSin, kCos), true);  // towards image up: +x
  EXPECT_NEAR(m[0], kSin, 1e-5);
  EXPECT_NEAR(m[1], 0, 1e-5);
  EXPECT_NEAR(m[2], kCos, 1e-5);
}

TEST(BakeNormals, ChannelsOutsideTheSampleAreAnError) {
  const Square sq;
  const auto coords = sq.copy([](double x, double y) { return std::array<double, 2>{10 + 20 * x, 10 + 20 * y}; });
  const std::vector<float> sample = constant_normal(0, 0, 1);
  BakeTarget target{&sq.positions, &sq.faces, &sq.uvs};
  BakeOptions options;
  options.size = 8;
  options.normal_channel = 1;  // channels 1..3 of a 3-channel sample
  Progress progress;
  EXPECT_THROW(bake_sample(sq.positions, sq.faces, coords, ChannelImage{40, 40, 3, sample.data()}, target, options,
                           progress),
               InputError);
}

// A 32 x 32 sample whose pixel (x, y) holds (x, y, x + 32 y): every texel tells where it was read.
constexpr int kSide = 32;
std::vector<float> coordinate_sample() {
  std::vector<float> v;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) v.insert(v.end(), {float(x), float(y), float(x + kSide * y)});
  return v;
}

// The unit square copied unturned from the sample's pixels (8..24, 8..24) at one pixel per texel of a
// 16 x 16 bake (UV v up, image y down).
std::array<double, 2> centre_copy(double x, double y) { return {8 + 16 * x, 8 + 16 * (1 - y)}; }

BakeResult bake_square(const Square& sq, const CornerCoordinates& coords, const std::vector<float>& sample,
                       double seam_band) {
  BakeTarget target{&sq.positions, &sq.faces, &sq.uvs};
  BakeOptions options;
  options.size = 16;
  options.margin = 0;
  options.seam_band = seam_band;
  Progress progress;
  return bake_sample(sq.positions, sq.faces, coords, ChannelImage{kSide, kSide, 3, sample.data()}, target, options,
                     progress);
}

float red_at(const BakeResult& r, int row, int col) { return r.image[(size_t(row) * 16 + col) * 3]; }

// One texel per sample pixel, the copy unturned: the bake is the sample's pixels, read whole (not
// resampled) and continuous across the square's diagonal.
TEST(BakeSample, AnAlignedCopyAtOneTexelPerPixelIsTheSample) {
  const Square sq;
  const std::vector<float> sample = coordinate_sample();
  const BakeResult r = bake_square(sq, sq.copy(centre_copy), sample, 0.5);
  ASSERT_EQ(r.channels, 3);
  EXPECT_EQ(r.texels_inside, 16 * 16);
  EXPECT_EQ(r.texels_blended, 0);  // the two faces continue one copy: no cut to blend
  for (int row = 0; row < 16; ++row)
    for (int col = 0; col < 16; ++col)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(r.image[(size_t(row) * 16 + col) * 3 + c], sample[(size_t(8 + row) * kSide + 8 + col) * 3 + c])
            << "texel " << row << "," << col;
}

// Two faces copying different places meet at a cut: texels near it blend both copies, the others read
// their own face's copy whole; without a band the cut is a jump.
TEST(BakeSample, ACutBetweenCopiesIsBlendedInANarrowBand) {
  const Square sq;
  CornerCoordinates coords = sq.copy(centre_copy);
  for (auto& corner : coords[1]) corner[0] -= 3.0f;  // face 1 (x < y) copies from 3 pixels further left
  const std::vector<float> sample = coordinate_sample();
  const BakeResult band = bake_square(sq, coords, sample, 0.25);
  const BakeResult hard = bake_square(sq, coords, sample, 0.0);
  EXPECT_GT(band.texels_blended, 0);
  EXPECT_LT(band.texels_blended, 16 * 16 / 2);
  EXPECT_EQ(hard.texels_blended, 0);
  EXPECT_EQ(red_at(band, 15, 14), 8 + 14.0f);      // x = 0.91, y = 0.03: face 0, unshifted
  EXPECT_EQ(red_at(band, 0, 1), 8 + 1.0f - 3.0f);  // x = 0.09, y = 0.97: face 1, shifted
  double worst_band = 0, worst_hard = 0;  // the largest step between neighbouring texels of a row
  for (int row = 0; row < 16; ++row)
    for (int col = 1; col < 16; ++col) {
      worst_band = std::max(worst_band, double(std::abs(red_at(band, row, col) - red_at(band, row, col - 1))));
      worst_hard = std::max(worst_hard, double(std::abs(red_at(hard, row, col) - red_at(hard, row, col - 1))));
    }
  EXPECT_EQ(worst_hard, 4.0);  // a row crossing the cut: one pixel along the copy plus the shift of 3
  EXPECT_LT(worst_band, worst_hard);
}

// The flat bake: every texel takes the colour of the face it lies on.
TEST(BakeFaces, EveryTexelTakesItsFaceColour) {
  const Square sq;
  const FaceValues colours{{1, 0, 0}, {0, 1, 0}};
  BakeOptions options;
  options.size = 16;
  options.margin = 0;
  Progress progress;
  const BakeResult r = bake(sq.positions, sq.faces, colours, sq.positions, sq.faces, sq.uvs, options, progress);
  EXPECT_EQ(r.texels_inside, 16 * 16);
  int off_diagonal = 0;
  for (int row = 0; row < 16; ++row)
    for (int col = 0; col < 16; ++col) {
      const double x = (col + 0.5) / 16, y = 1 - (row + 0.5) / 16;
      if (std::abs(x - y) < 0.07) continue;  // texels on the shared edge may take either face
      const float* t = &r.image[(size_t(row) * 16 + col) * 3];
      const FaceValues::value_type& want = colours[x > y ? 0 : 1];
      ASSERT_EQ(t[0], want[0]) << row << "," << col;
      ASSERT_EQ(t[1], want[1]) << row << "," << col;
      ++off_diagonal;
    }
  EXPECT_GT(off_diagonal, 200);
}

}  // namespace
