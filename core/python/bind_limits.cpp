// The core's limits and defaults as one Python module, _core.limits (read by surfsynth.limits).
#include "bindings.hpp"
#include "surfsynth/bake/bake.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/remesh/remesh.hpp"
#include "surfsynth/synthesis/synthesize.hpp"

namespace surfsynth::python {

void bind_limits(py::module_& m) {
  py::module_ l = m.def_submodule("limits", "The core's limits and defaults (see surfsynth.limits).");
  l.attr("MAX_LEVELS") = limits::kMaxLevels;
  l.attr("DEFAULT_LEVELS") = limits::kDefaultLevels;
  l.attr("MIN_BASE_FACES") = limits::kMinBaseFaces;
  l.attr("MIN_SCALED_BASE_FACES") = limits::kMinScaledBaseFaces;
  l.attr("MAX_REMESH_FACES") = limits::kMaxRemeshFaces;
  l.attr("MAX_FINEST_FACES") = limits::kMaxFinestFaces;
  l.attr("MAX_SEED") = limits::kMaxSeed;
  l.attr("MAX_THREADS") = limits::kMaxThreads;
  l.attr("MAX_BAKE_SIZE") = limits::kMaxBakeSize;
  l.attr("MAX_BAKE_MARGIN") = limits::kMaxBakeMargin;
  l.attr("MAX_COHERENCE_K") = limits::kMaxCoherenceK;
  l.attr("MAX_PASSES") = limits::kMaxPasses;
  l.attr("MAX_RANDOM_CANDIDATES") = limits::kMaxRandomCandidates;
  l.attr("MAX_COHERENCE_BIAS") = limits::kMaxCoherenceBias;
  l.attr("MAX_START_PATCH_AREA") = limits::kMaxStartPatchArea;
  l.attr("DEFAULT_SCALE") = limits::kDefaultScale;
  l.attr("EXACT_MAX_SAMPLE_SIZE") = limits::kExactMaxSampleSize;
  l.attr("COHERENT_MAX_SAMPLE_SIZE") = limits::kCoherentMaxSampleSize;
  l.attr("COHERENT_FACE_BUDGET") = limits::kCoherentFaceBudget;
  // Defaults of the options structs, which own them.
  const SynthesisOptions synthesis;
  l.attr("DEFAULT_SEARCH") = to_string(synthesis.search);
  l.attr("DEFAULT_PENALTY_BASE") = synthesis.penalty_base;
  l.attr("DEFAULT_COHERENCE_K") = synthesis.coherence_k;
  l.attr("DEFAULT_PASSES") = synthesis.passes;
  l.attr("DEFAULT_COARSE_PASSES") = synthesis.coarse_passes;
  l.attr("DEFAULT_COHERENCE_BIAS") = synthesis.coherence_bias;
  l.attr("DEFAULT_START_PATCH_AREA") = synthesis.start_patch_area;
  l.attr("DEFAULT_RANDOM_CANDIDATES") = synthesis.random_candidates;
  l.attr("DEFAULT_FEATURE_ANGLE") = RemeshOptions{}.feature_angle;
  const BakeOptions bake;
  l.attr("DEFAULT_BAKE_SIZE") = bake.size;
  l.attr("DEFAULT_BAKE_MARGIN") = bake.margin;
  l.attr("DEFAULT_SEAM_BAND") = bake.seam_band;
}

}  // namespace surfsynth::python
