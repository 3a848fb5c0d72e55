#include "surfsynth/remesh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <unordered_map>

#include "surfsynth/closest_point.hpp"
#include "surfsynth/errors.hpp"
#include "surfsynth/feature_marks.hpp"
#include "surfsynth/isotropic_remesh.hpp"
#include "surfsynth/mesh_predicates.hpp"
#include "surfsynth/parity_repair.hpp"

namespace surfsynth {
namespace {

double surface_area(const std::vector<Vec3>& p, const std::vector<Triangle>& faces) {
  double a = 0;
  for (const Triangle& t : faces) a += triangle_area(p[t[0]], p[t[1]], p[t[2]]);
  return a;
}

// One 1-to-4 midpoint split (new vertex per edge at its midpoint). Keeps every old valence and gives
// new vertices valence 6 (4 on the boundary): the parity of the mesh, and so a 2-colouring, survives.
// A feature edge's midpoint goes halfway along the input's feature line, and its halves are feature
// edges (`lines` is updated; old vertices keep their numbers, so corners stay).
// Returns, for each new boundary vertex, {new vertex, edge end a, edge end b}.
std::vector<std::array<int32_t, 3>> refine_midpoint(std::vector<Vec3>& positions, std::vector<Triangle>& faces,
                                                    FeatureLines& lines, const ReferenceSurface& reference) {
  std::vector<std::array<int32_t, 3>> boundary_mids;
  std::unordered_map<uint64_t, int32_t> feature_mid;
  for (const Edge& e : lines.edges) feature_mid.emplace(edge_key(e[0], e[1]), kNone);
  Level level;
  level.positions = positions;
  level.faces = faces;
  complete_level(level);
  const int32_t nf = level.face_count();
  std::vector<int32_t> mid(size_t(3) * nf, kNone);
  for (int32_t h = 0; h < 3 * nf; ++h) {
    const int32_t t = level.twins[h / 3][h % 3];
    if (t != kNone && t < h) continue;
    const int32_t va = faces[h / 3][h % 3], vb = faces[h / 3][(h % 3 + 1) % 3];
    const Vec3 a = positions[va], b = positions[vb];
    const auto feature = feature_mid.find(edge_key(va, vb));
    if (feature != feature_mid.end()) {
      positions.push_back(reference.features.midpoint(a, b));
      feature->second = int32_t(positions.size() - 1);
    } else {
      positions.push_back({0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])});
    }
    mid[h] = int32_t(positions.size() - 1);
    if (t != kNone) mid[t] = mid[h];
    else boundary_mids.push_back({mid[h], faces[h / 3][h % 3], faces[h / 3][(h % 3 + 1) % 3]});
  }
  std::vector<Triangle> out;
  out.reserve(size_t(4) * nf);
  for (int32_t f = 0; f < nf; ++f) {
    const Triangle& v = faces[f];
    const int32_t m0 = mid[3 * f], m1 = mid[3 * f + 1], m2 = mid[3 * f + 2];
    out.push_back({m0, m1, m2});
    out.push_back({v[0], m0, m2});
    out.push_back({v[1], m1, m0});
    out.push_back({v[2], m2, m1});
  }
  faces = std::move(out);
  std::vector<Edge> halves;
  halves.reserve(2 * lines.edges.size());
  for (const Edge& e : lines.edges) {
    const int32_t m = feature_mid.at(edge_key(e[0], e[1]));
    if (m == kNone) continue;  // not an edge of the faces (cannot happen for marks taken from them)
    halves.push_back({std::min(e[0], m), std::max(e[0], m)});
    halves.push_back({std::min(e[1], m), std::max(e[1], m)});
  }
  std::sort(halves.begin(), halves.end());
  lines.edges = std::move(halves);
  return boundary_mids;
}

// Refines `steps` times by midpoint splits, each followed by projection and vertex-only smoothing
// (which, with `hold_rims`, leaves rim vertices in place: see tangential_relaxation).
void refine_on_reference(std::vector<Vec3>& positions, std::vector<Triangle>& faces, FeatureLines& lines,
                         int steps, const ReferenceSurface& reference, int relax_iterations, double area_exponent,
                         bool hold_rims = false) {
  for (int k = 0; k < steps; ++k) {
    // Boundary midpoints go halfway along the input boundary curve, not to the chord's closest point
    // (which can coincide with an end on a curved boundary).
    for (const auto& [m, a, b] : refine_midpoint(positions, faces, lines, reference))
      if (!reference.boundary.empty()) positions[m] = reference.arc_midpoint(positions[a], positions[b]);
    SurfaceMesh mesh = to_surface_mesh(positions, faces);
    mark_features(mesh, lines);
    lock_boundary_corners(mesh, 40.0, 2.0 * mean_boundary_edge_length(mesh));
    project_to_reference(mesh, reference);
    for (int it = 0; it < relax_iterations; ++it)
      tangential_relaxation(mesh, reference, 1.0, area_exponent, hold_rims);
    improve_angles(mesh, reference);
    even_areas(mesh, reference, 20, 33.0, hold_rims);
    from_surface_mesh(mesh, positions, faces);
  }
}

