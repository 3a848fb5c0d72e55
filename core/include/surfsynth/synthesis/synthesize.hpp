#pragma once
// Coarse-to-fine synthesis (§5, Algorithm 1). Read this first, then level_sampler.hpp.
//
//   G_S(0) <- random values of G_A(0); one random-order pass of sampling
//   for k = 1 .. K-1:
//     G_S(k) <- L_S(k) + expand(G_S(k-1))          one inverse Laplacian step (eq. 9)
//     one random-order pass of sampling at level k    (each pick also writes L_S(k+1))
//   (the paper's procedure; search = Coherent runs coarse_passes passes on every level but the finest)
//   return G_S(K-1), one RGB value per face of the finest surface level
//
// Every pick is also a source: the analysis face and rotation it copies (source_coordinates.hpp).
// With search = Coherent a level starts from its parents' sources' children and a face chooses among
// continuations of its neighbours' copies (coherent_sampler.hpp); the result's corner coordinates let
// bake_sample render the sample's own pixels.
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "surfsynth/hierarchy/analysis_pyramid.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/base/progress.hpp"
#include "surfsynth/hierarchy/pyramid.hpp"
#include "surfsynth/synthesis/source_coordinates.hpp"
#include "surfsynth/synthesis/synthesis_options.hpp"

namespace surfsynth {

// SynthesisOptions, the modes and their names: synthesis_options.hpp.

struct LevelStats {
  int64_t faces = 0;
  int64_t candidates = 0;
  int64_t wildcard_queries = 0;
  double seconds = 0;
  double seconds_index = 0;
  int64_t coarse_evaluations = 0;
  int64_t fine_evaluations = 0;
  int64_t exact_evaluations = 0;
  int64_t recomputed_queries = 0;
  int64_t wildcard_patterns = 0;
  int64_t wildcard_exhaustive = 0;
  int64_t evaluations = 0;
  int64_t continued = 0;
  int64_t coherence_sets = 0;
};

// Every LevelStats field once, with what it counts: the binding's read-only attributes and docs.
struct LevelStatsField {
  const char* name;
  std::variant<int64_t LevelStats::*, double LevelStats::*> member;
  const char* doc;
};
inline const std::array<LevelStatsField, 14> kLevelStatsFields{{
    {"faces", &LevelStats::faces, "surface faces of the level"},
    {"candidates", &LevelStats::candidates, "eligible analysis faces, both grids"},
    {"wildcard_queries", &LevelStats::wildcard_queries, "faces whose neighbourhood left the surface"},
    {"seconds", &LevelStats::seconds, "sampling the level, index included"},
    {"seconds_index", &LevelStats::seconds_index, "the PCA index (fast) or the k-coherence sets (coherent)"},
    {"coarse_evaluations", &LevelStats::coarse_evaluations, "fast search: 8-coordinate bounds computed"},
    {"fine_evaluations", &LevelStats::fine_evaluations, "fast search: 32-coordinate bounds computed"},
    {"exact_evaluations", &LevelStats::exact_evaluations, "fast search: exact distances computed"},
    {"recomputed_queries", &LevelStats::recomputed_queries,
     "speculative visits evaluated again at their turn (speculative_windows.hpp)"},
    {"wildcard_patterns", &LevelStats::wildcard_patterns, "fast search: masked indexes built for wildcard queries"},
    {"wildcard_exhaustive", &LevelStats::wildcard_exhaustive,
     "fast search: wildcard queries no masked index served, scanned exhaustively"},
    {"evaluations", &LevelStats::evaluations, "coherent search: candidate distances computed"},
    {"continued", &LevelStats::continued, "coherent search: visits that kept a continuation (over all passes)"},
    {"coherence_sets", &LevelStats::coherence_sets, "coherent search: k-coherence sets found (on first use)"},
}};

struct SynthesisResult {
  FaceValues values;            // #F of the finest level
  std::vector<int32_t> source;    // #F: chosen candidate id (grid * F_A + face) at the finest level
  std::vector<int8_t> rotation;   // #F: the winning rotation (source_coordinates.hpp: Sources)
  CornerCoordinates source_corners;  // #F: each corner's position in the input sample (pixels)
  double coherence = 0;           // share of finest interior edges whose faces continue one copy
  std::vector<LevelStats> levels;
  double seconds_expand = 0;
  double seconds_sampling = 0;
};

// Synthesises on `surface` from `analysis` (same number of levels, same upsample mode).
// surface holds the pyramid operators of the surface hierarchy; kernels it lacks are built when
// needed and released after use.
// The level sampler is the one options.search names (level_sampler.hpp).
SynthesisResult synthesize(PyramidOperators& surface, const AnalysisPyramid& analysis,
                           const SynthesisOptions& options, Progress& progress);

// The same with a given level sampler (benchmarks drive their own).
class LevelSampler;
SynthesisResult synthesize(PyramidOperators& surface, const AnalysisPyramid& analysis,
                           const SynthesisOptions& options, LevelSampler& sampler, Progress& progress);

}  // namespace surfsynth
