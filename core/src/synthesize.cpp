#include "surfsynth/synthesize.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "surfsynth/coherent_sampler.hpp"
#include "surfsynth/count_penalty.hpp"
#include "surfsynth/errors.hpp"
#include "surfsynth/neighbourhood.hpp"
#include "surfsynth/random.hpp"
#include "surfsynth/sampler.hpp"
#include "surfsynth/search.hpp"

namespace surfsynth {

SamplingMode parse_sampling_mode(const std::string& name) {
  if (name == "penalized" || name == "penalised") return SamplingMode::Penalized;
  if (name == "greedy") return SamplingMode::Greedy;
  throw InputError("sampling must be 'penalized' or 'greedy', got '" + name + "'");
}

const char* to_string(SamplingMode mode) { return mode == SamplingMode::Penalized ? "penalized" : "greedy"; }

SearchMode parse_search_mode(const std::string& name) {
  if (name == "fast") return SearchMode::Fast;
  if (name == "exhaustive") return SearchMode::Exhaustive;
  if (name == "coherent") return SearchMode::Coherent;
  throw InputError("search must be 'fast', 'exhaustive' or 'coherent', got '" + name + "'");
}

const char* to_string(SearchMode mode) {
  return mode == SearchMode::Fast ? "fast" : mode == SearchMode::Exhaustive ? "exhaustive" : "coherent";
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }



// Search indexes for the wildcard queries (faces near a boundary miss some neighbourhood entries;
// notes 7.3.6). An index that keeps only entries every query of a group has bounds the masked distances
// of the whole group: the bound leaves out more, the exact distance stays each query's own. Masks are
// chosen greedily among the patterns present, by how many faces they would serve.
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

// The fast path's sampling of one level from visit `begin` on, in speculate-and-validate windows (notes
// 7.5, option B), exactly the one-by-one result: the queries of a window are searched in parallel on the
// state at its start, each keeping its best candidate(s); then, in visiting order, a face whose
// neighbourhood no earlier face of the window changed takes the best of its list rescored with the
// current counts, which is exact because counts only grew (scores of the others are unchanged and
// every unlisted candidate was at least the list's last). Otherwise, or when all listed candidates grew
// past the last, the face is searched again. A rise of cmin rescales every score, so it ends the window.
template <class Commit>
void sample_in_windows(const Neighbourhoods& n, const CandidateSet& candidates, const SearchIndex& index,
                       const PatternIndexes& patterns, const std::vector<int32_t>& order, int32_t begin,
                       const FaceColours& gaussian, const std::vector<double>& factor, Commit&& commit,
                       LevelStats& stats, SearchStats& search_stats) {
  enum Kind : uint8_t { kComplete, kMasked, kExhaustive };  // how a visit's query is searched
  // One candidate per face suffices: a list fails only when its candidate was picked earlier in the
  // same window (measured on granite: lists of 2 loosen the pruning by 11% and save 8% of the searches
  // again, which are 2% of all).
  constexpr int kTop = 1;
  const int32_t nf = int32_t(order.size());
  // Queries conflict with about 36 W / 2F of the window: about 2% at this size. The window fixes the
  // results, so it must not depend on the thread count; the batches (queries sharing one pass over the
  // index) only share work out, so they are sized to give every thread a few.
  const int32_t window = std::clamp<int32_t>(nf / 1024 / 32 * 32, 32, 1024);
  const int32_t batch_size = std::clamp<int32_t>(window / (2 * tbb::this_task_arena::max_concurrency()), 8, 32);
  std::vector<RankedList> lists(window);
  std::vector<Kind> kind(window);
  std::vector<int32_t> changed_in(nf, -1);  // face -> window that committed it
  std::vector<Query> queries(window);
  std::vector<const Query*> pointers(window);
  for (int32_t u = 0; u < window; ++u) pointers[u] = &queries[u];
  tbb::enumerable_thread_specific<SearchStats> per_thread;
  Query query;
  int32_t t = begin;
  for (int32_t w = 0; t < nf; ++w) {
    const int32_t end = std::min(nf, t + window);
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, end - t, 1), [&](const tbb::blocked_range<int32_t>& r) {
      for (int32_t u = r.begin(); u < r.end(); ++u) {
        gather_query(n, order[t + u], gaussian, candidates.stride, queries[u]);
        kind[u] = queries[u].complete ? kComplete
                  : patterns.of[order[t + u]] >= 0 ? kMasked
                                                   : kExhaustive;  // left for the commit
      }
    });
    const int32_t batches = (end - t + batch_size - 1) / batch_size;
    tbb::parallel_for(int32_t(0), batches, [&](int32_t b) {
      const int32_t from = b * batch_size, count = std::min(batch_size, end - t - from);
      SearchStats& s = per_thread.local();
      fast_top_candidates_batch(candidates, index, pointers.data() + from, count, factor, kTop, lists.data() + from, s);
      for (int32_t u = from; u < from + count; ++u)
        if (kind[u] == kMasked)
          lists[u] = fast_top_candidates(candidates, patterns.indexes[patterns.of[order[t + u]]], queries[u], factor,
                                         kTop, s);
    });
    const int32_t start = t;
    for (; t < end; ++t) {
      const int32_t i = order[t];
      const RankedList& list = lists[t - start];
      const Kind k = kind[t - start];
      bool valid = k != kExhaustive && list.size > 0;
      stats.wildcard_queries += k != kComplete;
      stats.wildcard_exhaustive += k == kExhaustive;
      const int32_t* nb = n.of(i);
      for (int q = 0; valid && q < n.size; ++q) valid = nb[q] == kNone || changed_in[nb[q]] != w;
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
      changed_in[i] = w;
      if (commit(t, choice)) {
        ++t;
        break;
      }
    }
  }
  for (const SearchStats& s : per_thread) search_stats.add(s);
}


