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
#include <cstdint>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/analysis_pyramid.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/base/progress.hpp"
#include "surfsynth/hierarchy/pyramid.hpp"
#include "surfsynth/synthesis/source_coordinates.hpp"

namespace surfsynth {

enum class SamplingMode {
  Penalized,  // the paper's count penalty, preserving first-order statistics
  Greedy,     // plain nearest neighbour (Wei & Levoy 2001), the comparison baseline
};
SamplingMode parse_sampling_mode(const std::string& name);
const char* to_string(SamplingMode mode);

enum class SearchMode {
  Fast,        // exact PCA filter-and-refine (search.hpp): the same picks, much faster
  Exhaustive,  // every candidate scanned: the reference
  Coherent,    // approximate: continuations of the neighbours' copies and their k-coherence sets
               // (coherent_sampler.hpp); cost per face independent of the sample's size
};
SearchMode parse_search_mode(const std::string& name);
const char* to_string(SearchMode mode);

struct SynthesisOptions {
  uint64_t seed = 0;                              // drives the initial values and the visiting orders
  SamplingMode sampling = SamplingMode::Penalized;
  double penalty_base = 1.12;                     // distance scaled by base^(c - cmin); the paper's 2
                                                  // restores the histogram more strictly but turns
                                                  // veins to pepper noise (docs/design.md "Decisions")
  std::vector<double> penalty_bases;              // per level, overriding penalty_base where given
  std::vector<int> penalty_levels;                // levels the penalty applies to; empty = every level
  int threads = 0;                                // 0 = all cores; results never depend on it
  SearchMode search = SearchMode::Coherent;        // the Python package's default too (surfsynth.limits)
  bool debug_identity = false;                    // tests only: visit in order, pick j = i on grid 0
  // search = Coherent only:
  int coherence_k = 4;                            // k-coherence set size
  int passes = 1;                                 // sampling passes at the finest level
  int coarse_passes = 3;                          // and at every coarser one: a patch settled there
                                                  // is inherited by every finer level (measured on the
                                                  // flat protocol, granite aligned: NN7r 14.7 at 1,
                                                  // 12.6 at 2, 12.1 at 3, 11.9 at 4; finest passes
                                                  // beyond 1 gave nothing)
  int random_candidates = 1;                      // random candidates per visit
  bool ring_proposals = true;                     // proposals from vertex ring 1, else edge neighbours
  // How a face continues its neighbour's copy (copy_frames.hpp): Lattice, the analysis face the lattice
  // walk reaches (its corners carry each surface triangle's shape into the texture); Unfolded, the
  // same picks with the neighbour's map extended along the surface for rendering; Framed, rendered as
  // Unfolded and matched through the same maps (plane_field.hpp): what is compared is what the bake
  // shows; Geometric, the extended map snapped to the lattice for matching too.
  enum class Continuation { Lattice, Unfolded, Framed, Geometric } continuation = Continuation::Framed;
  double coherence_bias = 1.0;                    // patch starts pay 1 + bias times their distance: a
                                                  // continuation is kept unless a start is twice as good
                                                  // (measured: coherence 0.69 -> 0.93, W1 9.3 -> 4.9 on granite)
  bool penalise_continuations = false;            // the count penalty on every candidate (the paper's
                                                  // place) instead of on patch starts only
  // Copy-frame continuations: the coarsest level starts from random patches of about this area (in
  // sample areas), each face continuing the copy of the seed it is reached from first, instead of
  // from one random pick per face. 0: one pick per face (the random start before patches). Measured
  // on the flat protocol (3 seeds, 5 samples): mean NN7r 7.6 -> 5.7, copy fraction 0.35 -> 0.50.
  double start_patch_area = 0.5;
  // Texel-aligned copies (Unfolded, Framed and Geometric continuations): per base face, the bake target's u
  // direction (texel_axes.hpp); patch starts turn so that it runs along a sample pixel axis, and the
  // bake copies whole pixels. Empty: copies at the angles the matching gives.
  std::vector<Vec3> base_texel_axes;
};

struct LevelStats {
  int64_t faces = 0;
  int64_t coarse_evaluations = 0; // 8-coordinate bounds computed by the fast search
  int64_t exact_evaluations = 0;  // exact distances computed by the fast search
  int64_t fine_evaluations = 0;   // 32-coordinate bounds computed
  double seconds_index = 0;       // PCA index build (fast) or k-coherence sets (coherent)
  int64_t evaluations = 0;        // coherent: candidate distances computed
  int64_t continued = 0;          // coherent: visits that kept a continuation (over all passes)
  int64_t coherence_sets = 0;     // coherent: k-coherence sets found (on first use)
  int64_t candidates = 0;       // eligible analysis faces, both grids
  int64_t wildcard_queries = 0; // faces whose neighbourhood left the surface
  int64_t recomputed_queries = 0; // fast path: speculative searches redone at commit (design.md, fast search)
  int64_t wildcard_patterns = 0;  // fast path: masked indexes built for wildcard queries
  int64_t wildcard_exhaustive = 0; // wildcard queries no masked index served: scanned exhaustively
  double seconds = 0;
};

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
