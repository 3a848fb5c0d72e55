#pragma once
// The whole analysis side in one call (sample image -> valid m x m sample -> two triangular grids
// (0 and 90 degrees) -> Gaussian and Laplacian pyramids of each; §4.6, §4.1).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "surfsynth/image/image_grid.hpp"
#include "surfsynth/hierarchy/pyramid.hpp"

namespace surfsynth {

struct AnalysisOptions {
  SampleOptions sample;                        // levels and size limits
  UpsampleMode upsample = UpsampleMode::Paper;  // must match the synthesis side's mode
};

struct AnalysisPyramid {
  int32_t size = 0;                              // m
  UpsampleMode upsample = UpsampleMode::Paper;
  std::vector<std::string> notes;                // what was done to the image
  SampleFrame frame;                             // the m x m sample inside the input image
  std::shared_ptr<const PyramidOperators> operators;  // shared lattice hierarchy and its kernels
  std::array<Pyramid, 2> grids;                  // grid 0: the sample, grid 1: rotated by 90 degrees
  std::shared_ptr<const std::vector<LatticeCells>> cells;  // per level: each lattice face's cell

  const Hierarchy& hierarchy() const { return *operators->hierarchy; }
  const LatticeCells& lattice_cells(int k) const { return (*cells)[k]; }
};

// values: height x width x channels floats, row-major, top row first (see prepare_sample).
AnalysisPyramid build_analysis_pyramid(const float* values, int64_t height, int64_t width,
                                       int64_t channels, const AnalysisOptions& options);

}  // namespace surfsynth