int refine_steps_for(const RemeshOptions& o) {
  if (o.refine_steps >= 0) return o.refine_steps;
  // The repair costs defects per odd vertex; repairing a coarser mesh and refining it leaves
  // 4x fewer defects per refinement, as long as the coarse mesh still holds the shape.
  int steps = 0;
  // One step from 1,000 faces (a 250-face coarse mesh), two from 6,000 (375 coarse faces).
  if (o.target_faces >= 1000) steps = 1;
  if (o.target_faces >= 6000) steps = 2;
  return steps;
}

// Has an interior vertex of valence other than 4, 6 or 8 (a repair can leave a 10 where paths cross)?
bool has_other_valences(const MeshStats& s) {
  for (size_t k = 0; k < s.valence_interior.size(); ++k)
    if (s.valence_interior[k] > 0 && k != 4 && k != 6 && k != 8) return true;
  return false;
}

// Ranks the runs of remesh(): a face count off by more than 8% loses, then a colouring wins, then
// the shape (1st-percentile and minimum angle, area spread, regular valences).
double attempt_score(const MeshStats& s, bool parity, bool coloured, double count_error, double distance_rel) {
  double q = coloured ? 100.0 : 0.0;
  if (count_error > 0.08) q -= 1000.0 * count_error;
  // A thin part lost (input farther than 1.5% of the diagonal from the result) costs like 4 degrees
  // of 1st-percentile angle per 1%: repairing a finer mesh keeps it.
  q -= 400.0 * std::max(0.0, distance_rel - 0.015) + (distance_rel > 0.02 ? 25.0 : 0.0);
  // A run that meets every shape floor of a 2-colourable base (min angle 20, 1st percentile 32, area
  // CV 0.25, 70% valence 6 and the rest 4 and 8) beats one that misses any.
  if (coloured)
    q -= 25.0 * ((s.min_angle_deg < 20) + (s.angle_p1_deg < 32) + (s.area_cv > 0.25) + (s.valence6_fraction < 0.7) +
                 has_other_valences(s));
  // Likewise the floors of the plain mode (min angle 30, area CV 0.2, 78% valence 6).
  if (!parity) q -= 25.0 * ((s.min_angle_deg < 30) + (s.area_cv > 0.2) + (s.valence6_fraction < 0.78));
  return q + std::min(s.angle_p1_deg, 40.0) + 0.5 * std::min(s.min_angle_deg, 30.0) - 40.0 * s.area_cv +
         60.0 * s.valence6_fraction;
}

// Largest distance from (up to 20,000 of) the input vertices to the candidate, over `diagonal`:
// the half of the Hausdorff distance that grows when a thin part is lost.
double input_distance(const std::vector<Vec3>& input_points, const RemeshResult& candidate, double diagonal) {
  if (diagonal <= 0) return 0;
  const ClosestPointTree tree(candidate.positions, candidate.faces);
  const size_t stride = std::max<size_t>(1, input_points.size() / 20000);
  double worst = 0;
  int32_t hint = kNone;
  for (size_t i = 0; i < input_points.size(); i += stride) {
    const ClosestHit hit = tree.closest(input_points[i], hint);
    hint = hit.primitive;
    worst = std::max(worst, hit.distance2);
  }
  return std::sqrt(worst) / diagonal;
}

// The first face of no area (input validation's test), or -1.
int64_t first_degenerate(const RemeshResult& r) {
  for (size_t f = 0; f < r.faces.size(); ++f) {
    const Triangle& t = r.faces[f];
    if (degenerate_triangle(r.positions[t[0]], r.positions[t[1]], r.positions[t[2]])) return int64_t(f);
  }
  return -1;
}

// A run that needs no further tries.
bool good_enough(const MeshStats& s, bool coloured, double count_error, double distance_rel) {
  return coloured && count_error <= 0.05 && distance_rel <= 0.015 && s.angle_p1_deg >= 34 && s.min_angle_deg >= 22 &&
         s.area_cv <= 0.22 && !has_other_valences(s);
}