// The count penalty of level k with base `base`: active for penalised sampling on the listed levels.
CountPenalty level_penalty(const SynthesisOptions& options, int k, double base, int32_t candidates) {
  const bool listed = options.penalty_levels.empty() ||
                      std::find(options.penalty_levels.begin(), options.penalty_levels.end(), k) !=
                          options.penalty_levels.end();
  return CountPenalty(candidates, base, options.sampling == SamplingMode::Penalized && listed && base > 1.0);
}

// One level of search = Coherent: sources inherited from the parents' (k > 0), the analysis side's
// neighbourhoods, eligible candidates and k-coherence sets, then the coherent passes.
LevelStats sample_level_coherently(const Hierarchy& surface, const Hierarchy& lattice, const AnalysisPyramid& analysis,
                                   int k, const SynthesisOptions& options, double base, double scale, FaceColours& gaussian,
                                   Sources& sources, FaceColours& laplacian, Random& random, Progress& progress,
                                   const std::string& stage) {
  const Level& level = surface.levels[k];
  const Level& grid_level = lattice.levels[k];
  const bool finest = k + 1 == surface.level_count();
  if (k > 0) {
    const ChildFrames surface_frames = child_frames(surface.levels[k - 1], level);
    const ChildFrames lattice_frames = child_frames(lattice.levels[k - 1], grid_level);
    using C = SynthesisOptions::Continuation;
    sources = options.continuation == C::Geometric ? inherit_copies(surface_frames, lattice_frames, sources, scale)
              : options.continuation == C::Unfolded ? inherit_unfolded(surface_frames, lattice_frames, sources, scale)
                                                     : inherit_sources(surface_frames, lattice_frames, sources);
  } else if (options.continuation != SynthesisOptions::Continuation::Lattice) {
    sources.copy.resize(sources.id.size());
    for (int32_t i = 0; i < sources.size(); ++i)
      sources.copy[i] = fresh_copy(level, i, face_frame(level, i), grid_level, sources.id[i] % grid_level.face_count(),
                                   sources.rotation[i]);
  }
  std::optional<LatticeLocator> locator;  // only the geometric continuation snaps to the lattice
  if (options.continuation == SynthesisOptions::Continuation::Geometric) locator.emplace(grid_level);
  auto t_index = Clock::now();
  const int size = neighbourhood_size(k);
  const Neighbourhoods lattice_n = build_neighbourhoods(grid_level, size);
  const EligibleFaces eligible = eligible_candidates(grid_level, lattice_n);
  if (eligible.count() == 0) throw InputError("the sample has no candidate faces at level " + std::to_string(k));
  const std::array<const FaceColours*, 2> values{&analysis.grids[0].gaussian[k], &analysis.grids[1].gaussian[k]};
  CoherenceSetOptions set_options;
  set_options.k = options.coherence_k;
  const CoherenceSets sets(lattice_n, eligible, values, set_options);
  LevelStats stats;
  stats.seconds_index = since(t_index);
  stats.faces = level.face_count();
  stats.candidates = eligible.count();
  const Neighbourhoods surface_n = build_neighbourhoods(level, size);
  CoherentLevel input;
  input.surface = &level;
  input.surface_neighbourhoods = &surface_n;
  input.lattice = &grid_level;
  input.lattice_neighbourhoods = &lattice_n;
  input.eligible = &eligible;
  input.sets = &sets;
  input.gaussian = values;
  input.locator = locator ? &*locator : nullptr;
  input.scale = scale;
  if (!finest) input.laplacian_next = {&analysis.grids[0].laplacian[k + 1], &analysis.grids[1].laplacian[k + 1]};
  CountPenalty penalty = level_penalty(options, k, base, eligible.count());
  CoherentOptions coherent;
  coherent.passes = options.passes;
  coherent.random_candidates = options.random_candidates;
  coherent.penalise_continuations = options.penalise_continuations;
  coherent.coherence_bias = options.coherence_bias;
  coherent.ring_proposals = options.ring_proposals;
  coherent.geometric = options.continuation == SynthesisOptions::Continuation::Geometric;
  const std::vector<int32_t> order = random.permutation(level.face_count());
  FaceColours next(finest ? 0 : surface.levels[k + 1].faces.size(), Rgb{0, 0, 0});
  CoherentStats counters;
  sample_coherent(input, order, coherent, gaussian, sources, next, penalty, random, progress, stage, counters);
  laplacian = std::move(next);
  stats.evaluations = counters.evaluations;
  stats.continued = counters.continued;
  stats.recomputed_queries = counters.recomputed;
  stats.coherence_sets = sets.found();
  return stats;
}

}  // namespace

