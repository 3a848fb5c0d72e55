#include "surfsynth/synthesis/coherent/coherent_sampler.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <chrono>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <string>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/synthesis/sampler.hpp"
#include "surfsynth/synthesis/speculative_windows.hpp"
#include "surfsynth/bake/texel_axes.hpp"
#include "surfsynth/base/vec3.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {

namespace {

// A face's own copy is kept without looking further when its framed distance is below this share of
// the query's squared norm: rounding of the frames' float coordinates, not a difference of content.
constexpr float kSettledFraction = 1e-6f;

struct Candidate {
  int32_t m = kNone;
  int8_t rotation = 0;
  bool continues = false;
  bool framed = false;    // `copy` is the continued similarity
  CopyFrame copy;
  bool expanded = false;  // its k-coherence set is in the list
};

// One visit's working memory: the query, the candidate list and a small hash of it.
struct Visit {
  Query query;
  std::vector<Candidate> list;
  std::array<int32_t, 256> slot;  // open addressing on 3 m + rotation: index into list, or -1
  Choice best;
  bool continues = false;
  const Candidate* chosen = nullptr;
  CoherenceSets::Scratch scratch;
  // Framed matching: the neighbourhood's centroids in the face's tangent frame, and the frames scored
  // so far (continuations proposed by several neighbours of one patch share a frame).
  std::array<std::array<double, 2>, kLargeNeighbourhood> offsets;
  struct Scored {
    CopyFrame copy;
    int grid;
    float distance;
  };
  std::vector<Scored> framed;

  void clear() {
    list.clear();
    slot.fill(-1);
  }
  // The entry of (m, rotation), or nullptr.
  Candidate* find(int32_t m, int rotation) {
    const uint32_t key = uint32_t(m) * 3u + uint32_t(rotation);
    for (uint32_t h = (key * 2654435761u) >> 24; slot[h] >= 0; h = (h + 1) & 255u)
      if (list[slot[h]].m == m && list[slot[h]].rotation == rotation) return &list[slot[h]];
    return nullptr;
  }
  void add(int32_t m, int rotation, bool continuation, const CopyFrame* copy = nullptr) {
    if (m == kNone) return;
    const uint32_t key = uint32_t(m) * 3u + uint32_t(rotation);
    for (uint32_t h = (key * 2654435761u) >> 24;; h = (h + 1) & 255u) {
      if (slot[h] < 0) {
        if (list.size() == slot.size() / 2) return;  // full enough: further proposals are dropped
        slot[h] = int32_t(list.size());
        list.push_back({m, int8_t(rotation), continuation, copy != nullptr, copy ? *copy : CopyFrame{}});
        return;
      }
      Candidate& c = list[slot[h]];
      if (c.m == m && c.rotation == rotation) {
        c.continues = c.continues || continuation;
        if (copy && !c.framed) c.framed = true, c.copy = *copy;
        return;
      }
    }
  }
};

// One level's coherent choices: the candidates a face's neighbours propose, their scores on the current
// state, and the commit of the best. evaluate() reads the state only, so visits run in parallel.
class CoherentVisitor {
 public:
  CoherentVisitor(const CoherentLevel& level, const SynthesisOptions& options, FaceValues& gaussian, Sources& sources,
                  FaceValues& laplacian_next, CountPenalty& penalty, CoherentStats& stats)
      : level_(level), options_(options), surface_(*level.surface), lattice_(*level.lattice),
        sn_(*level.surface_neighbourhoods), ln_(*level.lattice_neighbourhoods), eligible_(*level.eligible),
        sets_(*level.sets), lattice_faces_(lattice_.face_count()), per_grid_(eligible_.per_grid()),
        stride_((sn_.size * 3 + 7) / 8 * 8), has_children_(level.laplacian_next[0] != nullptr),
        factor_(penalty.factor()), start_scale_(1.0 + options.coherence_bias),
        proposal_codes_(options.ring_proposals ? kRingOneCodes : 1), bounds_(sample_bounds(lattice_)),
        gaussian_(gaussian), sources_(sources), laplacian_next_(laplacian_next), penalty_(penalty), stats_(stats) {}

  // Random candidates drawn per visit: the last one only when nothing was proposed (or aligned).
  int randoms() const { return options_.random_candidates + 1; }

