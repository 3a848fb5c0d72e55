#include "surfsynth/hierarchy/analysis_pyramid.hpp"

namespace surfsynth {

AnalysisPyramid build_analysis_pyramid(const float* values, int64_t height, int64_t width,
                                       int64_t channels, const AnalysisOptions& options) {
  PreparedSample sample = prepare_sample(values, height, width, channels, options.sample);
  AnalysisGrids grids = build_analysis_grids(sample.image, options.sample.levels);
  AnalysisPyramid out;
  out.size = sample.image.width;
  out.upsample = options.upsample;
  out.notes = std::move(sample.notes);
  out.frame = sample.frame;
  out.operators =
      std::make_shared<PyramidOperators>(std::make_shared<const Hierarchy>(std::move(grids.hierarchy)));
  out.cells = std::make_shared<const std::vector<LatticeCells>>(std::move(grids.cells));
  for (int g = 0; g < 2; ++g) out.grids[g] = build_pyramid(*out.operators, grids.finest_values[g], options.upsample);
  return out;
}

}  // namespace surfsynth