SynthesisResult synthesize(PyramidOperators& surface_ops, const AnalysisPyramid& analysis,
                           const SynthesisOptions& options, Progress& progress) {
  const Hierarchy& surface = *surface_ops.hierarchy;
  const Hierarchy& lattice = analysis.hierarchy();
  const int levels = surface.level_count();
  const UpsampleMode mode = analysis.upsample;
  if (lattice.level_count() != levels)
    throw InputError("the surface has " + std::to_string(levels) + " levels, the sample " +
                     std::to_string(lattice.level_count()));
  if (mode == UpsampleMode::Paper && !surface.coloured())
    throw InputError("upsample='paper' needs a 2-colourable surface; use 'centre'");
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
  if (options.coherence_k < 1 || options.coherence_k > 64)
    throw InputError("coherence_k must be 1..64, got " + std::to_string(options.coherence_k));
  if (!(options.coherence_bias >= 0.0 && options.coherence_bias <= 100.0))
    throw InputError("coherence_bias must be between 0 and 100, got " + std::to_string(options.coherence_bias));
  if (options.passes < 1 || options.passes > 16) throw InputError("passes must be 1..16, got " + std::to_string(options.passes));
  if (options.random_candidates < 0 || options.random_candidates > 64)
    throw InputError("random_candidates must be 0..64, got " + std::to_string(options.random_candidates));
  if (options.debug_identity && surface.face_counts() != lattice.face_counts())
    throw InputError("debug_identity needs the analysis lattice as the surface");

  SynthesisResult result;
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    Random random(options.seed);
    const int32_t analysis_f0 = lattice.levels[0].face_count();
    FaceColours gaussian(surface.levels[0].faces.size());
    Sources sources;  // what each face of the current level copies
    sources.id.resize(gaussian.size());
    sources.rotation.assign(gaussian.size(), 0);
    for (size_t i = 0; i < gaussian.size(); ++i) {
      const uint64_t pick = options.debug_identity ? 0 : random.below(2 * uint64_t(analysis_f0));
      gaussian[i] = analysis.grids[pick / analysis_f0].gaussian[0][pick % analysis_f0];
      sources.id[i] = int32_t(pick);
    }
    if (options.debug_identity) {
      gaussian = analysis.grids[0].gaussian[0];
      for (size_t i = 0; i < gaussian.size(); ++i) sources.id[i] = int32_t(i);
    }
    FaceColours laplacian;  // L_S(k), written by the picks of level k-1
    const double copy_scale = surfsynth::copy_scale(surface.levels.back(), lattice.levels.back());

    for (int k = 0; k < levels; ++k) {
      const Level& level = surface.levels[k];
      const int32_t nf = level.face_count();
      const std::string tag = "level " + std::to_string(k) + "/" + std::to_string(levels - 1);
      auto t0 = Clock::now();
      if (k > 0) {
        progress.report(tag + ": project", 0, 1, true);
        gaussian = inverse_step(surface_ops, k, laplacian, gaussian, mode);  // streams the kernel when not held
        result.seconds_project += since(t0);
      }
      auto t1 = Clock::now();
      const bool finest = k + 1 == levels;
      if (options.search == SearchMode::Coherent && !options.debug_identity) {
        LevelStats stats = sample_level_coherently(surface, lattice, analysis, k, options, bases[k], copy_scale, gaussian, sources,
                                                   laplacian, random, progress, tag + ": sampling");
        result.seconds_sampling += since(t1);
        stats.seconds = since(t0);
        result.levels.push_back(stats);
        continue;
      }
      if (k > 0) {
        sources.id.assign(nf, kNone);
        sources.rotation.assign(nf, 0);
      }
      const CandidateSet candidates = gather_candidates(
          k, lattice.levels[k], {&analysis.grids[0].gaussian[k], &analysis.grids[1].gaussian[k]},
          {finest ? nullptr : &analysis.grids[0].laplacian[k + 1], finest ? nullptr : &analysis.grids[1].laplacian[k + 1]},
          options.debug_identity);
      if (candidates.count() == 0) throw InputError("the sample has no candidate faces at level " + std::to_string(k));
      const Neighbourhoods n = build_neighbourhoods(level, candidates.size);
      const bool fast = options.search == SearchMode::Fast && !options.debug_identity;
      const int64_t compared = finest ? std::min<int64_t>(options.compare_queries, nf) : 0;
      auto t_index = Clock::now();
      SearchIndex index = fast || compared > 0 ? build_search_index(candidates) : SearchIndex{};
      PatternIndexes patterns = fast ? index_wildcard_patterns(n, candidates) : PatternIndexes{};
      SearchStats search_stats;
      const double seconds_index = since(t_index);
      CountPenalty penalty = level_penalty(options, k, bases[k], candidates.count());
      std::vector<int32_t> order;
      if (options.debug_identity) {
        order.resize(nf);
        for (int32_t i = 0; i < nf; ++i) order[i] = i;
      } else {
        order = random.permutation(nf);
      }
      FaceColours next_laplacian(finest ? 0 : surface.levels[k + 1].faces.size(), Rgb{0, 0, 0});
      LevelStats stats;
      stats.faces = nf;
      stats.candidates = candidates.count();
      stats.wildcard_patterns = int64_t(patterns.indexes.size());
      const std::string stage = tag + ": sampling";
      // Commits face order[t]'s choice: its value, its children's details, the count of the pick.
      auto commit = [&](int32_t t, const Choice& choice) {
        const int32_t i = order[t];
        gaussian[i] = candidates.values[choice.candidate];
        if (!finest) copy_children(level, i, candidates, choice, next_laplacian);
        sources.id[i] = candidates.ids[choice.candidate];
        sources.rotation[i] = static_cast<int8_t>(choice.rotation);
        const bool all_changed = penalty.picked(choice.candidate);
        if (!index.factor.empty()) update_factors(index, penalty.factor_lower(), all_changed ? -1 : choice.candidate);
        for (SearchIndex& p : patterns.indexes)
          update_factors(p, penalty.factor_lower(), all_changed ? -1 : choice.candidate);
        progress.report(stage, t + 1, nf);
        return all_changed;
      };
      Query query;
      // Visits one face at a time: the reference paths, and the benchmark's side-by-side comparison.
      const int32_t one_by_one = fast || (compared > 0 && options.stop_after_compare) ? int32_t(compared) : nf;
      for (int32_t t = 0; t < one_by_one; ++t) {
        const int32_t i = order[t];
        gather_query(n, i, gaussian, candidates.stride, query);
        stats.wildcard_queries += !query.complete;
        Choice choice;
        if (options.debug_identity) {
          choice = Choice{0.0, i, 0};
        } else if (t < compared) {
          // Benchmark: both searches on the very same state; the exhaustive pick is committed.
          const auto a = Clock::now();
          choice = best_candidate(candidates, query, penalty.factor());
          const auto b = Clock::now();
          const Choice other = fast_best_candidate(candidates, index, query, penalty.factor(), search_stats);
          const auto c = Clock::now();
          result.comparison.queries += 1;
          result.comparison.wildcard_queries += !query.complete;
          result.comparison.identical += other.candidate == choice.candidate && other.rotation == choice.rotation;
          result.comparison.seconds_exhaustive += std::chrono::duration<double>(b - a).count();
          result.comparison.seconds_fast += std::chrono::duration<double>(c - b).count();
        } else {
          choice = best_candidate(candidates, query, penalty.factor());
        }
        commit(t, choice);
      }
      if (fast && !(options.stop_after_compare && compared > 0))
        sample_in_windows(n, candidates, index, patterns, order, one_by_one, gaussian, penalty.factor(), commit, stats,
                          search_stats);
      stats.exact_evaluations = search_stats.exact_evaluations;
      stats.fine_evaluations = search_stats.fine_evaluations;
      stats.coarse_evaluations = search_stats.coarse_evaluations;
      stats.seconds_index = seconds_index;
      laplacian = std::move(next_laplacian);
      stats.seconds = since(t0);
      result.seconds_sampling += since(t1);
      result.levels.push_back(stats);
    }
    result.colours = std::move(gaussian);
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
