#include "surfsynth/synthesis/level_sampler.hpp"

#include <algorithm>

#include "surfsynth/synthesis/coherent/coherent_sampler.hpp"
#include "surfsynth/synthesis/exact_sampler.hpp"

namespace surfsynth {

std::unique_ptr<LevelSampler> make_level_sampler(const SynthesisOptions& options) {
  if (options.debug_identity) return make_identity_sampler();
  switch (options.search) {
    case SearchMode::Exhaustive: return make_exhaustive_sampler();
    case SearchMode::Coherent: return make_coherent_sampler(options);
    case SearchMode::Fast: break;
  }
  return make_fast_sampler();
}

CountPenalty level_penalty(const LevelJob& job, int32_t candidates) {
  const std::vector<int>& listed = job.options.penalty_levels;
  const bool on_this_level = listed.empty() || std::find(listed.begin(), listed.end(), job.k) != listed.end();
  const bool active = job.options.sampling == SamplingMode::Penalized && on_this_level && job.penalty_base > 1.0;
  return CountPenalty(candidates, job.penalty_base, active);
}

}  // namespace surfsynth
