#pragma once
// The benchmark of the exact fast search against the exhaustive scan, side by side on the very same
// states: a synthesis whose coarser levels use the fast sampler, then, at the finest level, both
// searches answer each of the first `queries` visits; the exhaustive pick is committed (so the counts
// that both see are the reference's) and the run ends there.
#include <cstdint>

#include "surfsynth/hierarchy/analysis_pyramid.hpp"
#include "surfsynth/base/progress.hpp"
#include "surfsynth/hierarchy/pyramid.hpp"
#include "surfsynth/synthesis/synthesize.hpp"

namespace surfsynth {

struct SearchComparison {
  int64_t queries = 0;
  int64_t identical = 0;         // queries where both picked the same candidate and rotation
  int64_t wildcard_queries = 0;  // queries touching the surface boundary
  double seconds_exhaustive = 0;
  double seconds_fast = 0;
};

// options.search is ignored (the fast sampler runs the coarser levels).
SearchComparison compare_searches(PyramidOperators& surface, const AnalysisPyramid& analysis,
                                  const SynthesisOptions& options, int64_t queries, Progress& progress);

}  // namespace surfsynth
