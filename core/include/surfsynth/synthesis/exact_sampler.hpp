#pragma once
// The exact samplers of one level (§3.2, §5.1, Algorithm 2): every visit takes the penalised argmin
// over all eligible analysis candidates, scanned (exhaustive) or found by the exact filter-and-refine
// index (fast: the same picks). Also the identity sampler of the tests.
#include <cstdint>
#include <memory>
#include <vector>

#include "surfsynth/synthesis/count_penalty.hpp"
#include "surfsynth/synthesis/level_sampler.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"
#include "surfsynth/synthesis/sampler.hpp"
#include "surfsynth/synthesis/search.hpp"

namespace surfsynth {

// One level as the exact samplers see it: the candidates, the surface's neighbourhoods, the count
// penalty, the visiting order, and the commit of a pick. Also what the search benchmark drives.
class ExactLevel {
 public:
  // identity: visit in face order, every analysis face a candidate (tests).
  ExactLevel(LevelJob& job, bool identity);

  // Commits the pick of visit t: its value, its children's details, its source and its count; the
  // indexes that follow the penalty are updated. Returns true when every factor changed (cmin rose).
  bool commit(int32_t t, const Choice& choice);
  // Hands L_S(k+1) to the job and returns the level's statistics.
  LevelStats finish();

  LevelJob& job;
  const CandidateSet candidates;
  const Neighbourhoods neighbourhoods;
  CountPenalty penalty;
  std::vector<int32_t> order;
  std::vector<SearchIndex*> penalised_indexes;  // indexes whose bounds carry the penalty's factors
  LevelStats stats;

 private:
  FaceValues next_laplacian_;
};

std::unique_ptr<LevelSampler> make_exhaustive_sampler();
std::unique_ptr<LevelSampler> make_fast_sampler();
std::unique_ptr<LevelSampler> make_identity_sampler();

}  // namespace surfsynth
