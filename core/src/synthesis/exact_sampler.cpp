#include "surfsynth/synthesis/exact_sampler.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <string>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/synthesis/speculative_windows.hpp"

namespace surfsynth {

ExactLevel::ExactLevel(LevelJob& job_, bool identity)
    : job(job_),
      candidates(gather_candidates(
          job.k, job.lattice_level(), {&job.analysis.grids[0].gaussian[job.k], &job.analysis.grids[1].gaussian[job.k]},
          {job.finest() ? nullptr : &job.analysis.grids[0].laplacian[job.k + 1],
           job.finest() ? nullptr : &job.analysis.grids[1].laplacian[job.k + 1]},
          identity)),
      neighbourhoods(build_neighbourhoods(job.level(), candidates.size)),
      penalty(level_penalty(job, candidates.count())),
      next_laplacian_(job.finest() ? 0 : job.surface.levels[job.k + 1].faces.size(), Rgb{0, 0, 0}) {
  if (candidates.count() == 0) throw InputError("the sample has no candidate faces at level " + std::to_string(job.k));
  const int32_t nf = job.level().face_count();
  if (job.k > 0) {  // every face is visited: no source is inherited
    job.sources.id.assign(nf, kNone);
    job.sources.rotation.assign(nf, 0);
  }
  if (identity) {
    order.resize(nf);
    for (int32_t i = 0; i < nf; ++i) order[i] = i;
  } else {
    order = job.random.permutation(nf);
  }
  stats.faces = nf;
  stats.candidates = candidates.count();
}

bool ExactLevel::commit(int32_t t, const Choice& choice) {
  const int32_t i = order[t];
  job.gaussian[i] = candidates.values[choice.candidate];
  if (!job.finest()) copy_children(job.level(), i, candidates, choice, next_laplacian_);
  job.sources.id[i] = candidates.ids[choice.candidate];
  job.sources.rotation[i] = static_cast<int8_t>(choice.rotation);
  const bool all_changed = penalty.picked(choice.candidate);
  for (SearchIndex* index : penalised_indexes)
    update_factors(*index, penalty.factor_lower(), all_changed ? -1 : choice.candidate);
  job.progress.report(job.stage, t + 1, int64_t(order.size()));
  return all_changed;
}

LevelStats ExactLevel::finish() {
  job.laplacian_next = std::move(next_laplacian_);
  return stats;
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Search indexes for the wildcard queries (faces near a boundary miss some neighbourhood entries;
// docs/design.md "Exact fast search"). An index that keeps only entries every query of a group has bounds the
// masked distances of the whole group: the bound leaves out more, the exact distance stays each query's own.
// Masks are chosen greedily among the patterns present, by how many faces they would serve.
struct PatternIndexes {
  std::vector<SearchIndex> indexes;
  std::vector<int8_t> of;  // face -> the index serving it, -1 when none (then: exhaustive scan)
};

PatternIndexes index_wildcard_patterns(const Neighbourhoods& n, const CandidateSet& candidates) {
  constexpr int32_t kMinFaces = 256;  // scanning that many queries exhaustively costs about one build
  constexpr size_t kMaxIndexes = 4;   // each index is about the size of the main one (~640 B a candidate)
  const int32_t nf = int32_t(n.faces.size() / n.size);
  std::vector<uint64_t> key(nf, 0);  // bit q: entry q of the neighbourhood is missing
  tbb::parallel_for(int32_t(0), nf, [&](int32_t f) {
    const int32_t* nb = n.of(f);
    for (int q = 0; q < n.size; ++q) key[f] |= uint64_t(nb[q] == kNone) << q;
  });
  std::map<uint64_t, int32_t> count;  // ordered: the choice below does not depend on hashing
  for (uint64_t k : key)
    if (k != 0) ++count[k];
  auto covers = [](uint64_t mask, uint64_t pattern) { return (pattern & ~mask) == 0; };
  std::vector<uint64_t> masks;
  std::map<uint64_t, bool> served;
  while (masks.size() < kMaxIndexes) {
    uint64_t best = 0;
    int32_t best_faces = 0;
    for (const auto& [mask, c] : count) {
      if (2 * __builtin_popcountll(mask) > n.size) continue;  // keeps at least half the entries
      int32_t faces = 0;
      for (const auto& [pattern, c2] : count)
        if (!served[pattern] && covers(mask, pattern)) faces += c2;
      if (faces > best_faces) best = mask, best_faces = faces;
    }
    if (best_faces < kMinFaces) break;
    masks.push_back(best);
    for (const auto& [pattern, c] : count)
      if (covers(best, pattern)) served[pattern] = true;
  }
  PatternIndexes patterns;
  patterns.of.assign(nf, -1);
  for (uint64_t mask : masks) {
    std::vector<uint8_t> present(candidates.stride, 0);
    for (int q = 0; q < n.size; ++q)
      for (int c = 0; c < 3; ++c) present[3 * q + c] = !((mask >> q) & 1);
    patterns.indexes.push_back(build_search_index(candidates, present));
  }
  // Each face goes to the serving mask that keeps the most entries (the tightest bounds).
  tbb::parallel_for(int32_t(0), nf, [&](int32_t f) {
    if (key[f] == 0) return;
    int missing = n.size + 1;
    for (size_t i = 0; i < masks.size(); ++i)
      if (covers(masks[i], key[f]) && __builtin_popcountll(masks[i]) < missing) {
        missing = __builtin_popcountll(masks[i]);
        patterns.of[f] = int8_t(i);
      }
  });
  return patterns;
}

// The fast path's sampling of one level from visit `begin` on, in speculate-and-validate windows
// (speculative_windows.hpp; notes 7.5, option B), exactly the one-by-one result: the queries of a
// window are searched in parallel on the state at its start, each keeping its best candidate(s); at
// its turn, a face whose neighbourhood no earlier face of the window changed takes the best of its list
// rescored with the current counts, which is exact because counts only grew (scores of the others are
// unchanged and every unlisted candidate was at least the list's last). Otherwise, or when all listed
// candidates grew past the last, the face is searched again.
template <class Commit>
void sample_in_windows(const Neighbourhoods& n, const CandidateSet& candidates, const SearchIndex& index,
                       const PatternIndexes& patterns, const std::vector<int32_t>& order, int32_t begin,
                       const FaceValues& gaussian, const std::vector<double>& factor, Commit&& commit,
                       LevelStats& stats, SearchStats& search_stats) {
  enum Kind : uint8_t { kComplete, kMasked, kExhaustive };  // how a visit's query is searched
  // One candidate per face suffices: a list fails only when its candidate was picked earlier in the
  // same window (measured on granite: lists of 2 loosen the pruning by 11% and save 8% of the searches
  // again, which are 2% of all).
  constexpr int kTop = 1;
  SpeculativeWindows windows(n, int32_t(order.size()));
  const int32_t window = windows.size();
  // The batches (queries sharing one pass over the index) only share work out, so they are sized to
  // give every thread a few.
  const int32_t batch_size = std::clamp<int32_t>(window / (2 * tbb::this_task_arena::max_concurrency()), 8, 32);
  std::vector<RankedList> lists(window);
  std::vector<Kind> kind(window);
  std::vector<Query> queries(window);
  std::vector<const Query*> pointers(window);
  for (int32_t u = 0; u < window; ++u) pointers[u] = &queries[u];
  tbb::enumerable_thread_specific<SearchStats> per_thread;
  Query query;
  const auto speculate = [&](int32_t first, int32_t end) {
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, end - first, 1), [&](const tbb::blocked_range<int32_t>& r) {
      for (int32_t u = r.begin(); u < r.end(); ++u) {
        gather_query(n, order[first + u], gaussian, candidates.stride, queries[u]);
        kind[u] = queries[u].complete ? kComplete
                  : patterns.of[order[first + u]] >= 0 ? kMasked
                                                       : kExhaustive;  // left for the commit
      }
    });
    const int32_t batches = (end - first + batch_size - 1) / batch_size;
    tbb::parallel_for(int32_t(0), batches, [&](int32_t b) {
      const int32_t from = b * batch_size, count = std::min(batch_size, end - first - from);
      SearchStats& s = per_thread.local();
      fast_top_candidates_batch(candidates, index, pointers.data() + from, count, factor, kTop, lists.data() + from, s);
      for (int32_t u = from; u < from + count; ++u)
        if (kind[u] == kMasked)
          lists[u] = fast_top_candidates(candidates, patterns.indexes[patterns.of[order[first + u]]], queries[u],
                                         factor, kTop, s);
    });
  };
  const auto take = [&](int32_t t, int32_t slot, int32_t, bool unchanged) {
    const int32_t i = order[t];
    const RankedList& list = lists[slot];
    const Kind k = kind[slot];
    bool valid = unchanged && k != kExhaustive && list.size > 0;
    stats.wildcard_queries += k != kComplete;
    stats.wildcard_exhaustive += k == kExhaustive;
    Choice choice;
    choice.score = std::numeric_limits<double>::infinity();
    if (valid) {
      for (int e = 0; e < list.size; ++e) {
        const Ranked& r = list.entries[e];
        const Choice now{double(r.distance) * factor[r.choice.candidate], r.choice.candidate, r.choice.rotation};
        if (now < choice) choice = now;
      }
      valid = list.size < kTop || !(list.entries[list.size - 1].choice < choice);
    }
    if (!valid) {
      stats.recomputed_queries += k != kExhaustive;
      gather_query(n, i, gaussian, candidates.stride, query);
      const SearchIndex& serving = patterns.of[i] >= 0 ? patterns.indexes[patterns.of[i]] : index;
      choice = fast_best_candidate(candidates, serving, query, factor, search_stats);
    }
    return commit(t, choice);
  };
  windows.run(order, begin, speculate, take);
  for (const SearchStats& s : per_thread) search_stats.add(s);
}

class ExhaustiveSampler final : public LevelSampler {
 public:
  LevelStats sample(LevelJob& job) override {
    ExactLevel level(job, false);
    Query query;
    for (int32_t t = 0; t < int32_t(level.order.size()); ++t) {
      gather_query(level.neighbourhoods, level.order[t], job.gaussian, level.candidates.stride, query);
      level.stats.wildcard_queries += !query.complete;
      level.commit(t, best_candidate(level.candidates, query, level.penalty.factor()));
    }
    return level.finish();
  }
};

class FastSampler final : public LevelSampler {
 public:
  LevelStats sample(LevelJob& job) override {
    ExactLevel level(job, false);
    const auto t_index = Clock::now();
    SearchIndex index = build_search_index(level.candidates);
    PatternIndexes patterns = index_wildcard_patterns(level.neighbourhoods, level.candidates);
    level.stats.seconds_index = since(t_index);
    level.stats.wildcard_patterns = int64_t(patterns.indexes.size());
    level.penalised_indexes.push_back(&index);
    for (SearchIndex& p : patterns.indexes) level.penalised_indexes.push_back(&p);
    SearchStats search_stats;
    sample_in_windows(level.neighbourhoods, level.candidates, index, patterns, level.order, 0, job.gaussian,
                      level.penalty.factor(), [&](int32_t t, const Choice& c) { return level.commit(t, c); },
                      level.stats, search_stats);
    level.stats.exact_evaluations = search_stats.exact_evaluations;
    level.stats.fine_evaluations = search_stats.fine_evaluations;
    level.stats.coarse_evaluations = search_stats.coarse_evaluations;
    return level.finish();
  }
};

class IdentitySampler final : public LevelSampler {
 public:
  LevelStats sample(LevelJob& job) override {
    ExactLevel level(job, true);
    for (int32_t t = 0; t < int32_t(level.order.size()); ++t) level.commit(t, Choice{0.0, level.order[t], 0});
    return level.finish();
  }
};

}  // namespace

std::unique_ptr<LevelSampler> make_exhaustive_sampler() { return std::make_unique<ExhaustiveSampler>(); }
std::unique_ptr<LevelSampler> make_fast_sampler() { return std::make_unique<FastSampler>(); }
std::unique_ptr<LevelSampler> make_identity_sampler() { return std::make_unique<IdentitySampler>(); }

}  // namespace surfsynth