  // The choice of face i on the current state; random_candidates are its pre-drawn random candidates.
  void evaluate(int32_t i, const std::pair<int32_t, int8_t>* random_candidates, Visit& v) const {
    v.clear();
    if (framed_matching() && settled(i, v)) return;
    gather_query(sn_, i, gaussian_, stride_, v.query);
    if (options_.continuation == Continuation::Geometric) propose_geometric(i, v);
    else propose_walked(i, v);
    const double axis_angle = level_.axis_angles ? double((*level_.axis_angles)[i]) : NAN;
    const bool align = !std::isnan(axis_angle);
    StartTurns turns(surface_, i, align ? face_frame(surface_, i) : FaceFrame{}, lattice_, axis_angle);
    // Aligned, the last random start is always proposed (with its most aligned rotation), and the
    // list's last entry is always scored: a visit whose starts are all turned too far still has one.
    for (int r = 0; r < randoms() - 1 || (r == randoms() - 1 && (v.list.empty() || align)); ++r) {
      const int32_t m = random_candidates[r].first;
      const int rotation = random_candidates[r].second;
      v.add(m, align ? turns.most_aligned(eligible_.faces[m % per_grid_], m / per_grid_, rotation) : rotation, false);
    }
    if (framed_matching()) choose_framed(i, v, align, axis_angle, turns);
    else choose(v, align, turns);
  }

  // Commits visit v's choice for face i; returns whether the pick raised cmin (every penalty changed).
  bool commit(int32_t i, const Visit& v) {
    SURFSYNTH_CHECK(v.chosen != nullptr, "a coherent visit found no candidate");
    const int grid = v.best.candidate / per_grid_;
    const int32_t f = eligible_.faces[v.best.candidate % per_grid_];
    gaussian_[i] = (*level_.gaussian[grid])[f];
    sources_.id[i] = grid * lattice_faces_ + f;
    sources_.rotation[i] = int8_t(v.best.rotation);
    if (!sources_.copy.empty()) {
      const CopyFrame& copy = sources_.copy[i] = continued_or_fresh_copy(
          v.chosen->framed ? &v.chosen->copy : nullptr, bounds_, surface_, i, face_frame(surface_, i), lattice_, f,
          grid, sources_.rotation[i], level_.axis_angles ? (*level_.axis_angles)[i] : NAN, framed_matching());
      if (framed_matching()) gaussian_[i] = level_.fields[grid]->at(copy.x, copy.y);  // what the frame shows
    }
    if (has_children_) {
      const FaceValues& details = *level_.laplacian_next[grid];
      const auto& theirs = lattice_.children[f];
      copy_children(surface_, i, {details[theirs[0]], details[theirs[1]], details[theirs[2]], details[theirs[3]]},
                    sources_.rotation[i], laplacian_next_);
    }
    stats_.evaluations += int64_t(v.list.size());
    stats_.continued += v.continues;
    return penalty_.picked(v.best.candidate);
  }

 private:
  int32_t candidate_of(int32_t id) const { return eligible_.candidate(id / lattice_faces_, id % lattice_faces_); }

  // Adds (m, rotation)'s k-coherence set, each member turned by the rotation.
  void add_set(int32_t m, int rotation, Visit& v) const {
    const CoherenceSets::Set set = sets_.of(m, v.scratch);
    for (int r = 0; r < sets_.k(); ++r)
      if (set.members[r] != kNone) v.add(set.members[r], (rotation + set.rotations[r]) % 3, false);
  }

  // continuation = "geometric": each neighbour's copy extended to face i, snapped to the lattice.
  void propose_geometric(int32_t i, Visit& v) const {
    const FaceFrame here = face_frame(surface_, i);
    if (sources_.id[i] != kNone) v.add(candidate_of(sources_.id[i]), sources_.rotation[i], true, &sources_.copy[i]);
    const int p = sn_.block();
    for (int s = 0; s < 3; ++s)
      for (int c = 0; c < proposal_codes_; ++c) {
        const int32_t n = sn_.of(i)[s * p + c];
        if (n == kNone || sources_.id[n] == kNone) continue;
        const CopyFrame copy = continue_copy(face_frame(surface_, n), sources_.copy[n], here, level_.scale);
        const Snap snap = snap_copy(*level_.cells, surface_, i, here, lattice_, copy);
        if (snap.face == kNone) continue;
        const int32_t m = eligible_.candidate(sources_.id[n] / lattice_faces_, snap.face);
        if (m == kNone) continue;
        v.add(m, snap.rotation, true, &copy);
        add_set(m, snap.rotation, v);
      }
  }

