#pragma once
// Coherent sampling of one level (search="coherent"; Ashikhmin 2001, Tong et al. 2002, on surfaces as
// Ying et al. 2001): instead of scanning every analysis candidate, face i chooses among
//   - its own source (inherited from its parent's source, so a kept pick stays continuous),
//   - for each face n of its vertex ring 1, the candidate that continues n's copy (coherent_proposal),
//     and that candidate's k-coherence set (candidates like it, each with its relative rotation),
//   - a few random candidates, so that no patch is forced to go on.
// The penalised distance picks, with the count penalty only on candidates that start a new patch:
// continuing a copy is free (charging it would break every patch; docs/design.md §10.2). With copy
// frames and plane fields (continuation "framed", the default), candidates are scored through the maps
// the bake renders them by (plane_field.hpp), and only the best continuation's and the face's own
// k-coherence sets are proposed. The cost per face does not depend on the sample's size. Approximate by
// design: it is not the exact argmin.
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "surfsynth/synthesis/coherent/coherence_sets.hpp"
#include "surfsynth/synthesis/coherent/copy_frames.hpp"
#include "surfsynth/synthesis/count_penalty.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/synthesis/level_sampler.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"
#include "surfsynth/synthesis/coherent/plane_field.hpp"
#include "surfsynth/base/progress.hpp"
#include "surfsynth/base/random.hpp"
#include "surfsynth/synthesis/source_coordinates.hpp"

namespace surfsynth {

// What one level of coherent sampling reads (both sides of level k).
struct CoherentLevel {
  const Level* surface = nullptr;
  const Neighbourhoods* surface_neighbourhoods = nullptr;
  const Level* lattice = nullptr;
  const Neighbourhoods* lattice_neighbourhoods = nullptr;
  const EligibleFaces* eligible = nullptr;
  const CoherenceSets* sets = nullptr;
  std::array<const FaceValues*, 2> gaussian{};        // G_A(k) of each grid
  std::array<const FaceValues*, 2> laplacian_next{};  // L_A(k+1) of each grid; nullptr at the finest
                                                       // and when no inverse step follows (framed)
  const LatticeCells* cells = nullptr;                 // geometric continuation: the lattice level's faces
  double scale = 1;                                    // and sample-plane units per surface unit
  // Texel-aligned copies: per face of the level, the angle of the target's texel u axis in its tangent
  // frame (copy_frames.hpp), NaN where there is none; patch starts turn to an aligned orientation.
  // nullptr: copies at the angles the matching gives.
  const std::vector<float>* axis_angles = nullptr;
  // Framed matching (plane_field.hpp): G_A(k) of each grid read through copy frames. Continuations and
  // the best patch start are scored through the frames they would be rendered by, and a pick's value
  // is read at its frame. nullptr: every candidate is scored on the lattice.
  std::array<const PlaneField*, 2> fields{};
};


struct CoherentStats {
  int64_t evaluations = 0;    // candidate distances computed
  int64_t continued = 0;      // visits that kept a continuation (own source or a neighbour's)
  int64_t recomputed = 0;     // speculative visits evaluated again at their turn
};

// Visits `order` `passes` times with the coherent search's options (synthesis_options.hpp); gaussian (G_S(k)) and sources are updated pick by pick,
// laplacian_next (L_S(k+1); empty at the finest level and with framed matching) receives the picks'
// children. penalty counts
// candidates as eligible.candidate numbers them.
void sample_coherent(const CoherentLevel& level, const std::vector<int32_t>& order, const SynthesisOptions& options,
                     int passes,
                     FaceValues& gaussian, Sources& sources, FaceValues& laplacian_next, CountPenalty& penalty,
                     Random& random, Progress& progress, const ProgressStage& stage, CoherentStats& stats);

// The level sampler of search = Coherent; it reads `options`, which must outlive it.
std::unique_ptr<LevelSampler> make_coherent_sampler(const SynthesisOptions& options);

}  // namespace surfsynth
