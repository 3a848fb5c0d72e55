#include "surfsynth/synthesis/search_comparison.hpp"

#include <algorithm>
#include <chrono>

#include "surfsynth/synthesis/exact_sampler.hpp"
#include "surfsynth/synthesis/level_sampler.hpp"

namespace surfsynth {

namespace {

class ComparingSampler final : public LevelSampler {
 public:
  explicit ComparingSampler(int64_t queries) : queries_(queries) {}

  LevelStats sample(LevelJob& job) override {
    if (!job.finest()) return fast_->sample(job);
    using Clock = std::chrono::steady_clock;
    ExactLevel level(job, false);
    SearchIndex index = build_search_index(level.candidates);
    level.penalised_indexes.push_back(&index);
    SearchStats search_stats;
    Query query;
    const int32_t visits = int32_t(std::min<int64_t>(queries_, int64_t(level.order.size())));
    for (int32_t t = 0; t < visits; ++t) {
      gather_query(level.neighbourhoods, level.order[t], job.gaussian, level.candidates.stride, query);
      const auto a = Clock::now();
      const Choice reference = best_candidate(level.candidates, query, level.penalty.factor());
      const auto b = Clock::now();
      const Choice fast = fast_best_candidate(level.candidates, index, query, level.penalty.factor(), search_stats);
      const auto c = Clock::now();
      comparison.queries += 1;
      comparison.wildcard_queries += !query.complete;
      comparison.identical += fast.candidate == reference.candidate && fast.rotation == reference.rotation;
      comparison.seconds_exhaustive += std::chrono::duration<double>(b - a).count();
      comparison.seconds_fast += std::chrono::duration<double>(c - b).count();
      level.commit(t, reference);
    }
    return level.finish();
  }

  SearchComparison comparison;

 private:
  int64_t queries_;
  std::unique_ptr<LevelSampler> fast_ = make_fast_sampler();
};

}  // namespace

SearchComparison compare_searches(PyramidOperators& surface, const AnalysisPyramid& analysis,
                                  const SynthesisOptions& options, int64_t queries, Progress& progress) {
  ComparingSampler sampler(queries);
  synthesize(surface, analysis, options, sampler, progress);
  return sampler.comparison;
}

}  // namespace surfsynth