  // The other continuations: the analysis face the halfedge walk reaches through each neighbour's source.
  void propose_walked(int32_t i, Visit& v) const {
    const bool frames = !sources_.copy.empty();
    const FaceFrame here = frames ? face_frame(surface_, i) : FaceFrame{};
    if (sources_.id[i] != kNone)
      v.add(candidate_of(sources_.id[i]), sources_.rotation[i], true, frames ? &sources_.copy[i] : nullptr);
    for (int s = 0; s < 3; ++s)
      for (int c = 0; c < proposal_codes_; ++c) {
        const Proposal p = coherent_proposal(surface_, lattice_, sources_, i, kSectorEdge[s], sector_code(c));
        if (p.id == kNone) continue;
        const int32_t m = candidate_of(p.id);
        if (m == kNone) continue;
        if (const Candidate* seen = v.find(m, p.rotation); seen && seen->expanded) continue;  // proposed already
        if (frames) {
          const int32_t n = walk(surface_, i, kSectorEdge[s], sector_code(c));
          const CopyFrame copy = continue_copy(face_frame(surface_, n), sources_.copy[n], here, level_.scale);
          v.add(m, p.rotation, true, &copy);
        } else {
          v.add(m, p.rotation, true);
        }
        if (Candidate* added = v.find(m, p.rotation)) added->expanded = true;  // (a full list drops it)
        if (!framed_matching()) add_set(m, p.rotation, v);  // framed: choose_framed adds the best's
      }
  }

  bool framed_matching() const { return level_.fields[0] != nullptr && !sources_.copy.empty(); }

  // Squared distance of face i's query to what `copy` shows around it: each neighbourhood face's
  // centroid mapped through the copy and read from G_A(k) of `grid`; stops above `limit`.
  float framed_distance(int32_t i, const CopyFrame& copy, int grid, const Visit& v, float limit) const {
    const int32_t* nb = sn_.of(i);
    const PlaneField& field = *level_.fields[grid];
    const double c = pmath::cos(copy.angle) * level_.scale, s = pmath::sin(copy.angle) * level_.scale;
    float acc = 0;
    for (int q = 0; q < sn_.size && acc <= limit; ++q) {
      if (nb[q] == kNone) continue;
      const auto& o = v.offsets[q];
      const Rgb a = field.at(copy.x + c * o[0] - s * o[1], copy.y + s * o[0] + c * o[1]);
      const Rgb& x = gaussian_[nb[q]];
      const float d0 = x[0] - a[0], d1 = x[1] - a[1], d2 = x[2] - a[2];
      acc += d0 * d0 + d1 * d1 + d2 * d2;
    }
    return acc;
  }

  // The neighbourhood's centroids in face i's tangent frame, for framed_distance.
  void frame_offsets(int32_t i, const FaceFrame& here, Visit& v) const {
    const int32_t* nb = sn_.of(i);
    for (int q = 0; q < sn_.size; ++q) {
      if (nb[q] == kNone) continue;
      const Vec3 d = sub(surface_.centroids[nb[q]], here.origin);
      v.offsets[q] = {dot(d, here.t1), dot(d, here.t2)};
    }
  }

  // Face i's own copy, when what it shows matches the neighbourhood to rounding (the inside of a patch
  // at a finer level, most faces there): kept without gathering any proposal, since no candidate can
  // score meaningfully below it. Otherwise it is left as the list's first entry.
  bool settled(int32_t i, Visit& v) const {
    v.framed.clear();
    if (sources_.id[i] == kNone) return false;
    const FaceFrame here = face_frame(surface_, i);
    frame_offsets(i, here, v);
    v.add(candidate_of(sources_.id[i]), sources_.rotation[i], true, &sources_.copy[i]);
    if (v.list.empty() || options_.penalise_continuations) return false;
    const Candidate& own = v.list.front();
    float energy = 0;  // the query's own squared norm sets what "to rounding" means
    for (int q = 0; q < sn_.size; ++q)
      if (const int32_t n = sn_.of(i)[q]; n != kNone)
        for (int c = 0; c < 3; ++c) energy += gaussian_[n][c] * gaussian_[n][c];
    const CopyFrame shown = rendered(i, here, own);
    const float d = framed_distance(i, shown, own.m / per_grid_, v, INFINITY);
    v.framed.push_back({shown, own.m / per_grid_, d});
    if (!(d <= kSettledFraction * energy)) return false;
    v.best = Choice{double(d), own.m, own.rotation};
    v.continues = true;
    v.chosen = &own;
    return true;
  }

