#pragma once
// The sampling step of one level (Algorithm 1's inner loop), chosen once per synthesis:
//   exhaustive  every eligible analysis face scanned per visit: the paper's procedure, the reference
//   fast        the same picks through an exact filter-and-refine search (search.hpp)
//   coherent    continuations of the neighbours' copies and their k-coherence sets (approximate)
//   identity    tests only: the lattice synthesises itself, face j picks analysis face j
// A sampler reads G_S(k) after the inverse step and the sources of level k-1, and leaves the picks'
// values in G_S(k), their sources, and the children's details L_S(k+1) for the next inverse step.
// A sampler that starts each level from its inherited copies (framed coherent) sets G_S(k) itself:
// synthesize() then skips the surface's inverse step, whose values would be overwritten.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/analysis_pyramid.hpp"
#include "surfsynth/synthesis/count_penalty.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/base/progress.hpp"
#include "surfsynth/base/random.hpp"
#include "surfsynth/synthesis/source_coordinates.hpp"
#include "surfsynth/synthesis/synthesize.hpp"

namespace surfsynth {

// What sampling level k reads and writes.
struct LevelJob {
  const Hierarchy& surface;
  const Hierarchy& lattice;            // the analysis side's hierarchy
  const AnalysisPyramid& analysis;
  const SynthesisOptions& options;
  int k = 0;
  double penalty_base = 1;             // this level's base of the count penalty
  double copy_scale = 1;               // sample-plane units per surface unit (copy_frames.hpp)
  FaceValues& gaussian;               // G_S(k): in, the inverse step's values (zeros when the sampler
                                       // starts_levels_from_copies); out, the picks'
  Sources& sources;                    // in: level k-1's picks (at k = 0 the random start's); out: level k's
  FaceValues& laplacian_next;         // out: L_S(k+1), the picks' children's details (empty at the finest
                                       // and when no inverse step will read it)
  Random& random;
  Progress& progress;
  ProgressStage stage;                 // for progress: "sampling" at level k of K

  const Level& level() const { return surface.levels[k]; }
  const Level& lattice_level() const { return lattice.levels[k]; }
  const LatticeCells& lattice_cells() const { return analysis.lattice_cells(k); }
  bool finest() const { return k + 1 == surface.level_count(); }
};

class LevelSampler {
 public:
  virtual ~LevelSampler() = default;
  virtual LevelStats sample(LevelJob& job) = 0;
  // True when sample() sets every face's G_S(k), k > 0, from the copies level k-1 left: the sample's
  // own G_A(k) there (interpolated at each copy's centroid, plane_field.hpp), which is the inverse step
  // taken on the analysis lattice (G_A(k) = L_A(k) + project(G_A(k-1)) exactly).
  virtual bool starts_levels_from_copies() const { return false; }
};

// The sampler that options.search (or options.debug_identity) asks for.
std::unique_ptr<LevelSampler> make_level_sampler(const SynthesisOptions& options);

// The count penalty of a level over `candidates`: active for penalised sampling on the listed levels.
CountPenalty level_penalty(const LevelJob& job, int32_t candidates);

}  // namespace surfsynth
