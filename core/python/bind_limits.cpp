// The core's limits and defaults as one Python module, _core.limits (read by surfsynth.limits).
#include "bindings.hpp"
#include "surfsynth/bake/bake.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/remesh/remesh.hpp"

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
  l.attr("DEFAULT_SCALE") = limits::kDefaultScale;
  l.attr("EXACT_MAX_SAMPLE_SIZE") = limits::kExactMaxSampleSize;
  l.attr("COHERENT_MAX_SAMPLE_SIZE") = limits::kCoherentMaxSampleSize;
  l.attr("COHERENT_FACE_BUDGET") = limits::kCoherentFaceBudget;
  // Defaults of the options structs, which own them (the synthesis options': their field table, bound
  // as SynthesisOptions.FIELDS and read by surfsynth.limits).
  l.attr("DEFAULT_FEATURE_ANGLE") = RemeshOptions{}.feature_angle;
  const BakeOptions bake;
  l.attr("DEFAULT_BAKE_SIZE") = bake.size;
  l.attr("DEFAULT_BAKE_MARGIN") = bake.margin;
  l.attr("DEFAULT_SEAM_BAND") = bake.seam_band;
}

}  // namespace surfsynth::python