  // choose() through the copy frames: each continuation is scored through its frame; the patch starts
  // on the lattice, as choose() does (bounded by the best continuation), and the best of them again
  // through the aligned frame it would be given, which decides.
  void choose_framed(int32_t i, Visit& v, bool align, double axis_angle, StartTurns& turns) const {
    const FaceFrame here = face_frame(surface_, i);
    if (sources_.id[i] == kNone) frame_offsets(i, here, v);  // settled() computed them otherwise
    v.best = Choice{};
    v.best.score = std::numeric_limits<double>::infinity();
    v.continues = false;
    v.chosen = nullptr;
    int best = -1;
    for (size_t e = 0; e < v.list.size(); ++e) {
      const Candidate& c = v.list[e];
      if (!(c.continues && c.framed)) continue;
      const double scale = options_.penalise_continuations ? factor_[c.m] : 1.0;
      const CopyFrame shown = rendered(i, here, c);
      const int grid = c.m / per_grid_;
      float d = -1;
      for (const Visit::Scored& f : v.framed)
        if (f.grid == grid && same_frame(f.copy, shown)) d = f.distance;
      if (d < 0) {
        const float limit = limit_of(v.best, scale);
        d = framed_distance(i, shown, grid, v, limit);
        if (d <= limit) v.framed.push_back({shown, grid, d});  // a sum cut short is a bound, not a score
      }
      const Choice choice{double(d) * scale, c.m, c.rotation};
      if (choice < v.best) v.best = choice, v.continues = true, best = int(e);
    }
    // The k-coherence sets of the best continuation and of the face's own copy only, not of every
    // proposal: the same fidelity on the flat protocol for 7% less time.
    const size_t last_random = v.list.size() - 1;
    if (best >= 0) add_set(v.list[best].m, v.list[best].rotation, v);
    const bool own = sources_.id[i] != kNone && !v.list.empty() && v.list[0].m == candidate_of(sources_.id[i]);
    if (own && best != 0) add_set(v.list[0].m, v.list[0].rotation, v);
    Choice start;
    start.score = std::numeric_limits<double>::infinity();
    int start_index = -1;
    for (size_t e = 0; e < v.list.size(); ++e) {
      const Candidate& c = v.list[e];
      if (c.continues && c.framed) continue;
      if (align && e != last_random &&
          turns.of(eligible_.faces[c.m % per_grid_], c.m / per_grid_, c.rotation) > kAlignedStartTurn)
        continue;
      const double scale = factor_[c.m] * start_scale_;
      const float d = distance_in_place(v.query.rotated[c.rotation].data(), v.query.weight[c.rotation].data(), ln_,
                                        eligible_.faces[c.m % per_grid_], *level_.gaussian[c.m / per_grid_],
                                        limit_of(std::min(start, v.best), scale));
      const Choice choice{double(d) * scale, c.m, c.rotation};
      if (choice < start) start = choice, start_index = int(e);
    }
    if (best >= 0) v.chosen = &v.list[best];
    const Candidate* start_candidate = start_index >= 0 ? &v.list[start_index] : nullptr;
    if (!start_candidate) return;
    const int grid = start.candidate / per_grid_;
    const int32_t f = eligible_.faces[start.candidate % per_grid_];
    const CopyFrame fresh = aligned_fresh_copy(surface_, i, here, lattice_, f, grid, start.rotation, float(axis_angle));
    const double scale = factor_[start.candidate] * start_scale_;
    const float d = framed_distance(i, fresh, grid, v, limit_of(v.best, scale));
    const Choice choice{double(d) * scale, start.candidate, start.rotation};
    if (choice < v.best) v.best = choice, v.continues = false, v.chosen = start_candidate;
  }

  // The frame a continuation is rendered by if picked (commit's continued_or_fresh_copy): its own
  // while it lies over the sample, else a fresh aligned copy of its lattice face.
  // here: face i's frame, which the caller holds (a fresh copy needs it).
  CopyFrame rendered(int32_t i, const FaceFrame& here, const Candidate& c) const {
    int8_t rotation = c.rotation;
    return continued_or_fresh_copy(&c.copy, bounds_, surface_, i, here, lattice_,
                                   eligible_.faces[c.m % per_grid_], c.m / per_grid_, rotation,
                                   level_.axis_angles ? (*level_.axis_angles)[i] : NAN, true);
  }

