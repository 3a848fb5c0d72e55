#pragma once
// Baking the synthesized surface into an image on the original mesh's UV map (docs/design.md "Baking"):
// every texel whose centre lies in a UV triangle of the target goes to the closest point of the
// synthesized surface and takes its value there; `margin` more rings of texels beyond the UV islands
// are filled by dilation so that filtering and mip-mapping show no seams at island borders.
// Two ways to take the value:
//   bake:        the flat colour of the closest face (the paper's per-face result);
//   bake_sample: through that face's source coordinates into the input sample, read bilinearly at
//                full resolution, so the bake is as crisp as the sample wherever copies hold together.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/base/progress.hpp"
#include "surfsynth/synthesis/source_coordinates.hpp"

namespace surfsynth {

struct BakeOptions {
  int32_t size = 1024;  // the image is size x size texels
  int32_t margin = 8;   // texels of dilation beyond the UV islands
  int threads = 0;      // 0 = all cores; results never depend on it
  double seam_band = 0.5;  // bake_sample: where two faces' copies disagree along their edge, texels
                           // closer than this share of the face's height blend the two (0 = hard cut)
  // bake_sample: how the sample is read. Auto: whole pixels (nearest) where a texel covers 0.7-1.5
  // sample pixels and the copy keeps the pixel grid's directions, bilinear for the other copies at that
  // size, bicubic where the bake magnifies the sample.
  enum class Filter { Auto, Nearest, Bilinear, Bicubic } filter = Filter::Auto;
  // bake_sample: a face's copy through its three corners (affine: continuous inside a patch, with the
  // surface triangle's distortion) or the best-fitting similarity (undistorted, blended at every edge).
  enum class Map { Affine, Similarity } map = Map::Affine;
  // bake_sample: channels [normal_channel, normal_channel + 3) of the sample hold a tangent-space normal
  // map decoded to [-1, 1], x along the image's rows (right) and y up the image (the OpenGL convention).
  // Each read is turned from the sample's frame through its face's copy (the best-fitting rotation of
  // its source coordinates) into the target's tangent frame at the texel, before reads blend at cuts;
  // the baked channels are the normal in that frame (x tangent, y bitangent, z normal), as long as
  // it was read (filtered maps hold vectors shorter than one). -1: none.
  int32_t normal_channel = -1;
};

// Parses "auto", "nearest", "bilinear" or "bicubic"; throws InputError naming the argument otherwise.
BakeOptions::Filter parse_bake_filter(const std::string& name);

struct BakeResult {
  int32_t size = 0;
  int32_t channels = 0;
  std::vector<float> image;     // size x size x channels, row 0 at the top (v = 1), in the values' encoding
  std::vector<uint8_t> filled;  // size x size: 1 where the texel centre is inside a UV triangle
  int64_t texels_inside = 0;
  int64_t texels_margin = 0;    // texels filled by the dilation
  int64_t texels_blended = 0;   // bake_sample: texels in a seam band
  bool tangents_given = false;  // a normal map bake: the target's own tangents (else from the UVs)
  double seconds_raster = 0, seconds_closest = 0, seconds_dilate = 0;
};

// Per-corner tangent frames of the target for its UV map: tangent xyz and the bitangent's sign (the
// bitangent is sign * normal x tangent, as MikkTSpace and Blender's Normal Map node define it), and
// the shading normals.
using CornerTangents = std::vector<std::array<std::array<float, 4>, 3>>;
using CornerNormals = std::vector<std::array<std::array<float, 3>, 3>>;

// The mesh carrying the UV map: positions, faces, uvs[f][corner] in [0, 1]^2. For a normal map bake,
// optionally its corners' tangents and normals; without them the tangent of each face is its
// direction of increasing u (from the UV derivatives, sign from the UV winding) and the normals are
// the area-weighted vertex normals (smooth shading); either way the tangent is made orthogonal to the
// interpolated normal at every texel.
struct BakeTarget {
  const std::vector<Vec3>* positions = nullptr;
  const std::vector<Triangle>* faces = nullptr;
  const std::vector<std::array<std::array<float, 2>, 3>>* uvs = nullptr;
  const CornerTangents* tangents = nullptr;
  const CornerNormals* normals = nullptr;
};

// An image of any channel count, row-major, top row first.
struct ChannelImage {
  int32_t width = 0, height = 0, channels = 0;
  const float* values = nullptr;  // height x width x channels
};

// source: the synthesized surface (positions, faces, one colour per face).
// Throws InputError on mismatched sizes, non-finite values or an empty source.
BakeResult bake(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                const FaceValues& source_colours, const std::vector<Vec3>& target_positions,
                const std::vector<Triangle>& target_faces,
                const std::vector<std::array<std::array<float, 2>, 3>>& target_uvs, const BakeOptions& options,
                Progress& progress);

// source: the synthesized surface and its faces' corner coordinates in `sample` (pixels, x right,
// y down, origin at the top-left corner). The result has the sample's channels.
BakeResult bake_sample(const std::vector<Vec3>& source_positions, const std::vector<Triangle>& source_faces,
                       const CornerCoordinates& source_coordinates, const ChannelImage& sample,
                       const BakeTarget& target, const BakeOptions& options, Progress& progress);

}  // namespace surfsynth
