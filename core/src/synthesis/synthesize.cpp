#include "surfsynth/synthesis/synthesize.hpp"

#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <memory>

#include "surfsynth/synthesis/coherent/copy_frames.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/synthesis/level_sampler.hpp"
#include "surfsynth/base/random.hpp"

namespace surfsynth {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The per-level penalty bases, checked with the other options before any work.
std::vector<double> checked_bases(const SynthesisOptions& options, const Hierarchy& surface, const Hierarchy& lattice) {
  const int levels = surface.level_count();
  if (lattice.level_count() != levels)
    throw InputError("the surface has " + std::to_string(levels) + " levels, the sample " +
                     std::to_string(lattice.level_count()));
  std::vector<double> bases(levels, options.penalty_base);
  if (!options.penalty_bases.empty()) {
    if (int(options.penalty_bases.size()) != levels)
      throw InputError("penalty_base needs one value per level (" + std::to_string(levels) + "), got " +
                       std::to_string(options.penalty_bases.size()));
    bases = options.penalty_bases;
  }
  for (double b : bases)
    if (!(b >= 1.0) || !std::isfinite(b))
      throw InputError("penalty_base must be a finite number >= 1, got " + std::to_string(b));
  check_synthesis_options(options);  // every row of the field table
  if (options.debug_identity && surface.face_counts() != lattice.face_counts())
    throw InputError("debug_identity needs the analysis lattice as the surface");
  return bases;
}

// G_S(0) before its sampling: each face a random analysis face's value, over both grids (the
// identity synthesis: face i takes face i of grid 0).
void random_start(const AnalysisPyramid& analysis, const Hierarchy& surface, bool identity, Random& random,
                  FaceValues& gaussian, Sources& sources) {
  const int32_t analysis_f0 = analysis.hierarchy().levels[0].face_count();
  const size_t nf = surface.levels[0].faces.size();
  gaussian.resize(nf);
  sources.id.resize(nf);
  sources.rotation.assign(nf, 0);
  for (size_t i = 0; i < nf; ++i) {
    const uint64_t pick = identity ? i : random.below(2 * uint64_t(analysis_f0));
    gaussian[i] = analysis.grids[pick / analysis_f0].gaussian[0][pick % analysis_f0];
    sources.id[i] = int32_t(pick);
  }
}

}  // namespace

SynthesisResult synthesize(PyramidOperators& surface_ops, const AnalysisPyramid& analysis,
                           const SynthesisOptions& options, Progress& progress) {
  const std::unique_ptr<LevelSampler> sampler = make_level_sampler(options);
  return synthesize(surface_ops, analysis, options, *sampler, progress);
}

SynthesisResult synthesize(PyramidOperators& surface_ops, const AnalysisPyramid& analysis,
                           const SynthesisOptions& options, LevelSampler& sampler, Progress& progress) {
  const Hierarchy& surface = *surface_ops.hierarchy;
  const Hierarchy& lattice = analysis.hierarchy();
  const int levels = surface.level_count();
  const UpsampleMode mode = analysis.upsample;
  const std::vector<double> bases = checked_bases(options, surface, lattice);
  if (mode == UpsampleMode::Paper && !surface.has_parity())
    throw InputError("upsample='paper' needs a 2-colourable surface; use 'centre'");

  SynthesisResult result;
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    Random random(options.seed);
    FaceValues gaussian;    // G_S(k)
    Sources sources;         // what each face of level k copies
    FaceValues laplacian;   // L_S(k), written by the picks of level k-1
    random_start(analysis, surface, options.debug_identity, random, gaussian, sources);
    const double copy_scale = surfsynth::copy_scale(surface.levels.back(), lattice.levels.back());
    for (int k = 0; k < levels; ++k) {
      const auto t0 = Clock::now();
      if (k > 0 && sampler.starts_levels_from_copies()) {
        gaussian.assign(surface.levels[k].faces.size(), Rgb{0, 0, 0});  // the sampler reads its copies' values
      } else if (k > 0) {
        progress.report({"expand", k, levels}, 0, 1, true);
        gaussian = inverse_step(surface_ops, k, laplacian, gaussian, mode);  // streams the kernel when not held
        result.seconds_expand += since(t0);
      }
      const auto t1 = Clock::now();
      LevelJob job{surface, lattice, analysis, options, k, bases[k], copy_scale, gaussian, sources, laplacian,
                   random, progress, {"sampling", k, levels}};
      LevelStats stats = sampler.sample(job);
      result.seconds_sampling += since(t1);
      stats.seconds = since(t0);
      result.levels.push_back(stats);
    }
    result.values = std::move(gaussian);
    result.coherence = coherence(surface.levels.back(), lattice.levels.back(), sources);
    result.source_corners =
        sources.copy.empty()
            ? source_corners(lattice.levels.back(), analysis.size, analysis.frame, sources)
            : copy_corners(surface.levels.back(), lattice.levels.back(), analysis.size, analysis.frame, sources, copy_scale);
    result.source = std::move(sources.id);
    result.rotation = std::move(sources.rotation);
  });
  return result;
}

}  // namespace surfsynth