  // Frames that differ by rounding only (one patch's map reached through different neighbours).
  static bool same_frame(const CopyFrame& a, const CopyFrame& b) {
    return std::abs(a.x - b.x) < 1e-3f && std::abs(a.y - b.y) < 1e-3f && std::abs(a.angle - b.angle) < 1e-4f;
  }

  // Sums above best / scale cannot win; the float limit is rounded up so that ties are still seen.
  static float limit_of(const Choice& best, double scale) {
    return std::isfinite(best.score) ? std::nextafter(float(best.score / scale), INFINITY) : INFINITY;
  }

  // Scores the list and keeps the best: continuations at their distance, patch starts at the penalised,
  // biased one; aligned, starts turned more than kAlignedStartTurn are skipped.
  void choose(Visit& v, bool align, StartTurns& turns) const {
    v.best = Choice{};
    v.best.score = std::numeric_limits<double>::infinity();
    v.continues = false;
    v.chosen = nullptr;
    for (const Candidate& c : v.list) {
      if (align && !c.continues && &c != &v.list.back() &&
          turns.of(eligible_.faces[c.m % per_grid_], c.m / per_grid_, c.rotation) > kAlignedStartTurn)
        continue;
      const double scale =
          c.continues ? (options_.penalise_continuations ? factor_[c.m] : 1.0) : factor_[c.m] * start_scale_;
      const float d =
          distance_in_place(v.query.rotated[c.rotation].data(), v.query.weight[c.rotation].data(), ln_,
                            eligible_.faces[c.m % per_grid_], *level_.gaussian[c.m / per_grid_],
                            limit_of(v.best, scale));
      const Choice choice{double(d) * scale, c.m, c.rotation};
      if (choice < v.best) v.best = choice, v.continues = c.continues, v.chosen = &c;
    }
  }

  const CoherentLevel& level_;
  const SynthesisOptions& options_;
  const Level& surface_;
  const Level& lattice_;
  const Neighbourhoods& sn_;
  const Neighbourhoods& ln_;
  const EligibleFaces& eligible_;
  const CoherenceSets& sets_;
  const int32_t lattice_faces_;
  const int32_t per_grid_;
  const int stride_;
  const bool has_children_;
  const std::vector<double>& factor_;
  const double start_scale_;
  const int proposal_codes_;
  const SampleBounds bounds_;
  FaceValues& gaussian_;
  Sources& sources_;
  FaceValues& laplacian_next_;
  CountPenalty& penalty_;
  CoherentStats& stats_;
};

}  // namespace

void sample_coherent(const CoherentLevel& level, const std::vector<int32_t>& order, const SynthesisOptions& options,
                     int passes,
                     FaceValues& gaussian, Sources& sources, FaceValues& laplacian_next, CountPenalty& penalty,
                     Random& random, Progress& progress, const ProgressStage& stage, CoherentStats& stats) {
  CoherentVisitor visitor(level, options, gaussian, sources, laplacian_next, penalty, stats);
  const Neighbourhoods& sn = *level.surface_neighbourhoods;
  const EligibleFaces& eligible = *level.eligible;
  const int32_t nf = int32_t(order.size());
  const int64_t total = int64_t(nf) * passes;
  const int randoms = visitor.randoms();

  // Speculate and validate (speculative_windows.hpp): a visit is evaluated again at its turn when an
  // earlier visit of its window changed its neighbourhood or picked one of its candidates (that
  // candidate's penalty grew). The random candidates are drawn for the whole pass up front, in visiting
  // order, so that neither the window nor the thread count changes what a visit draws.
  SpeculativeWindows windows(sn, nf);
  std::vector<Visit> visits(windows.size());
  std::vector<std::pair<int32_t, int8_t>> drawn(size_t(nf) * randoms);
  std::vector<int32_t> picked_in(eligible.count(), -1);  // candidate -> the window that picked it
  Visit again;
  for (int pass = 0; pass < passes; ++pass) {
    for (auto& d : drawn) d = {int32_t(random.below(uint64_t(eligible.count()))), int8_t(random.below(3))};
    const auto speculate = [&](int32_t first, int32_t end) {
      tbb::parallel_for(tbb::blocked_range<int32_t>(0, end - first, 4), [&](const tbb::blocked_range<int32_t>& r) {
        for (int32_t u = r.begin(); u < r.end(); ++u)
          visitor.evaluate(order[first + u], &drawn[size_t(first + u) * randoms], visits[u]);
      });
    };
    const auto take = [&](int32_t t, int32_t slot, int32_t window, bool unchanged) {
      const int32_t i = order[t];
      const Visit* v = &visits[slot];
      bool valid = unchanged;
      for (size_t c = 0; valid && c < v->list.size(); ++c) valid = picked_in[v->list[c].m] != window;
      if (!valid) {
        visitor.evaluate(i, &drawn[size_t(t) * randoms], again);
        v = &again;
        ++stats.recomputed;
      }
      picked_in[v->best.candidate] = window;
      const bool all_changed = visitor.commit(i, *v);
      progress.report(stage, int64_t(pass) * nf + t + 1, total);
      return all_changed;
    };
    windows.run(order, 0, speculate, take);
  }
}

