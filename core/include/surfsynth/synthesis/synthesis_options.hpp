#pragma once
// The options of a synthesis, each written once: SynthesisOptions holds them with their defaults, and
// the field table kSynthesisFields gives each its caller-facing name, range and meaning. The check
// (check_synthesis_options), the Python binding (surfsynth.SynthesisOptions, one attribute per row),
// the package's keyword checks and docs, surfsynth.limits and the add-on's defaults all read the
// table: a new option is one member, one row, and its use. Modes are enum classes with one name table
// each (the first name is the default's only where the struct says so).
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "surfsynth/base/limits.hpp"
#include "surfsynth/base/option_fields.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

enum class SamplingMode {
  Penalized,  // the paper's count penalty, preserving first-order statistics
  Greedy,     // plain nearest neighbour (Wei & Levoy 2001), the comparison baseline
};

enum class SearchMode {
  Fast,        // exact PCA filter-and-refine (search.hpp): the same picks, much faster
  Exhaustive,  // every candidate scanned: the reference
  Coherent,    // approximate: continuations of the neighbours' copies and their k-coherence sets
               // (coherent_sampler.hpp); cost per face independent of the sample's size
};

// How a face continues its neighbour's copy (copy_frames.hpp): Lattice, the analysis face the lattice
// walk reaches (its corners carry each surface triangle's shape into the texture); Unfolded, the
// same picks with the neighbour's map extended along the surface for rendering; Framed, rendered as
// Unfolded and matched through the same maps (plane_field.hpp): what is compared is what the bake
// shows; Geometric, the extended map snapped to the lattice for matching too.
enum class Continuation { Lattice, Unfolded, Framed, Geometric };

inline constexpr std::array<ModeName<SamplingMode>, 2> kSamplingModes{
    {{SamplingMode::Penalized, "penalized"}, {SamplingMode::Greedy, "greedy"}}};
inline constexpr std::array<ModeName<SearchMode>, 3> kSearchModes{
    {{SearchMode::Coherent, "coherent"}, {SearchMode::Fast, "fast"}, {SearchMode::Exhaustive, "exhaustive"}}};
inline constexpr std::array<ModeName<Continuation>, 4> kContinuations{{{Continuation::Framed, "framed"},
                                                                        {Continuation::Unfolded, "unfolded"},
                                                                        {Continuation::Lattice, "lattice"},
                                                                        {Continuation::Geometric, "geometric"}}};

const char* to_string(SamplingMode mode);
const char* to_string(SearchMode mode);
const char* to_string(Continuation mode);
// The mode called `name`; InputError naming `what` and every choice otherwise.
SamplingMode parse_sampling_mode(const std::string& name);
SearchMode parse_search_mode(const std::string& name);
Continuation parse_continuation(const std::string& name);

struct SynthesisOptions {
  uint64_t seed = 0;
  SamplingMode sampling = SamplingMode::Penalized;
  double penalty_base = 1.12;
  std::vector<double> penalty_bases;              // per level, overriding penalty_base where given
  std::vector<int> penalty_levels;                // levels the penalty applies to; empty = every level
  int threads = 0;                                // 0 = all cores; results never depend on it
  SearchMode search = SearchMode::Coherent;
  bool debug_identity = false;                    // tests only: visit in order, pick j = i on grid 0
  // search = Coherent only (coherent_sampler.hpp reads them here):
  int coherence_k = 4;
  int passes = 1;
  int coarse_passes = 3;
  int random_candidates = 1;
  bool ring_proposals = true;
  Continuation continuation = Continuation::Framed;
  double coherence_bias = 1.0;
  bool penalise_continuations = false;
  double start_patch_area = 0.5;
  // Texel-aligned copies (Unfolded, Framed and Geometric continuations): per base face, the bake target's u
  // direction (texel_axes.hpp); patch starts turn so that it runs along a sample pixel axis, and the
  // bake copies whole pixels. Empty: copies at the angles the matching gives.
  std::vector<Vec3> base_texel_axes;
};

// One caller-facing option (option_fields.hpp): its name (the Python keyword), the member, the range a
// number must lie in, and what it does (the package's docs).
using SynthesisField = OptionField<SynthesisOptions, uint64_t, int, double, bool, SamplingMode, SearchMode, Continuation>;