// The shape floors a 2-colourable base must meet (away from feature lines, where they are measured).
bool misses_shape_floor(const MeshStats& s) {
  return s.min_angle_deg < 20 || s.angle_p1_deg < 32 || s.area_cv > 0.25 || s.valence6_fraction < 0.7;
}

// The same for mode "off" (plain isotropic): the targets with a margin.
bool good_enough_isotropic(const MeshStats& s, double count_error, double distance_rel) {
  return count_error <= 0.03 && distance_rel <= 0.015 && s.valence6_fraction >= 0.8 && s.min_angle_deg >= 32 &&
         s.area_cv <= 0.18;
}

void check_options(const RemeshOptions& o) {
  if (o.target_faces < 4) throw InputError("target_faces must be at least 4, got " + std::to_string(o.target_faces));
  if (o.target_faces > 50'000'000)
    throw InputError("target_faces must be at most 50000000, got " + std::to_string(o.target_faces));
  if (o.two_colourable != "auto" && o.two_colourable != "off")
    throw InputError("two_colourable must be \"auto\" or \"off\", got \"" + o.two_colourable + "\"");
  if (o.iterations < 1 || o.iterations > 1000)
    throw InputError("iterations must be in 1..1000, got " + std::to_string(o.iterations));
  if (o.relax_iterations < 0 || o.relax_iterations > 10000)
    throw InputError("relax_iterations must be in 0..10000, got " + std::to_string(o.relax_iterations));
  if (o.fit_iterations < 0 || o.fit_iterations > 1000)
    throw InputError("fit_iterations must be in 0..1000, got " + std::to_string(o.fit_iterations));
  if (o.feature_attempts < 0 || o.feature_attempts > 32)
    throw InputError("feature_attempts must be in 0..32, got " + std::to_string(o.feature_attempts));
  if (o.attempts < 1 || o.attempts > 32)
    throw InputError("attempts must be in 1..32, got " + std::to_string(o.attempts));
  if (o.refine_steps < -1 || o.refine_steps > 4)
    throw InputError("refine_steps must be in -1..4, got " + std::to_string(o.refine_steps));
  if (!(o.parity_weight >= 0 && o.parity_weight < 1e6))
    throw InputError("parity_weight must be in [0, 1e6)");
}

// The edge length of equilateral triangles that cover `area` with `faces` faces.
double uniform_edge_length(double area, double faces) { return std::sqrt(4.0 * area / (std::sqrt(3.0) * faces)); }

// The isotropic stage: edge length steered so that the face count lands on `goal`.
void isotropic_stage(SurfaceMesh& mesh, const ReferenceSurface& reference, double area, double goal,
                     bool parity, uint64_t seed, const RemeshOptions& o) {
  double length = uniform_edge_length(area, goal);
  // Never let a mesh the operators cannot tame grow without bound: fail with a clear message.
  const int64_t max_faces = int64_t(64.0 * goal + 1e5);
  auto check_growth = [&] {
    if (int64_t(mesh.n_faces()) > max_faces)
      throw InputError("remeshing did not converge on this mesh (" + std::to_string(mesh.n_faces()) +
                       " faces for a target of " + std::to_string(int64_t(goal)) +
                       "): check for overlapping or duplicated boundaries, or needle-thin parts");
  };
  for (int it = 0; it < o.iterations; ++it) {
    split_long_edges(mesh, 4.0 / 3.0 * length, &reference, max_faces);
    check_growth();
    // A collapse may move the surface by a fifth of the shortest edge it keeps. Unbounded, the first
    // pass from a dense input shaved off spot's horn tips and the floor of camelhead's mouth (a slit
    // 0.4% of the diagonal wide and 6% deep); at 8,000 faces in "auto", spot went 2.4 -> 1.0% Hausdorff
    // and the bunny 1.9 -> 1.2% (seed 0).
    const double low = 4.0 / 5.0 * length;
    collapse_short_edges(mesh, low, 4.0 / 3.0 * length, &reference, 0.2 * low);
    mesh.garbage_collection();
    // The lookahead flips leave valence 4/8 pairs that the parity repair handles badly (measured:
    // failed repairs on the sphere), so the parity mode uses plain flips.
    equalize_valences(mesh, parity ? o.parity_weight : 0.0, mix_seed(seed * 1000003 + it), 4,
                      o.valence_lookahead && !parity);
    // Sliver flips ignore parity; in "auto" on a closed surface they cost more in the repair than
    // they gain (measured on the sphere), while along boundaries they are needed.
    // So are they along feature lines: three vertices of a curved line make a face thinner than the
    // line's turning angle (4 degrees on a 48-segment circle) that no vertex move repairs.
    if (!parity || reference.has_boundary() || !reference.features.empty()) remove_slivers(mesh);
    tangential_relaxation(mesh, reference, 1.0, 1.0, true);
    if (it + 2 < o.iterations) length *= std::clamp(std::sqrt(double(mesh.n_faces()) / goal), 0.8, 1.25);
    check_growth();
  }
  for (int it = 0; it < 3; ++it) tangential_relaxation(mesh, reference, 1.0, 1.0, true);
  if (!parity || reference.has_boundary() || !reference.features.empty()) remove_slivers(mesh);
}