namespace {

using Clock = std::chrono::steady_clock;

// search = Coherent as a level sampler: sources inherited from the parents' (k > 0), the analysis
// side's neighbourhoods, eligible candidates and k-coherence sets, then the coherent passes.
class CoherentLevelSampler final : public LevelSampler {
 public:
  explicit CoherentLevelSampler(const SynthesisOptions& options)
      : options_(options), continuation_(options.continuation) {
    set_options_.k = options.coherence_k;
  }

  bool starts_levels_from_copies() const override { return continuation_ == Continuation::Framed; }

  LevelStats sample(LevelJob& job) override {
    const int k = job.k;
    const Level& level = job.level();
    const Level& grid_level = job.lattice_level();
    const std::vector<float> axis_angles = texel_axis_angles(job);
    inherit(job, axis_angles);
    const auto t_index = Clock::now();
    const int size = neighbourhood_size(k);
    const Neighbourhoods lattice_n = build_neighbourhoods(grid_level, size);
    const EligibleFaces eligible = eligible_candidates(grid_level, lattice_n);
    if (eligible.count() == 0) throw InputError("the sample has no candidate faces at level " + std::to_string(k));
    const auto& grids = job.analysis.grids;
    const std::array<const FaceValues*, 2> values{&grids[0].gaussian[k], &grids[1].gaussian[k]};
    const CoherenceSets sets(lattice_n, eligible, values, set_options_);
    LevelStats stats;
    stats.seconds_index = std::chrono::duration<double>(Clock::now() - t_index).count();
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
    if (continuation_ == Continuation::Geometric) input.cells = &job.lattice_cells();  // snaps to the lattice
    std::vector<PlaneField> fields;
    if (continuation_ == Continuation::Framed) {
      fields.reserve(2);
      for (int g = 0; g < 2; ++g) fields.emplace_back(grid_level, job.lattice_cells(), *values[g]);
      input.fields = {&fields[0], &fields[1]};
      if (k > 0) {  // the level starts from its copies (starts_levels_from_copies): every face has one
        SURFSYNTH_CHECK(std::find(job.sources.id.begin(), job.sources.id.end(), kNone) == job.sources.id.end(),
                        "a face without a source at the start of a framed level");
        values_at_copies(fields, &PlaneField::at, job);
      } else if (start_patches(job)) {
        values_at_copies(fields, &PlaneField::at, job);
      }
    }
    input.scale = job.copy_scale;
    const bool details_wanted = !job.finest() && !starts_levels_from_copies();  // for the next inverse step
    if (details_wanted) input.laplacian_next = {&grids[0].laplacian[k + 1], &grids[1].laplacian[k + 1]};
    if (!axis_angles.empty()) input.axis_angles = &axis_angles;
    CountPenalty penalty = level_penalty(job, eligible.count());
    const std::vector<int32_t> order = job.random.permutation(level.face_count());
    FaceValues next(details_wanted ? job.surface.levels[k + 1].faces.size() : 0, Rgb{0, 0, 0});
    CoherentStats counters;
    const int passes = job.finest() ? options_.passes : options_.coarse_passes;
    sample_coherent(input, order, options_, passes, job.gaussian, job.sources, next, penalty, job.random, job.progress,
                    job.stage, counters);
    if (!fields.empty() && job.finest()) values_at_copies(fields, &PlaneField::face_at, job);
    job.laplacian_next = std::move(next);
    stats.evaluations = counters.evaluations;
    stats.continued = counters.continued;
    stats.recomputed_queries = counters.recomputed;
    stats.coherence_sets = sets.found();
    return stats;
  }

