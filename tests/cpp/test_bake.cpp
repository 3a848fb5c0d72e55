// The bake through source coordinates (bake.hpp): texels read the sample where their face's copy
// puts them, and a normal map turns with the copy into the target's tangent frame.
#include <gtest/gtest.h>

#include <cmath>

#include "surfsynth/bake.hpp"
#include "surfsynth/errors.hpp"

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

}  // namespace