// The faces of a run with no corner on a feature line (touching: false) or with one (true).
std::vector<Triangle> faces_by_features(const RemeshResult& run, bool touching) {
  std::vector<uint8_t> on_line(run.positions.size(), 0);
  for (const Edge& e : run.features.edges) on_line[e[0]] = on_line[e[1]] = 1;
  std::vector<Triangle> out;
  for (const Triangle& t : run.faces)
    if (bool(on_line[t[0]] || on_line[t[1]] || on_line[t[2]]) == touching) out.push_back(t);
  return out;
}

// What the score of a run is made of.
struct Assessed {
  MeshStats stats;
  MeshStats shape;         // of the faces away from feature lines (all faces without features)
  double count_error = 0;  // |faces / target - 1|
  double distance = 0;     // input_distance
  double score = 0;        // attempt_score; lowest possible with a face of no area (never kept)
};

Assessed assess_run(const RemeshResult& run, const std::vector<Vec3>& input_points, bool parity, double target,
                    double diagonal) {
  Assessed a;
  a.stats = mesh_stats(run.positions, run.faces);
  const std::vector<Triangle> away = run.features.empty() ? std::vector<Triangle>{} : faces_by_features(run, false);
  a.shape = away.empty() ? a.stats : mesh_stats(run.positions, away);
  a.count_error = std::abs(double(run.faces.size()) / target - 1.0);
  a.distance = input_distance(input_points, run, diagonal);
  a.score = first_degenerate(run) >= 0
                ? -std::numeric_limits<double>::max()
                : attempt_score(a.shape, parity, !run.colours.empty(), a.count_error, a.distance);
  return a;
}

// A run of remesh() with its score, and once finished (finish_run) the finished run and its assessment.
struct Scored {
  RemeshResult run;
  double score = 0;
  std::optional<std::pair<RemeshResult, Assessed>> finished;
};

// How many of the best runs are finished and scored again.
constexpr size_t kFinishedRuns = 3;

// Keeps the `most` best-scored runs, best first (an earlier run wins a tie).
void keep_best(std::vector<Scored>& kept, Scored&& next, size_t most) {
  const auto at = std::upper_bound(kept.begin(), kept.end(), next.score,
                                   [](double score, const Scored& k) { return score > k.score; });
  if (size_t(at - kept.begin()) >= most) return;
  kept.insert(at, std::move(next));
  if (kept.size() > most) kept.pop_back();
}

// The finishing pass: pulls the run into thin parts the uniform edge length skipped, then repairs
// angles and areas. Vertex moves only, so any colouring stays valid.
void finish_run(RemeshResult& run, const std::vector<Vec3>& input_points, const ReferenceSurface& reference,
                bool parity, const RemeshOptions& o) {
  if (o.fit_iterations <= 0) return;
  SurfaceMesh mesh = to_surface_mesh(run.positions, run.faces);
  mark_features(mesh, run.features);
  const double mean_edge = mean_edge_length(mesh);
  lock_boundary_corners(mesh, 40.0, 2.0 * mean_edge);
  // The plain isotropic mode keeps its 30-degree target; after a repair 22 is the useful floor.
  // A base refined twice from its repaired mesh misses more (horn tips): three times the rounds.
  const int rounds = o.fit_iterations * (parity && run.stats.refine_steps >= 2 ? 3 : 1);
  fit_missed_features(mesh, input_points, reference, 0.3 * mean_edge, rounds, parity ? 22.0 : 30.0);
  // Without a colouring to keep, flips may still fix the odd thin face (a boundary ear).
  if (run.colours.empty()) remove_slivers(mesh, 30.0);
  // The plain mode has area slack to spend on its 30-degree floor.
  improve_angles(mesh, reference, 35.0, 8, parity ? 25.0 : 35.0);
  // The angle repair's moves uneven the areas; a 2-colourable base has less slack there. The plain
  // mode keeps its higher angles instead.
  if (parity) even_areas(mesh, reference, 20, 33.0, run.stats.held_rims);
  shape_near_lines(mesh, reference);
  RemeshResult fitted;
  from_surface_mesh(mesh, fitted.positions, fitted.faces);
  // The fit only moves vertices to make things better; should it ever flatten a face, keep the run.
  if (first_degenerate(fitted) < 0 && (fitted.faces.size() == run.faces.size() || run.colours.empty())) {
    run.positions = std::move(fitted.positions);
    run.faces = std::move(fitted.faces);
    run.features = marked_features(mesh);
  }
}