 private:

  // Level k's sources before sampling: the matching children of the parents' (k > 0), or the random
  // start's picks given their copy frames.
  void inherit(LevelJob& job, const std::vector<float>& axis_angles) const {
    const Level& level = job.level();
    const Level& grid_level = job.lattice_level();
    Sources& sources = job.sources;
    if (job.k > 0) {
      const ChildFrames surface_frames = child_frames(job.surface.levels[job.k - 1], level);
      const ChildFrames lattice_frames = child_frames(job.lattice.levels[job.k - 1], grid_level);
      const double scale = job.copy_scale;
      const std::vector<float>* axes = axis_angles.empty() ? nullptr : &axis_angles;
      sources = continuation_ == Continuation::Geometric ? inherit_copies(surface_frames, lattice_frames, job.lattice_cells(), sources, scale, axes)
                : continuation_ == Continuation::Unfolded || continuation_ == Continuation::Framed
                    ? inherit_unfolded(surface_frames, lattice_frames, sources, scale, axes,
                                       continuation_ == Continuation::Framed)
                    : inherit_sources(surface_frames, lattice_frames, sources);
    } else if (continuation_ != Continuation::Lattice) {
      sources.copy.resize(sources.id.size());
      for (int32_t i = 0; i < sources.size(); ++i) {
        const FaceFrame frame = face_frame(level, i);
        const int32_t j = sources.id[i] % grid_level.face_count(), grid = sources.id[i] / grid_level.face_count();
        const float axis_angle = axis_angles.empty() ? NAN : axis_angles[i];
        if (!std::isnan(axis_angle))  // the random start's most aligned rotation
          sources.rotation[i] = int8_t(StartTurns(level, i, frame, grid_level, axis_angle).most_aligned(j, grid, sources.rotation[i]));
        sources.copy[i] = aligned_fresh_copy(level, i, frame, grid_level, j, grid, sources.rotation[i], axis_angle);
      }
      if (start_patches(job)) grow_start_patches(job);
    }
  }

  // Whether level 0 starts from patches (start_patch_area > 0 and copy frames).
  bool start_patches(const LevelJob& job) const {
    return job.k == 0 && options_.start_patch_area > 0 && continuation_ != Continuation::Lattice;
  }

  // The random start grown into patches (SynthesisOptions::start_patch_area). Seeds are drawn so that
  // there is one per start_patch_area of the sample's area on the surface; each keeps its random copy,
  // and every other face continues the copy of the seed it is reached from first (breadth-first over
  // edges, one face at a time: the same for any thread count) while that copy lies over the sample;
  // a face it leaves keeps its own random copy and seeds a patch of its own. From one random pick per
  // face, the passes merge patches slowly (each pass moves a cut by about a face): granite's start
  // patches were then a few coarse faces, and the finest windows inside one patch a third.
  void grow_start_patches(LevelJob& job) const {
    const Level& level = job.level();
    const Level& grid_level = job.lattice_level();
    Sources& sources = job.sources;
    const int32_t nf = level.face_count(), lattice_faces = grid_level.face_count();
    const LatticeCells& cells = job.lattice_cells();
    const SampleBounds bounds = sample_bounds(grid_level);
    // The sample's area in level-0 surface faces: lattice area over a surface face's, in sample units.
    const double sample_area = std::accumulate(grid_level.areas.begin(), grid_level.areas.end(), 0.0);
    const double face_area = std::accumulate(level.areas.begin(), level.areas.end(), 0.0) / std::max(nf, 1) *
                             job.copy_scale * job.copy_scale;
    const double faces_per_seed = face_area > 0 ? options_.start_patch_area * sample_area / face_area : 1.0;
    constexpr uint64_t kOne = uint64_t(1) << 32;
    const uint64_t threshold = faces_per_seed <= 1 ? kOne : uint64_t(double(kOne) / faces_per_seed);
    std::vector<uint8_t> reached(nf, 0);
    std::vector<int32_t> queue;
    for (int32_t i = 0; i < nf; ++i)
      if (job.random.below(kOne) < threshold) reached[i] = 1, queue.push_back(i);
    int32_t unreached = 0;  // faces below it are all reached (flags are only ever set)
    for (size_t q = 0;; ++q) {
      if (q == queue.size()) {  // a part of the surface no seed reached (another component): seed it
        while (unreached < nf && reached[unreached]) ++unreached;
        if (unreached == nf) break;
        reached[unreached] = 1;
        queue.push_back(unreached);
      }
      const int32_t p = queue[q];
      const FaceFrame from = face_frame(level, p);
      const int grid = sources.id[p] / lattice_faces;
      for (int32_t t : level.twins[p]) {
        if (t == kNone || reached[t / 3]) continue;
        const int32_t f = t / 3;
        reached[f] = 1;
        const FaceFrame to = face_frame(level, f);
        const CopyFrame copy = continue_copy(from, sources.copy[p], to, job.copy_scale);
        const Snap snap = copy_over_sample(copy, bounds) ? snap_copy(cells, level, f, to, grid_level, copy) : Snap{};
        if (snap.face != kNone) {
          sources.id[f] = grid * lattice_faces + snap.face;
          sources.rotation[f] = snap.rotation;
          sources.copy[f] = copy;
          job.gaussian[f] = job.analysis.grids[grid].gaussian[0][snap.face];  // as random_start gives a pick
        }
        queue.push_back(f);
      }
    }
  }