inline const std::array<SynthesisField, 14> kSynthesisFields{{
    {"seed", &SynthesisOptions::seed, 0, double(limits::kMaxSeed),
     "same seed, same texture: drives the initial values and the visiting orders"},
    {"sampling", &SynthesisOptions::sampling, 0, 0,
     "'penalized' (the paper's count penalty, which keeps the sample's histogram) or 'greedy' (none)"},
    {"penalty_base", &SynthesisOptions::penalty_base, 1, 1e6,
     "a candidate's distance is scaled by penalty_base^(c - cmin), c the times it was picked at the level "
     "(1 = no penalty); 1.12 keeps the sample's histogram (W1 about half of greedy's) without the pepper "
     "noise of the paper's 2 (docs/design.md \"Decisions\"); a list gives each level its own"},
    {"threads", &SynthesisOptions::threads, 0, double(limits::kMaxThreads),
     "worker threads (0 = all cores); results never depend on it"},
    {"search", &SynthesisOptions::search, 0, 0,
     "'coherent' (continuations of the neighbours' copies and their k-coherence sets: patch-crisp, cost "
     "independent of the sample's size), 'fast' (the paper's exact penalised argmin, PCA filter-and-refine) "
     "or 'exhaustive' (the reference scan, the same picks as 'fast')"},
    {"coherence_k", &SynthesisOptions::coherence_k, 1, double(limits::kMaxCoherenceK),
     "coherent search: the k-coherence set size (candidates like a continuation that are proposed too)"},
    {"passes", &SynthesisOptions::passes, 1, double(limits::kMaxPasses),
     "coherent search: random-order passes at the finest level (more gave nothing measurable)"},
    {"coarse_passes", &SynthesisOptions::coarse_passes, 1, double(limits::kMaxPasses),
     "coherent search: passes at every coarser level, whose patches every finer level inherits (flat protocol, "
     "granite: NN7r 14.7 at 1 pass, 12.6 at 2, 12.1 at 3, 11.9 at 4; about two thirds of a finest pass more)"},
    {"random_candidates", &SynthesisOptions::random_candidates, 0, double(limits::kMaxRandomCandidates),
     "coherent search: fresh random candidates per visit, so that no patch is forced to go on"},
    {"ring_proposals", &SynthesisOptions::ring_proposals, 0, 1,
     "coherent search: continuations proposed by all of vertex ring 1 (12 faces), else by the 3 edge neighbours"},
    {"continuation", &SynthesisOptions::continuation, 0, 0,
     "coherent search: how a face continues its neighbour's copy: 'framed' (rendered through the neighbour's "
     "map extended along the surface and matched through it: patches keep the sample's shape and cuts are "
     "chosen on what the bake shows), 'unfolded' (rendered the same, matched where the lattice walk lands), "
     "'lattice' (through the lattice corners: each triangle's shape error shows as streaks) or 'geometric' "
     "(the extended map snapped to the lattice for matching too: no streaks, softer)"},
    {"coherence_bias", &SynthesisOptions::coherence_bias, 0, limits::kMaxCoherenceBias,
     "coherent search: patch starts pay 1 + bias times their distance, so a continuation is kept unless a "
     "start is that much better (measured on granite: coherence 0.69 -> 0.93, W1 9.3 -> 4.9 at 1)"},
    {"penalise_continuations", &SynthesisOptions::penalise_continuations, 0, 1,
     "coherent search: the count penalty on every candidate (the paper's place for it) instead of on patch "
     "starts only"},
    {"start_patch_area", &SynthesisOptions::start_patch_area, 0, limits::kMaxStartPatchArea,
     "coherent search with copy frames (all but 'lattice'): the coarsest level starts from random patches "
     "of about this area, in sample areas, each face continuing the copy of the seed that reaches it first "
     "while it lies over the sample; 0 starts every face from a random pick of its own (flat protocol, 3 "
     "seeds, 5 samples: NN7r 7.6 -> 5.7, copy fraction 0.35 -> 0.50 at 0.5)"},
}};

// Throws InputError naming the first option of kSynthesisFields outside its range.
inline void check_synthesis_options(const SynthesisOptions& options) { check_fields(kSynthesisFields, options); }

// Each mode's name table, found by its type (the binding's attributes read them).
inline const auto& mode_names(SamplingMode*) { return kSamplingModes; }
inline const auto& mode_names(SearchMode*) { return kSearchModes; }
inline const auto& mode_names(Continuation*) { return kContinuations; }

}  // namespace surfsynth
