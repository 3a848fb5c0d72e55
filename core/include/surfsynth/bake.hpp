#pragma once
// Baking the synthesized surface into an image on the original mesh's UV map (DESIGN.md "Output"):
// every texel whose centre lies in a UV triangle of the target takes the colour of the synthesized
// face closest to the 3-D point at that texel; `margin` more rings of texels beyond the UV islands are
// filled by dilation so that filtering and mip-mapping show no seams at island borders.
#include <array>
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy.hpp"
#include "surfsynth/progress.hpp"

namespace surfsynth {

struct BakeOptions {
  int32_t size = 1024;  // the image is size x size texels
  int32_t margin = 8;   // texels of dilation beyond the UV islands
  int threads = 0;      // 0 = all cores; results never depend on it
};

struct BakeResult {
  int32_t size = 0;
  std::vector<Rgb> image;       // size x size, row 0 at the top (v = 1), in the colours' encoding
  std::vector<uint8_t> filled;  // size x size: 1 where the texel centre is inside a UV triangle
  int64_t texels_inside = 0;
  int64_t texels_margin = 0;    // texels filled by the dilation
  double seconds_raster = 0, seconds_closest = 0, seconds_dilate = 0;
};

// source: the synthesized surface (positions, faces, one colour per face).
// target: the mesh carrying the UV map (positions, faces, uvs[f][corner] in [0, 1]^2).
// Throws InputError on mismatched sizes, non-finite values or an empty source.
BakeResult bake(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                const FaceColours& source_colours, const std::vector<Vec3>& target_positions,
                const std::vector<Triangle>& target_faces,
                const std::vector<std::array<std::array<float, 2>, 3>>& target_uvs, const BakeOptions& options,
                Progress& progress);

}  // namespace surfsynth