  // Each face's value as its copy shows it: G_A(k) read at the copy's centroid, by `read`
  // (PlaneField::at, interpolated, or PlaneField::face_at, the whole face under it). Used twice:
  // - at the start of a finer level (interpolated, as the matching reads): the inverse-Laplacian step
  //   (eq. 9) holds the values of the lattice faces the parents' walks reached, which differ where a
  //   patch has drifted, so the query of the level's first pass would describe pixels no copy shows
  //   (flat protocol, granite: NN7r 14.4 from the inverse step's values, 10.4 from the frames');
  // - after the finest level (whole faces): these are the result's face colours, and the interpolated
  //   field averages six faces near a lattice vertex (metrics.evaluate's W1 of the face colours on
  //   granite: 0.022 interpolated, 0.0106 whole, 0.0133 for continuation "unfolded").
  static void values_at_copies(const std::vector<PlaneField>& fields, Rgb (PlaneField::*read)(double, double) const,
                               LevelJob& job) {
    const int32_t lattice_faces = job.lattice_level().face_count();
    const Sources& sources = job.sources;
    tbb::parallel_for(int32_t(0), sources.size(), [&](int32_t f) {
      if (sources.id[f] != kNone)
        job.gaussian[f] = (fields[sources.id[f] / lattice_faces].*read)(sources.copy[f].x, sources.copy[f].y);
    });
  }

  // Per face of the level, the angle of its texel axis (texel_axes.hpp) in its tangent frame, NaN where
  // the axis is missing or nearly normal to the face; empty when no axes are given. The base level's
  // axes come with the options, each finer level's from its parents.
  std::vector<float> texel_axis_angles(const LevelJob& job) {
    if (job.options.base_texel_axes.empty() || continuation_ == Continuation::Lattice) return {};
    const Level& level = job.level();
    axes_ = job.k == 0 ? job.options.base_texel_axes : inherited_texel_axes(level, axes_);
    if (axes_.size() != level.faces.size())
      throw InputError("base_texel_axes needs one axis per base face: " + std::to_string(axes_.size()) + " for " +
                       std::to_string(level.faces.size()));
    std::vector<float> out(level.face_count());
    tbb::parallel_for(int32_t(0), level.face_count(), [&](int32_t f) {
      const FaceFrame frame = face_frame(level, f);
      const double u = dot(axes_[f], frame.t1), v = dot(axes_[f], frame.t2);
      // Within 25 degrees of the normal the projected axis turns fast from face to face: no alignment.
      out[f] = u * u + v * v < 0.18 * dot(axes_[f], axes_[f]) || !(dot(axes_[f], axes_[f]) > 0)
                   ? NAN
                   : float(pmath::atan2(v, u));
    });
    return out;
  }

  std::vector<Vec3> axes_;  // the current level's texel axes
  const SynthesisOptions& options_;
  const Continuation continuation_;
  CoherenceSetOptions set_options_;
};

}  // namespace

std::unique_ptr<LevelSampler> make_coherent_sampler(const SynthesisOptions& options) {
  return std::make_unique<CoherentLevelSampler>(options);
}

}  // namespace surfsynth