// Input corners that are corners of the result at the same place (corners are locked, so exactly).
int64_t corners_kept(const std::vector<Vec3>& input_positions, const FeatureLines& input_lines,
                     const RemeshResult& result) {
  std::set<Vec3> at;
  for (int32_t c : result.features.corners) at.insert(result.positions[c]);
  int64_t kept = 0;
  for (int32_t c : input_lines.corners) kept += at.count(input_positions[c]) > 0;
  return kept;
}

// remesh() with the caller's feature edges already in the input's vertex numbers.
RemeshResult remesh_with_features(const InputMesh& input, const RemeshOptions& o, const std::vector<Edge>& given) {
  const auto start = std::chrono::steady_clock::now();
  check_options(o);
  SURFSYNTH_CHECK(!input.faces.empty(), "remesh of an empty mesh");
  const bool parity = o.two_colourable == "auto";
  FeatureOptions feature_options;
  feature_options.mode = o.features;
  feature_options.angle_deg = o.feature_angle;
  const double area = surface_area(input.positions, input.faces);
  const FeatureLines lines = find_feature_lines(input.positions, input.faces, feature_options, given,
                                                kMinLineEdges * uniform_edge_length(area, double(o.target_faces)));
  const ReferenceSurface reference(input.positions, input.faces, lines);
  const double target = double(o.target_faces);
  const double diagonal = bbox_diagonal(input.positions);

  RemeshResult result;
  result.notes = input.notes;
  result.stats.input = mesh_topology(input.positions, input.faces);
  // Several seeded runs (`attempts`, 6 in mode "off"): the repair adds (or removes) faces, so the
  // next run aims the isotropic stage at the target minus what the repair changed last time. The
  // three best-scored runs (face count, colouring, shape, lost thin parts) are finished and the best as
  // finished is returned; one that meets the targets with a margin ends the search.
  // With refinement, odd attempts try one refinement step fewer (a finer repaired mesh keeps thin
  // features and small holes better); the score decides.
  const int most_steps = parity ? refine_steps_for(o) : 0;
  double goals[8];
  for (double& g : goals) g = target;
  std::vector<std::string> attempt_notes;
  std::vector<Scored> kept;
  double best_error = std::numeric_limits<double>::infinity();
  double best_score = -std::numeric_limits<double>::infinity();
  bool best_good = false;
  const int attempts = parity ? o.attempts : 6;
  // A best run still off the face count by more than 8% earns up to as many runs again.
  // A best run that lost a thin part (input farther than 1.5% of the diagonal from it) earns more
  // runs whose smoothing after the repair holds rim vertices (a slit's floor, a lip, a tip) where they
  // are; the score still decides, so such a run only replaces one it beats.
  double best_distance = 0;
  int feature_runs = 0;
  auto wants_feature_run = [&] { return parity && feature_runs < o.feature_attempts && best_distance > 0.015; };
  // On higher genus a repaired mesh with all valences even can still have an odd non-contractible dual
  // cycle; whether it has depends on the run, so a run that found none earns up to as many runs again.
  bool coloured_once = false, odd_cycle_seen = false;
  auto wants_colour_run = [&] { return parity && !coloured_once && odd_cycle_seen; };
  // Feature lines pin vertices and so spread the runs' shapes more: while the best run, finished (the
  // finishing mends most of what a run misses beside the lines: shape_near_lines), misses a shape
  // floor of a 2-colourable base away from the lines, more runs follow, up to four times as many in
  // all (measured on the bevelled cube at 2,000 faces, seed 2: area CV 0.31 after 12 runs, 0.25 after
  // 24). The finished check runs once per best run, and only once the plain runs are spent.
  auto finished = [&](Scored& k) -> const std::pair<RemeshResult, Assessed>& {
    if (!k.finished) {
      RemeshResult run = k.run;
      finish_run(run, input.positions, reference, parity, o);
      Assessed a = assess_run(run, input.positions, parity, target, diagonal);
      k.finished.emplace(std::move(run), std::move(a));
    }
    return *k.finished;
  };
  bool best_misses_floor = false;
  double floor_checked_score = std::numeric_limits<double>::quiet_NaN();
  bool finished_misses_floor = true;
  auto wants_shape_run = [&] {
    if (!parity || lines.empty() || !best_misses_floor || kept.empty()) return false;
    if (!(kept.front().score == floor_checked_score)) {
      floor_checked_score = kept.front().score;
      const auto& [run, a] = finished(kept.front());
      finished_misses_floor = run.colours.empty() || misses_shape_floor(a.shape);
    }
    return finished_misses_floor;
  };
  for (int attempt = 0;
       attempt < attempts ||
       (attempt < 2 * attempts && (best_error > 0.08 || wants_colour_run())) ||
       (attempt >= attempts && attempt < 4 * attempts && wants_shape_run()) ||
                        wants_feature_run();
       ++attempt) {
    const bool hold_rims = attempt >= attempts && wants_feature_run();
    feature_runs += hold_rims;
    const int steps = most_steps > 0 && (attempt & 1) && o.refine_steps < 0 ? most_steps - 1 : most_steps;
    const double scale = std::pow(4.0, steps);  // faces of the result per face of the repaired mesh
    double& goal = goals[steps];
    std::vector<std::string> notes;
    SurfaceMesh mesh = to_surface_mesh(input.positions, input.faces);
    mark_features(mesh, lines);
    const double coarse_length = uniform_edge_length(area, goal / scale);
    lock_boundary_corners(mesh, 40.0, 0.5 * coarse_length);
    const uint64_t seed = attempt == 0 ? o.seed : mix_seed(o.seed + 7777 * uint64_t(attempt));
    isotropic_stage(mesh, reference, area, goal / scale, parity, seed, o);
    RemeshResult candidate;
    from_surface_mesh(mesh, candidate.positions, candidate.faces);
    candidate.features = marked_features(mesh);
    const double iso_faces_count = double(candidate.faces.size()) * scale;
    double repaired_faces_count = iso_faces_count;
    if (parity) {
      std::vector<Vec3> iso_positions = candidate.positions;
      std::vector<Triangle> iso_faces = candidate.faces;
      FeatureLines iso_features = candidate.features;
      const ParityRepairReport rep = repair_parity(mesh, reference, seed);
      candidate.stats.odd_nodes_before_repair = rep.odd_nodes_before;
      candidate.stats.repair_splits = rep.splits;
      candidate.stats.repair_collapses = rep.collapses + rep.unsplits;
      candidate.stats.repair_double_flips = rep.double_flips;
      // Areas are evened out here, on the coarse mesh, where a round is cheap and a round's reach
      // (one ring) is a larger part of the surface; refinement keeps the area ratios.
      const int coarse_rounds = o.relax_iterations * (steps > 0 ? 4 : 1);
      for (int it = 0; it < coarse_rounds; ++it)
        tangential_relaxation(mesh, reference, 1.0, o.relax_area_exponent, hold_rims);
      improve_angles(mesh, reference);
      Level level;
      from_surface_mesh(mesh, level.positions, level.faces);
      FeatureLines level_features = marked_features(mesh);
      refine_on_reference(level.positions, level.faces, level_features, steps, reference, o.relax_iterations,
                          o.relax_area_exponent, hold_rims);
      complete_level(level);
      repaired_faces_count = double(level.faces.size());
      const bool coloured = rep.odd_nodes_after == 0 && colour_by_bfs(level);
      coloured_once |= coloured;
      odd_cycle_seen |= rep.odd_nodes_after == 0 && !coloured;
      if (coloured) {
        candidate.positions = std::move(level.positions);
        candidate.faces = std::move(level.faces);
        candidate.colours = std::move(level.colours);
        candidate.features = std::move(level_features);
      } else {
        // Keep the better-shaped isotropic mesh (refined like the repaired one would have been);
        // the colouring-free ("centre") mode works on it.
        notes.push_back(rep.odd_nodes_after == 0
                            ? "not 2-colourable: all valences are even but a non-contractible dual cycle is odd "
                              "(genus " + std::to_string(result.stats.input.genus) +
                                  "); returned the isotropic mesh without colours"
                            : "not 2-colourable: the parity repair left " + std::to_string(rep.odd_nodes_after) +
                                  " odd nodes; returned the isotropic mesh without colours");
        refine_on_reference(iso_positions, iso_faces, iso_features, steps, reference, o.relax_iterations, 1.0);
        candidate.positions = std::move(iso_positions);
        candidate.faces = std::move(iso_faces);
        candidate.features = std::move(iso_features);
      }
    }
    // A run with a face of no area is never kept (another seed usually has none).
    const Assessed a = assess_run(candidate, input.positions, parity, target, diagonal);
    if (a.score > best_score) {
      best_score = a.score;
      best_error = a.count_error;
      best_distance = a.distance;
      best_misses_floor = candidate.colours.empty() || misses_shape_floor(a.shape);
      best_good = parity ? good_enough(a.shape, !candidate.colours.empty(), a.count_error, a.distance)
                         : good_enough_isotropic(a.shape, a.count_error, a.distance);
    }
    // The best few runs by this score are finished below and scored again as finished.
    candidate.stats.refine_steps = steps;
    candidate.stats.held_rims = hold_rims;
    candidate.notes = std::move(notes);
    keep_best(kept, Scored{std::move(candidate), a.score}, kFinishedRuns);
    result.stats.attempts = attempt + 1;
    if (best_good) break;
    // Aim the isotropic stage so that isotropic faces + repair change = target, correcting for
    // how far the isotropic stage itself missed its goal.
    const double repair_change = repaired_faces_count - iso_faces_count;
    const double iso_miss = iso_faces_count / goal;
    goal = std::clamp((target - repair_change) / iso_miss, 0.25 * target, 4.0 * target);
  }
  // The finishing pass moves each run differently (how much the fit recovers, what the angle repair
  // costs): the kept runs are finished and the best as finished is returned.
  double best_finished = -std::numeric_limits<double>::infinity();
  for (Scored& k : kept) {
    finished(k);  // the best run may have been finished already for the floor check
    auto& [run, a] = *k.finished;
    if (&k != &kept.front() && !(a.score > best_finished)) continue;
    best_finished = a.score;
    result.stats.smooth_min_angle_deg = a.shape.min_angle_deg;
    result.stats.smooth_angle_p1_deg = a.shape.angle_p1_deg;
    result.stats.smooth_area_cv = a.shape.area_cv;
    result.stats.output = std::move(a.stats);
    result.positions = std::move(run.positions);
    result.faces = std::move(run.faces);
    result.colours = std::move(run.colours);
    result.features = std::move(run.features);
    result.stats.odd_nodes_before_repair = run.stats.odd_nodes_before_repair;
    result.stats.repair_splits = run.stats.repair_splits;
    result.stats.repair_collapses = run.stats.repair_collapses;
    result.stats.repair_double_flips = run.stats.repair_double_flips;
    result.stats.refine_steps = run.stats.refine_steps;
    result.stats.held_rims = run.stats.held_rims;
    attempt_notes = std::move(run.notes);
  }
  // A folded or self-overlapping input can bring two parts of the result onto each other; a face of no
  // area would break the subdivision's invariants downstream (fuzzing finding C): the same test as the
  // input's validation, so the result meets what the input had to.
  if (const int64_t f = first_degenerate(result); f >= 0) {
    const Vec3& a = result.positions[result.faces[f][0]];
    throw InputError("remeshing produced a face of no area near (" + std::to_string(a[0]) + ", " +
                     std::to_string(a[1]) + ", " + std::to_string(a[2]) +
                     "): the input folds or overlaps itself there (remove the overlap, or try another seed or "
                     "base_faces)");
  }
  result.notes.insert(result.notes.end(), attempt_notes.begin(), attempt_notes.end());
  result.stats.two_colourable = !result.colours.empty();
  result.stats.feature_edges_in = int64_t(lines.edges.size());
  result.stats.corners_in = int64_t(lines.corners.size());
  result.stats.feature_edges_out = int64_t(result.features.edges.size());
  result.stats.corners_out = corners_kept(input.positions, lines, result);
  if (!result.features.empty()) {
    const MeshStats at = mesh_stats(result.positions, faces_by_features(result, true));
    result.stats.feature_min_angle_deg = at.min_angle_deg;
    result.stats.feature_angle_p1_deg = at.angle_p1_deg;
  }
  if (result.stats.corners_out < result.stats.corners_in)
    result.notes.push_back("feature corners: " + std::to_string(result.stats.corners_in - result.stats.corners_out) +
                           " of " + std::to_string(result.stats.corners_in) + " not kept");
  const Topology& ti = result.stats.input;
  const Topology& to = result.stats.output.topology;
  if (ti.components != to.components || ti.genus != to.genus || ti.boundary_loops != to.boundary_loops)
    result.notes.push_back("topology changed: components/genus/loops " + std::to_string(ti.components) + "/" +
                           std::to_string(ti.genus) + "/" + std::to_string(ti.boundary_loops) + " -> " +
                           std::to_string(to.components) + "/" + std::to_string(to.genus) + "/" +
                           std::to_string(to.boundary_loops));
  if (o.measure_distance) {
    const SurfaceDistance d = surface_distance(input.positions, input.faces, result.positions, result.faces);
    result.stats.hausdorff_rel = diagonal > 0 ? d.max / diagonal : 0.0;
    result.stats.hausdorff_mean_rel = diagonal > 0 ? d.mean / diagonal : 0.0;
    result.stats.hausdorff_at = d.max_at;
    // A part thinner than the base's edges (a slit, a horn tip) or a sharp corner is smoothed over; say
    // where, so that the user can decide (more base faces keep it; so does the plain mode, which
    // repairs nothing).
    if (result.stats.hausdorff_rel > kLostDetail) {
      const Vec3& p = d.max_at;
      char text[320];
      std::snprintf(text, sizeof text,
                    "lost detail: the base is %.1f%% of the bounding-box diagonal away from the input near "
                    "(%.4g, %.4g, %.4g) (a part thinner than its edges, or a sharp corner); more base faces keep it%s",
                    100.0 * result.stats.hausdorff_rel, p[0], p[1], p[2],
                    parity ? " (so does two_colourable=\"off\", at the price of the colouring)" : "");
      result.notes.push_back(text);
    }
  } else {
    result.stats.hausdorff_rel = result.stats.hausdorff_mean_rel = -1;
  }
  result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}


