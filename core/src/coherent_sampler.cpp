#include "surfsynth/coherent_sampler.hpp"

#include <algorithm>
#include <limits>

#include "surfsynth/sampler.hpp"

namespace surfsynth {

namespace {

struct Candidate {
  int32_t m = kNone;
  int8_t rotation = 0;
  bool continues = false;
};

// Squared distance of the query at rotation rho to analysis face `face`'s neighbourhood in `values`,
// wildcards left out.
float distance_to(const Query& q, int rho, const Neighbourhoods& n, int32_t face, const FaceColours& values) {
  const float* x = q.rotated[rho].data();
  const float* w = q.weight[rho].data();
  const int32_t* nb = n.of(face);
  float acc = 0;
  for (int e = 0; e < n.size; ++e) {
    const Rgb& a = values[nb[e]];
    const float d0 = x[3 * e] - a[0], d1 = x[3 * e + 1] - a[1], d2 = x[3 * e + 2] - a[2];
    acc += w[3 * e] * (d0 * d0 + d1 * d1 + d2 * d2);
  }
  return acc;
}

}  // namespace

void sample_coherent(const CoherentLevel& level, const std::vector<int32_t>& order, const CoherentOptions& options,
                     FaceColours& gaussian, Sources& sources, FaceColours& laplacian_next, CountPenalty& penalty,
                     Random& random, Progress& progress, const std::string& stage, CoherentStats& stats) {
  const Level& surface = *level.surface;
  const Level& lattice = *level.lattice;
  const Neighbourhoods& sn = *level.surface_neighbourhoods;
  const Neighbourhoods& ln = *level.lattice_neighbourhoods;
  const EligibleFaces& eligible = *level.eligible;
  const CoherenceSets& sets = *level.sets;
  const int32_t lattice_faces = lattice.face_count();
  const int32_t per_grid = eligible.per_grid();
  const int stride = (sn.size * 3 + 7) / 8 * 8;
  const bool has_children = level.laplacian_next[0] != nullptr;
  const std::vector<double>& factor = penalty.factor();
  const int64_t total = int64_t(order.size()) * options.passes;

  Query q;
  std::vector<Candidate> list;
  auto add = [&](int32_t m, int rotation, bool continues) {
    if (m == kNone) return;
    for (Candidate& c : list)
      if (c.m == m && c.rotation == rotation) {
        c.continues = c.continues || continues;
        return;
      }
    list.push_back({m, int8_t(rotation), continues});
  };
  auto candidate_of = [&](int32_t id) { return eligible.candidate(id / lattice_faces, id % lattice_faces); };

  for (int pass = 0; pass < options.passes; ++pass)
    for (size_t t = 0; t < order.size(); ++t) {
      const int32_t i = order[t];
      gather_query(sn, i, gaussian, stride, q);
      list.clear();
      if (sources.id[i] != kNone) add(candidate_of(sources.id[i]), sources.rotation[i], true);
      for (int s = 0; s < 3; ++s)
        for (int c = 0; c < kRingOneCodes; ++c) {
          const Proposal p = coherent_proposal(surface, lattice, sources, i, kSectorEdge[s], sector_code(c));
          if (p.id == kNone) continue;
          const int32_t m = candidate_of(p.id);
          if (m == kNone) continue;
          ++stats.proposals;
          add(m, p.rotation, true);
          const int32_t* member = sets.member(m);
          const int8_t* turn = sets.rotation(m);
          for (int r = 0; r < sets.k; ++r)
            if (member[r] != kNone) add(member[r], (p.rotation + turn[r]) % 3, false);
        }
      for (int r = 0; r < options.random_candidates || list.empty(); ++r)
        add(int32_t(random.below(uint64_t(eligible.count()))), int(random.below(3)), false);

      Choice best;
      best.score = std::numeric_limits<double>::infinity();
      bool continues = false;
      for (const Candidate& c : list) {
        const int grid = c.m / per_grid;
        const float d = distance_to(q, c.rotation, ln, eligible.faces[c.m % per_grid], *level.gaussian[grid]);
        const double start = 1.0 + options.coherence_bias;
        const double score = double(d) * (c.continues ? (options.penalise_continuations ? factor[c.m] : 1.0)
                                                      : factor[c.m] * start);
        const Choice choice{score, c.m, c.rotation};
        if (choice < best) best = choice, continues = c.continues;
      }
      stats.evaluations += int64_t(list.size());
      stats.continued += continues;

      const int grid = best.candidate / per_grid;
      const int32_t f = eligible.faces[best.candidate % per_grid];
      gaussian[i] = (*level.gaussian[grid])[f];
      sources.id[i] = grid * lattice_faces + f;
      sources.rotation[i] = int8_t(best.rotation);
      if (has_children) {
        // Centre to centre, the corner at my vertex v from the corner at its vertex v + rho.
        const auto& mine = surface.children[i];
        const auto& theirs = lattice.children[f];
        const FaceColours& details = *level.laplacian_next[grid];
        laplacian_next[mine[kCentre]] = details[theirs[kCentre]];
        for (int v = 0; v < 3; ++v) laplacian_next[mine[1 + v]] = details[theirs[1 + (v + best.rotation) % 3]];
      }
      penalty.picked(best.candidate);
      progress.report(stage, int64_t(pass) * int64_t(order.size()) + int64_t(t) + 1, total);
    }
}

}  // namespace surfsynth
