#pragma once
// A sample image as a valid m x m sample (m = r * 2^(K-1)) resampled bilinearly onto two
// triangular-grid hierarchies, at 0 and at 90 degrees (the analysis side, §4.6).
#include <array>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/image/lattice_cells.hpp"
#include "surfsynth/base/limits.hpp"

namespace surfsynth {

// A colour image, row-major, top row first, 3 channels (values as stored: sRGB-encoded, usually [0, 1]).
struct SampleImage {
  int32_t width = 0;
  int32_t height = 0;
  std::vector<Rgb> pixels;  // height * width

  const Rgb& at(int32_t x, int32_t y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

struct SampleOptions {
  int levels = limits::kDefaultLevels;  // K, pyramid levels (m must be a multiple of 2^(K-1))
  int max_size = limits::kCoherentMaxSampleSize;  // larger samples are downscaled (area filter) to this
                                                  // side; 0 keeps any size
};

// Where the prepared m x m sample lies in the image the user gave: a point (x, y) of the prepared
// sample (pixels, x right, y down, origin at the top-left corner) is (x * scale + offset_x,
// y * scale + offset_y) in the input. It undoes the crops and the downscale of prepare_sample.
struct SampleFrame {
  double scale = 1.0;
  double offset_x = 0.0, offset_y = 0.0;
  int32_t input_width = 0, input_height = 0;
};

struct PreparedSample {
  SampleImage image;               // m x m
  std::vector<std::string> notes;  // what was done: channels dropped or expanded, crop, resample
  SampleFrame frame;               // the prepared sample inside the input image
};

// Turns raw pixels (height x width x channels floats, channels 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA)
// into a square m x m RGB sample: alpha dropped, grey expanded, centre-cropped to a square, downscaled
// to at most max_size, cropped to a multiple of 2^(levels-1). Throws InputError on empty or non-finite
// input, unsupported channel counts, or a sample too small for the requested levels.
PreparedSample prepare_sample(const float* values, int64_t height, int64_t width, int64_t channels,
                              const SampleOptions& options);

// The side m that prepare_sample makes of a height x width image (no validation).
int32_t prepared_sample_size(int64_t height, int64_t width, const SampleOptions& options);

// The smallest multiple r of 2^(levels-1) rows for which every level of both grids has candidates
// (faces whose neighbourhood touches no boundary); prepare_sample refuses smaller samples.
int32_t minimum_sample_size(int levels);

// The two triangular grids over an m x m sample. They share one lattice hierarchy of `levels` levels
// whose finest level has m rows of equilateral triangles (row height 1 px); grid g holds the bilinear
// values of the sample rotated by 90 * g degrees at the finest level.
struct AnalysisGrids {
  Hierarchy hierarchy;
  std::vector<LatticeCells> cells;          // per level: each face's lattice cell
  std::array<FaceValues, 2> finest_values;  // each #F of the finest level
};

// Builds the lattice hierarchy: level 0 = every coarse lattice triangle wholly inside [0, m]^2 (its
// children form the finer levels, never clipped again), faces ccw in the plane z = 0 with pixel (x, y)
// at the point (x, m - y) so that matches are not mirrored. Colours: level 0 up = white, down = black.
// `cells`, when given, receives every level's lattice cells.
Hierarchy build_lattice_hierarchy(int32_t m, int levels, std::vector<LatticeCells>* cells = nullptr);

// Both analysis grids of a square sample: the image itself, then the image rotated by 90 degrees.
AnalysisGrids build_analysis_grids(const SampleImage& square, int levels);

}  // namespace surfsynth