// Checks the caller's feature edges against their own arrays: indices in range, an edge of some face.
void check_feature_edges(const std::vector<Edge>& edges, size_t vertex_count, const std::vector<Triangle>& faces) {
  if (edges.empty()) return;
  std::set<uint64_t> face_edges;
  for (const Triangle& t : faces)
    for (int e = 0; e < 3; ++e) face_edges.insert(edge_key(t[e], t[(e + 1) % 3]));
  for (size_t i = 0; i < edges.size(); ++i) {
    const Edge& e = edges[i];
    const std::string name =
        "feature_edges[" + std::to_string(i) + "] = (" + std::to_string(e[0]) + ", " + std::to_string(e[1]) + ")";
    for (int32_t v : e)
      if (v < 0 || size_t(v) >= vertex_count)
        throw InputError(name + ": vertex " + std::to_string(v) + " is outside 0.." + std::to_string(vertex_count - 1));
    if (!face_edges.count(edge_key(e[0], e[1])))
      throw InputError(name + " is not an edge of any face (give pairs of vertices that share a face edge)");
  }
}

// The caller's feature edges in the numbers of `input` (welded vertices followed; a split vertex's
// edge marks every copy).
std::vector<Edge> edges_in_input(const std::vector<Edge>& edges, const InputMesh& input) {
  if (edges.empty()) return {};
  auto welded = [&](int32_t v) { return input.welded_into.empty() ? v : input.welded_into[v]; };
  std::set<uint64_t> wanted;
  for (const Edge& e : edges) wanted.insert(edge_key(welded(e[0]), welded(e[1])));
  std::vector<Edge> out;
  for (const Triangle& t : input.faces)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = t[k], b = t[(k + 1) % 3];
      if (a < b && wanted.count(edge_key(input.input_vertex[a], input.input_vertex[b]))) out.push_back({a, b});
      if (a > b && wanted.count(edge_key(input.input_vertex[a], input.input_vertex[b]))) out.push_back({b, a});
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

RemeshResult remesh(const InputMesh& input, const RemeshOptions& options) {
  check_feature_edges(options.feature_edges, input.positions.size(), input.faces);
  return remesh_with_features(input, options, options.feature_edges);
}

RemeshResult remesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                    const RemeshOptions& options) {
  check_options(options);
  check_feature_edges(options.feature_edges, vertices.size(), faces);
  if (!options.repair) {
    const InputMesh input = validate_mesh(vertices, faces);
    return remesh_with_features(input, options, edges_in_input(options.feature_edges, input));
  }
  MeshRepairs repairs;
  const InputMesh input = repair_and_validate(vertices, faces, &repairs);
  RemeshResult result = remesh_with_features(input, options, edges_in_input(options.feature_edges, input));
  result.stats.repairs = repairs;
  return result;
}

}  // namespace surfsynth
