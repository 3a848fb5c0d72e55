#include "surfsynth/remesh/remesh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <unordered_map>

#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/remesh/feature_marks.hpp"
#include "surfsynth/remesh/isotropic_remesh.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/remesh/mesh_predicates.hpp"
#include "surfsynth/remesh/parity_repair.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {
namespace {

// Tuning of the runs (docs/design.md, remeshing calibration), each with why it has its value.
constexpr int kPlainAttempts = 6;           // mode "off" has no repair to vary: a fixed count of runs
constexpr double kCountSlack = 0.08;        // the count is met within a few percent: further off loses
constexpr double kThinLoss = 0.015;         // input this far (x diagonal) from a run: a thin part lost
constexpr double kGoalLow = 0.25, kGoalHigh = 4.0;  // x target: one odd run cannot throw the next far off
constexpr uint64_t kLineSliverSeedStride = 104729;  // the repair after a line-sliver flip: new tie-breaks
constexpr uint64_t kAttemptSeedStride = 7777;  // run k > 0: mix_seed(seed + this * k): seeds of neighbouring runs far apart
constexpr int kCoarsePasses = 6;            // "auto": coarse stage and repair at most this often per run
constexpr double kCoarseCountSlack = 0.04;  // ... until the refined count is predicted within this
constexpr int kParityRunFactor = 2;         // an off count or an odd dual cycle earns as many runs again
constexpr int kShapeRunFactor = 4;          // 24 runs reached the floors on the bevelled cube (AttemptPolicy)
constexpr int kCoarseRelaxFactor = 4;       // rounds on a mesh yet to be refined are cheap: 4 x as many
constexpr size_t kDistanceSamples = 20000;  // input vertices measured per run: bounded cost, finds a lost tip
// Boundary corners (turning by more than kCornerTurnAngle, as on feature lines) stay locked through
// every stage. The window their turn is measured over: in target edges on the input (whose own edges
// can be any length), in the mesh's own edges once remeshed.
constexpr double kInputCornerWindow = 0.5;
constexpr double kMeshCornerWindow = 2.0;
// even_areas' defaults (its header says why 33 degrees), spelled out where rims are held.
constexpr int kEvenAreaRounds = 20;
constexpr double kEvenAreaFloorDeg = 33.0;
// Relaxation moves the whole way to its neighbours' weighted mean; in the isotropic stage the weights
// are their areas (exponent 1), which evens the areas out.
constexpr double kRelaxStep = 1.0, kAreaWeights = 1.0;

// Shape floors: smallest and 1st-percentile angle (degrees), largest area CV, least valence-6 share.
// A floor that does not apply is set so that every mesh meets it.
struct ShapeFloors {
  double min_angle, angle_p1, area_cv, valence6;
};
constexpr double kAny = std::numeric_limits<double>::infinity();
// A 2-colourable base's floors (70% valence 6, the rest 4 and 8), and the plain mode's, which has no
// parity to keep and so higher ones.
constexpr ShapeFloors kTwoColourableFloors{20, 32, 0.25, 0.7};
constexpr ShapeFloors kPlainFloors{30, -kAny, 0.2, 0.78};
// A run that meets these, within kTwoColourableCountGood / kPlainCountGood of the face count and with no
// thin part lost, ends the search. For a 2-colourable base they are its floors: since the repair
// colours every run (dual_cycles.hpp), further runs only buy shape beyond the floors, at a run each
// (bob at 30,000 faces: 6 runs for a smallest angle of 24 instead of 28).
constexpr ShapeFloors kTwoColourableGood = kTwoColourableFloors;
constexpr ShapeFloors kPlainGood{32, -kAny, 0.18, 0.8};
constexpr double kTwoColourableCountGood = 0.05, kPlainCountGood = 0.03;
// attempt_score's weights, in degrees of 1st-percentile angle: a colouring earns 100, a missed
// floor costs 25, a face count past kCountSlack 10 per 1%, a lost thin part 4 per 1% of the diagonal;
// the shape terms are capped where the floors are met with room.
constexpr double kTwoColourableBonus = 100.0, kFloorPenalty = 25.0, kCountPenalty = 1000.0, kThinPenalty = 400.0;
constexpr double kP1Cap = 40.0, kMinAngleWeight = 0.5, kMinAngleCap = 30.0, kAreaCvWeight = 40.0,
                 kValence6Weight = 60.0;

int floors_missed(const MeshStats& s, const ShapeFloors& f) {
  return (s.min_angle_deg < f.min_angle) + (s.angle_p1_deg < f.angle_p1) + (s.area_cv > f.area_cv) +
         (s.valence6_fraction < f.valence6);
}

bool meets_floors(const MeshStats& s, const ShapeFloors& f) {
  return s.min_angle_deg >= f.min_angle && s.angle_p1_deg >= f.angle_p1 && s.area_cv <= f.area_cv &&
         s.valence6_fraction >= f.valence6;
}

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
    lock_boundary_corners(mesh, kCornerTurnAngle, kMeshCornerWindow * mean_boundary_edge_length(mesh));
    project_to_reference(mesh, reference);
    for (int it = 0; it < relax_iterations; ++it)
      tangential_relaxation(mesh, reference, kRelaxStep, area_exponent, hold_rims);
    improve_angles(mesh, reference);
    even_areas(mesh, reference, kEvenAreaRounds, kEvenAreaFloorDeg, hold_rims);
    from_surface_mesh(mesh, positions, faces);
  }
}

// One refinement step from 1,000 faces (a 250-face coarse mesh), two from 6,000 (375 coarse faces),
// three from 40,000 (625). With two, a coarse mesh of 8,000 faces kept vertices of valence 10 to 16
// where the odd-cycle strips crossed (seed 0 at 130,000 faces: bob 149 of them, smallest angle 15.3,
// area CV 0.38; spot 95, 18.1, 0.30); with three, 17, 21.5, 0.27 and 30, 24.0, 0.28, in 0.7x the time,
// the same Hausdorff distance, and better at 60,000 too (spot 10.9 -> 25.1 degrees).
constexpr int64_t kOneStepFaces = 1000, kTwoStepFaces = 6000, kThreeStepFaces = 40000;

int refine_steps_for(const RemeshOptions& o) {
  if (o.refine_steps >= 0) return o.refine_steps;
  // The repair costs defects per odd vertex; repairing a coarser mesh and refining it leaves
  // 4x fewer defects per refinement, as long as the coarse mesh still holds the shape.
  int steps = 0;
  if (o.target_faces >= kOneStepFaces) steps = 1;
  if (o.target_faces >= kTwoStepFaces) steps = 2;
  if (o.target_faces >= kThreeStepFaces) steps = 3;
  return steps;
}

// From this many target faces on, mode "auto" ends with the first coloured run within kCountSlack of
// the face count that lost no thin part, whether or not it scores best: a run there costs as much as
// several whole "off" remeshes, and more runs bought next to nothing (spot at 30,000 faces: six runs,
// smallest angle 24.9 and area CV 0.27, against 25.1 and 0.28 for the first; 37 s against 5.5 s; the
// regular sphere made five runs for counts 5.1% and then 0.8% off). Below it a run costs a second or
// less and the search still buys the floors.
constexpr double kShapeSearchFaces = 20000;

// Too many interior vertices of valence other than 4, 6 or 8? A repair leaves a few 10s and 12s where
// strips or repair paths cross (spot at 30,000 faces: 22 of 15,000 vertices on every seed, so that
// demanding none made every call spend all its runs for nothing); from kShapeSearchFaces on, beyond
// this share they mark a repair that went astray. Below it, where runs are cheap, none are allowed
// (allowing them there, camelhead at 8,000 faces, seed 2, kept a run with two vertices of valence 14
// and a smallest angle of 14.8 degrees).
constexpr double kOtherValenceShare = 0.005;
bool has_other_valences(const MeshStats& s, double target) {
  const double share = target >= kShapeSearchFaces ? kOtherValenceShare : 0.0;
  int64_t other = 0, all = 0;
  for (size_t k = 0; k < s.valence_interior.size(); ++k) {
    all += s.valence_interior[k];
    if (k != 4 && k != 6 && k != 8) other += s.valence_interior[k];
  }
  return other > share * double(all);
}

// Ranks the runs of remesh(): a face count off by more than 8% loses, then a colouring wins, then
// the shape (1st-percentile and minimum angle, area spread, regular valences).
double attempt_score(const MeshStats& s, bool want_parity, bool has_parity, double count_error, double distance_rel,
                     double target) {
  double q = has_parity ? kTwoColourableBonus : 0.0;
  if (count_error > kCountSlack) q -= kCountPenalty * count_error;
  // A thin part lost (input farther than 1.5% of the diagonal from the result) costs like 4 degrees
  // of 1st-percentile angle per 1%: repairing a finer mesh keeps it.
  q -= kThinPenalty * std::max(0.0, distance_rel - kThinLoss) + (distance_rel > kLostDetail ? kFloorPenalty : 0.0);
  // A run that meets every shape floor of a 2-colourable base (and has only valences 4, 6 and 8)
  // beats one that misses any; likewise in the plain mode.
  if (has_parity) q -= kFloorPenalty * (floors_missed(s, kTwoColourableFloors) + has_other_valences(s, target));
  if (!want_parity) q -= kFloorPenalty * floors_missed(s, kPlainFloors);
  return q + std::min(s.angle_p1_deg, kP1Cap) + kMinAngleWeight * std::min(s.min_angle_deg, kMinAngleCap) -
         kAreaCvWeight * s.area_cv + kValence6Weight * s.valence6_fraction;
}

// Largest distance from (up to 20,000 of) the input vertices to the candidate, over `diagonal`:
// the half of the Hausdorff distance that grows when a thin part is lost.
double input_distance(const std::vector<Vec3>& input_points, const RemeshResult& candidate, double diagonal) {
  if (diagonal <= 0) return 0;
  const ClosestPointTree tree(candidate.positions, candidate.faces);
  const size_t stride = std::max<size_t>(1, input_points.size() / kDistanceSamples);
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

// A run that needs no further tries: a colouring, the face count and the floors with a margin.
bool good_enough(const MeshStats& s, bool has_parity, double count_error, double distance_rel, double target) {
  return has_parity && count_error <= kTwoColourableCountGood && distance_rel <= kThinLoss && meets_floors(s, kTwoColourableGood) &&
         !has_other_valences(s, target);
}


// The shape floors a 2-colourable base must meet (away from feature lines, where they are measured).
bool misses_shape_floor(const MeshStats& s) { return floors_missed(s, kTwoColourableFloors) > 0; }

// The same for mode "off" (plain isotropic). From kShapeSearchFaces on, the floors without the margin:
// the finishing raises the angles further (spot at 130,000 faces: 31.8 -> 35.2 degrees), and a second
// run for the margin doubled the time (run 0 at 31.8, run 1 at 32.3).
bool good_enough_isotropic(const MeshStats& s, double count_error, double distance_rel, double target) {
  const bool large = target >= kShapeSearchFaces;
  return count_error <= (large ? kCountSlack : kPlainCountGood) && distance_rel <= kThinLoss &&
         meets_floors(s, large ? kPlainFloors : kPlainGood);
}

void check_options(const RemeshOptions& o) { check_remesh_options(o); }

// The edge length of equilateral triangles that cover `area` with `faces` faces.
double uniform_edge_length(double area, double faces) { return std::sqrt(4.0 * area / (std::sqrt(3.0) * faces)); }

// The isotropic stage (Botsch and Kobbelt's split above 4/3 and collapse below 4/5 of the edge length).
constexpr double kSplitAbove = 4.0 / 3.0, kCollapseBelow = 4.0 / 5.0;
constexpr double kCollapseDeviation = 0.2;  // a collapse moves the surface by at most this x the low bound
constexpr double kGrowthFactor = 64.0, kGrowthSlack = 1e5;  // more faces than 64 goal + 1e5: no convergence
constexpr uint64_t kFlipSeedStride = 1000003;  // round k's flip order: mix_seed(seed * this + k)
constexpr int kFlipPasses = 4;
constexpr double kLengthStepLow = 0.8, kLengthStepHigh = 1.25;  // the length's correction per round
constexpr int kSettleRounds = 2;   // the last rounds keep the length, so that the count settles
// Mode "off": still this far off the goal after the rounds asked for, up to kExtraRounds more,
// steering again. A round costs a tenth of a run, and a regular input sits in the 4/5..4/3 dead band
// (the procedural sphere, 32,768 faces to 30,000: 27,728 after 10 rounds and so 6 whole runs, 29,188
// after 16). Not in "auto", whose coarse passes correct the count anyway: there the extra rounds on the
// coarse mesh lost camelhead's mouth slit at 8,000 faces (Hausdorff 5.6-6.0% on seeds 1-3).
constexpr double kRoundCountTolerance = 0.02;
constexpr int kExtraRounds = 9;
constexpr int kFinalRelaxRounds = 3;

// Edge length steered so that the face count lands on `goal`.
void isotropic_stage(SurfaceMesh& mesh, const ReferenceSurface& reference, double area, double goal,
                     bool want_parity, uint64_t seed, const RemeshOptions& o) {
  double length = uniform_edge_length(area, goal);
  // Never let a mesh the operators cannot tame grow without bound: fail with a clear message.
  const int64_t max_faces = int64_t(kGrowthFactor * goal + kGrowthSlack);
  auto check_growth = [&] {
    if (int64_t(mesh.n_faces()) > max_faces)
      throw InputError("remeshing did not converge on this mesh (" + std::to_string(mesh.n_faces()) +
                       " faces for a target of " + std::to_string(int64_t(goal)) +
                       "): check for overlapping or duplicated boundaries, or needle-thin parts");
  };
  int rounds = o.iterations;
  for (int it = 0; it < rounds; ++it) {
    split_long_edges(mesh, kSplitAbove * length, &reference, max_faces);
    check_growth();
    // A collapse may move the surface by a fifth of the shortest edge it keeps. Unbounded, the first
    // pass from a dense input shaved off spot's horn tips and the floor of camelhead's mouth (a slit
    // 0.4% of the diagonal wide and 6% deep); at 8,000 faces in "auto", spot went 2.4 -> 1.0% Hausdorff
    // and the bunny 1.9 -> 1.2% (seed 0).
    const double low = kCollapseBelow * length;
    collapse_short_edges(mesh, low, kSplitAbove * length, &reference, kCollapseDeviation * low);
    mesh.garbage_collection();
    // The lookahead flips leave valence 4/8 pairs that the parity repair handles badly (measured:
    // failed repairs on the sphere), so the parity mode uses plain flips.
    equalize_valences(mesh, want_parity ? o.parity_weight : 0.0, mix_seed(seed * kFlipSeedStride + it), kFlipPasses,
                      o.valence_lookahead && !want_parity);
    // Sliver flips ignore parity; in "auto" on a closed surface they cost more in the repair than
    // they gain (measured on the sphere), while along boundaries they are needed.
    // So are they along feature lines: three vertices of a curved line make a face thinner than the
    // line's turning angle (4 degrees on a 48-segment circle) that no vertex move repairs.
    if (!want_parity || reference.has_boundary() || !reference.features.empty()) remove_slivers(mesh);
    tangential_relaxation(mesh, reference, kRelaxStep, kAreaWeights, true);
    if (it + kSettleRounds < rounds)
      length *= std::clamp(std::sqrt(double(mesh.n_faces()) / goal), kLengthStepLow, kLengthStepHigh);
    check_growth();
    if (!want_parity && it + 1 == rounds && rounds + kSettleRounds + 1 <= o.iterations + kExtraRounds &&
        std::abs(double(mesh.n_faces()) / goal - 1.0) > kRoundCountTolerance)
      rounds += kSettleRounds + 1;  // one more steering round, then settle again
  }
  for (int it = 0; it < kFinalRelaxRounds; ++it) tangential_relaxation(mesh, reference, kRelaxStep, kAreaWeights, true);
  if (!want_parity || reference.has_boundary() || !reference.features.empty()) remove_slivers(mesh);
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

Assessed assess_run(const RemeshResult& run, const std::vector<Vec3>& input_points, bool want_parity, double target,
                    double diagonal) {
  Assessed a;
  a.stats = mesh_stats(run.positions, run.faces);
  const std::vector<Triangle> away = run.features.empty() ? std::vector<Triangle>{} : faces_by_features(run, false);
  a.shape = away.empty() ? a.stats : mesh_stats(run.positions, away);
  a.count_error = std::abs(double(run.faces.size()) / target - 1.0);
  a.distance = input_distance(input_points, run, diagonal);
  a.score = first_degenerate(run) >= 0
                ? -std::numeric_limits<double>::max()
                : attempt_score(a.shape, want_parity, !run.parity.empty(), a.count_error, a.distance, target);
  return a;
}

bool coloured_and_sized(bool has_parity, const Assessed& a) {
  return has_parity && a.count_error <= kCountSlack && a.distance <= kThinLoss;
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

// The finishing pass's settings (the floors as in the comments below).
constexpr int kTwiceRefinedFitFactor = 3;
constexpr double kFitThreshold = 0.3;  // input points farther than this x mean edge from the mesh pull it
constexpr double kFitFloorTwoColourable = 22.0, kFitFloorPlain = 30.0;
constexpr double kSliverBelowDeg = 30.0;
constexpr double kAngleRepairBelowDeg = 35.0;  // improve_angles' defaults
constexpr int kAngleRepairSweeps = 8;
constexpr double kAngleSearchTwoColourableDeg = 25.0, kAngleSearchPlainDeg = 35.0;

// The finishing pass: pulls the run into thin parts the uniform edge length skipped, then repairs
// angles and areas. Vertex moves only, so any colouring stays valid.
void finish_run(RemeshResult& run, const std::vector<Vec3>& input_points, const ReferenceSurface& reference,
                bool want_parity, const RemeshOptions& o) {
  if (o.fit_iterations <= 0) return;
  SurfaceMesh mesh = to_surface_mesh(run.positions, run.faces);
  mark_features(mesh, run.features);
  const double mean_edge = mean_edge_length(mesh);
  lock_boundary_corners(mesh, kCornerTurnAngle, kMeshCornerWindow * mean_edge);
  // The plain isotropic mode keeps its 30-degree target; after a repair 22 is the useful floor.
  // A base refined twice from its repaired mesh misses more (horn tips): three times the rounds.
  const int rounds = o.fit_iterations * (want_parity && run.stats.refine_steps >= 2 ? kTwiceRefinedFitFactor : 1);
  fit_missed_features(mesh, input_points, reference, kFitThreshold * mean_edge, rounds,
                      want_parity ? kFitFloorTwoColourable : kFitFloorPlain);
  // Without a colouring to keep, flips may still fix the odd thin face (a boundary ear).
  if (run.parity.empty()) remove_slivers(mesh, kSliverBelowDeg);
  // The plain mode has area slack to spend on its 30-degree floor.
  improve_angles(mesh, reference, kAngleRepairBelowDeg, kAngleRepairSweeps,
                 want_parity ? kAngleSearchTwoColourableDeg : kAngleSearchPlainDeg);
  // The angle repair's moves uneven the areas; a 2-colourable base has less slack there. The plain
  // mode keeps its higher angles instead.
  if (want_parity) even_areas(mesh, reference, kEvenAreaRounds, kEvenAreaFloorDeg, run.stats.held_rims);
  shape_near_lines(mesh, reference);
  RemeshResult fitted;
  from_surface_mesh(mesh, fitted.positions, fitted.faces);
  // The fit only moves vertices to make things better; should it ever flatten a face, keep the run.
  if (first_degenerate(fitted) < 0 && (fitted.faces.size() == run.faces.size() || run.parity.empty())) {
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

// What stays the same over the runs of one remesh().
struct RemeshContext {
  const InputMesh& input;
  const RemeshOptions& options;
  const FeatureLines& lines;
  const ReferenceSurface& reference;
  bool want_parity = false;  // two_colourable Auto
  double area = 0, target = 0, diagonal = 0;
  int32_t genus = 0;    // of the input, for notes
};

// One run to make.
struct AttemptPlan {
  int index = 0;           // 0, 1, ...: the seed and the refinement choice derive from it
  int steps = 0;           // midpoint refinements after the repair
  bool hold_rims = false;  // smoothing after the repair holds rim vertices (a thin part was lost)
  double goal = 0;         // faces aimed at, corrected for what the repair changed before
};

// A run with its assessment and what the policy learns from it.
struct Candidate {
  RemeshResult run;
  Assessed assessed;
  double iso_faces = 0;       // faces of the isotropic stage times 4^steps
  double repaired_faces = 0;  // faces after the repair and the refinement
  bool has_parity = false;      // the repaired mesh was 2-colourable
  bool odd_cycle = false;     // all valences even, yet not colourable (an odd non-contractible dual cycle)
  double goal = 0;            // faces the isotropic stage aimed at (times 4^steps), as last corrected
};

// The kept runs, best first, and their finished versions (made once, when first asked for).
class RunPool {
 public:
  explicit RunPool(const RemeshContext& c) : c_(c) {}
  void keep(RemeshResult&& run, double score) { keep_best(kept_, Scored{std::move(run), score, {}}, kFinishedRuns); }
  bool empty() const { return kept_.empty(); }
  Scored& best() { return kept_.front(); }
  std::vector<Scored>& all() { return kept_; }
  const std::pair<RemeshResult, Assessed>& finished(Scored& k) const {
    if (!k.finished) {
      RemeshResult run = k.run;
      finish_run(run, c_.input.positions, c_.reference, c_.want_parity, c_.options);
      Assessed a = assess_run(run, c_.input.positions, c_.want_parity, c_.target, c_.diagonal);
      k.finished.emplace(std::move(run), std::move(a));
    }
    return *k.finished;
  }

 private:
  const RemeshContext& c_;
  std::vector<Scored> kept_;
};

// The rest of a run in mode "auto": smooths and refines the repaired `mesh` (`rep` says what its repair
// did), and keeps it when 2-colourable; else keeps the isotropic mesh (in k.run), refined alike, with a note.
void smooth_and_refine(const RemeshContext& c, const AttemptPlan& p, const ParityRepairReport& rep, SurfaceMesh& mesh,
                       Candidate& k) {
  const RemeshOptions& o = c.options;
  RemeshResult& run = k.run;
  std::vector<Vec3> iso_positions = run.positions;
  std::vector<Triangle> iso_faces = run.faces;
  FeatureLines iso_features = run.features;
  run.stats.odd_nodes_before_repair = rep.odd_nodes_before;
  run.stats.repair_splits = rep.splits;
  run.stats.repair_collapses = rep.collapses + rep.unsplits;
  run.stats.repair_double_flips = rep.double_flips;
  run.stats.odd_cycles_before_repair = rep.odd_cycles_before;
  run.stats.cycle_splits = rep.cycle_splits;
  // Areas are evened out here, on the coarse mesh, where a round is cheap and a round's reach
  // (one ring) is a larger part of the surface; refinement keeps the area ratios.
  const int coarse_rounds = o.relax_iterations * (p.steps > 0 ? kCoarseRelaxFactor : 1);
  for (int it = 0; it < coarse_rounds; ++it)
    tangential_relaxation(mesh, c.reference, kRelaxStep, o.relax_area_exponent, p.hold_rims);
  improve_angles(mesh, c.reference);
  Level level;
  from_surface_mesh(mesh, level.positions, level.faces);
  FeatureLines level_features = marked_features(mesh);
  refine_on_reference(level.positions, level.faces, level_features, p.steps, c.reference, o.relax_iterations,
                      o.relax_area_exponent, p.hold_rims);
  complete_level(level);
  k.repaired_faces = double(level.faces.size());
  k.has_parity = rep.odd_nodes_after == 0 && parity_by_bfs(level);
  k.odd_cycle = rep.odd_nodes_after == 0 && !k.has_parity;
  if (k.has_parity) {
    run.positions = std::move(level.positions);
    run.faces = std::move(level.faces);
    run.parity = std::move(level.parity);
    run.features = std::move(level_features);
    return;
  }
  // Keep the better-shaped isotropic mesh (refined like the repaired one would have been); the
  // colouring-free ("centre") mode works on it.
  run.notes.push_back(rep.odd_nodes_after == 0
                          ? "not 2-colourable: all valences are even but a non-contractible dual cycle is odd "
                            "(genus " + std::to_string(c.genus) + "); returned the isotropic mesh without a 2-colouring"
                          : "not 2-colourable: the parity repair left " + std::to_string(rep.odd_nodes_after) +
                                " odd nodes; returned the isotropic mesh without a 2-colouring");
  refine_on_reference(iso_positions, iso_faces, iso_features, p.steps, c.reference, o.relax_iterations, kAreaWeights);
  run.positions = std::move(iso_positions);
  run.faces = std::move(iso_faces);
  run.features = std::move(iso_features);
}

// A face whose three corners are consecutive vertices of a curved feature line is as thin as half the
// line's turning there, and every refinement inherits it, halved (the capped cylinder at 2,000 and
// 8,000 faces: 4.6 and 2.7 degrees beside the rims). The repair makes none (its flips refuse them); one
// left by the isotropic stage only a flip mends, which makes four valences odd: so flip, then repair
// again, a few rounds. `rep` gathers the repairs' counts.
constexpr int kLineSliverRounds = 3;
constexpr double kLineSliverDeg = 20.0;
void even_out_line_slivers(SurfaceMesh& mesh, const ReferenceSurface& reference, uint64_t seed, ParityRepairReport& rep) {
  for (int round = 1; round <= kLineSliverRounds; ++round) {
    if (remove_slivers(mesh, kLineSliverDeg, 1, true) == 0) return;
    rep.then(repair_parity(mesh, reference, mix_seed(seed + kLineSliverSeedStride * uint64_t(round))));
  }
}

// One run: the isotropic stage at the goal over 4^steps, in mode "auto" the repair and refinement,
// and the assessment (a run with a face of no area scores lowest, so it is never kept).
Candidate run_attempt(const RemeshContext& c, const AttemptPlan& p) {
  const RemeshOptions& o = c.options;
  const double scale = std::ldexp(1.0, 2 * p.steps);  // faces of the result per face of the repaired mesh
  const uint64_t seed = p.index == 0 ? o.seed : mix_seed(o.seed + kAttemptSeedStride * uint64_t(p.index));
  Candidate k;
  k.goal = p.goal;
  // In mode "auto" the repair adds faces (bob: a quarter more, varying from run to run), so the coarse
  // stage and repair, cheap beside the refinement, are redone at a corrected goal until the refined
  // count is predicted near the target, and the nearest pass is kept: one run then meets the count
  // instead of the next run learning it.
  double best_miss = std::numeric_limits<double>::infinity();
  Candidate best;
  SurfaceMesh best_mesh;
  ParityRepairReport best_rep;
  for (int pass = 0; pass < (c.want_parity ? kCoarsePasses : 1); ++pass) {
    SurfaceMesh mesh = to_surface_mesh(c.input.positions, c.input.faces);
    mark_features(mesh, c.lines);
    lock_boundary_corners(mesh, kCornerTurnAngle, kInputCornerWindow * uniform_edge_length(c.area, k.goal / scale));
    isotropic_stage(mesh, c.reference, c.area, k.goal / scale, c.want_parity, seed, o);
    from_surface_mesh(mesh, k.run.positions, k.run.faces);
    k.run.features = marked_features(mesh);
    k.iso_faces = double(k.run.faces.size()) * scale;
    k.repaired_faces = k.iso_faces;
    ParityRepairReport rep;
    // The repair's growth depends on its tie-breaks as much as on the goal: each pass draws new ones.
    if (c.want_parity) rep = repair_parity(mesh, c.reference, pass == 0 ? seed : mix_seed(seed + uint64_t(pass)));
    if (c.want_parity && !c.lines.empty()) even_out_line_slivers(mesh, c.reference, seed, rep);
    const double predicted = double(mesh.n_faces()) * scale;
    const double miss = std::abs(predicted / c.target - 1);
    if (miss < best_miss) best_miss = miss, best = k, best_mesh = std::move(mesh), best_rep = rep;
    if (miss <= kCoarseCountSlack) break;
    k.goal = std::clamp(k.goal * c.target / predicted, kGoalLow * c.target, kGoalHigh * c.target);
  }
  k = std::move(best);
  SurfaceMesh& mesh = best_mesh;
  const ParityRepairReport& rep = best_rep;
  if (c.want_parity) smooth_and_refine(c, p, rep, mesh, k);
  k.assessed = assess_run(k.run, c.input.positions, c.want_parity, c.target, c.diagonal);
  k.run.stats.refine_steps = p.steps;
  k.run.stats.held_rims = p.hold_rims;
  return k;
}

// Decides the runs of remesh(): `attempts` seeded runs (kPlainAttempts in mode "off"), the next one
// aimed at the target minus what the repair changed last time; with refinement, odd runs refine once
// less (a finer repaired mesh keeps thin features and small holes better; the score decides). More
// runs follow while the best one
// - misses the face count by more than kCountSlack, or no run was colourable but one had an odd dual
//   cycle (whether one has depends on the run): up to kParityRunFactor x attempts in all;
// - lost a thin part: up to feature_attempts runs holding rim vertices (a slit's floor, a lip, a tip)
//   while smoothing after the repair; the score decides, so one only replaces a run it beats;
// - with feature lines, misses a floor of a 2-colourable base away from them even when finished (the
//   finishing mends most of what a run misses beside the lines: shape_near_lines): up to
//   kShapeRunFactor x attempts in all (the bevelled cube at 2,000 faces, seed 2: area CV 0.31 after 12
//   runs, 0.25 after 24); the finished check runs once per best run, once the plain runs are spent.
// A run that meets the targets with a margin ends the search.
class AttemptPolicy {
 public:
  explicit AttemptPolicy(const RemeshContext& c)
      : c_(c),
        attempts_(c.want_parity ? c.options.attempts : kPlainAttempts),
        most_steps_(c.want_parity ? refine_steps_for(c.options) : 0) {
    goals_.fill(c.target);
  }

  // The next run, or none when the search is over.
  std::optional<AttemptPlan> next(RunPool& pool) {
    const int a = next_index_;
    if (done_) return std::nullopt;
    const bool more = a < attempts_ ||
                      (a < kParityRunFactor * attempts_ && (best_error_ > kCountSlack || wants_parity_run())) ||
                      (a >= attempts_ && a < kShapeRunFactor * attempts_ && wants_shape_run(pool)) ||
                      wants_feature_run();
    if (!more) return std::nullopt;
    AttemptPlan p;
    p.index = a;
    p.hold_rims = a >= attempts_ && wants_feature_run();
    feature_runs_ += p.hold_rims;
    p.steps = most_steps_ > 0 && (a & 1) && c_.options.refine_steps < 0 ? most_steps_ - 1 : most_steps_;
    p.goal = goals_[p.steps];
    ++next_index_;
    return p;
  }

  // Learns from run `p`'s outcome `k`.
  void record(const AttemptPlan& p, const Candidate& k) {
    two_colourable_once_ |= k.has_parity;
    odd_cycle_seen_ |= k.odd_cycle;
    const Assessed& a = k.assessed;
    if (a.score > best_score_) {
      best_score_ = a.score;
      best_error_ = a.count_error;
      best_distance_ = a.distance;
      const bool has_parity = !k.run.parity.empty();
      best_misses_floor_ = !has_parity || misses_shape_floor(a.shape);
      done_ = c_.want_parity ? good_enough(a.shape, has_parity, a.count_error, a.distance, c_.target)
                             : good_enough_isotropic(a.shape, a.count_error, a.distance, c_.target);
    }
    if (c_.target >= kShapeSearchFaces)  // any run that will do ends the search (kShapeSearchFaces)
      done_ = done_ || (c_.want_parity ? coloured_and_sized(!k.run.parity.empty(), a)
                                       : good_enough_isotropic(a.shape, a.count_error, a.distance, c_.target));
    // Aim the isotropic stage so that isotropic faces + repair change = target, correcting for how far
    // the isotropic stage itself missed its goal.
    const double repair_change = k.repaired_faces - k.iso_faces;
    const double iso_miss = k.iso_faces / k.goal;
    goals_[p.steps] = std::clamp((c_.target - repair_change) / iso_miss, kGoalLow * c_.target, kGoalHigh * c_.target);
  }

 private:
  bool wants_feature_run() const {
    return c_.want_parity && feature_runs_ < c_.options.feature_attempts && best_distance_ > kThinLoss;
  }
  bool wants_parity_run() const { return c_.want_parity && !two_colourable_once_ && odd_cycle_seen_; }
  bool wants_shape_run(RunPool& pool) {
    if (!c_.want_parity || c_.lines.empty() || !best_misses_floor_ || pool.empty()) return false;
    if (!(pool.best().score == floor_checked_score_)) {
      floor_checked_score_ = pool.best().score;
      const auto& [run, a] = pool.finished(pool.best());
      finished_misses_floor_ = run.parity.empty() || misses_shape_floor(a.shape);
    }
    return finished_misses_floor_;
  }

  const RemeshContext& c_;
  const int attempts_, most_steps_;
  std::array<double, kMaxRefineSteps + 1> goals_{};  // per refinement count: faces the next run aims at
  int next_index_ = 0, feature_runs_ = 0;
  double best_score_ = -std::numeric_limits<double>::infinity();
  double best_error_ = std::numeric_limits<double>::infinity(), best_distance_ = 0;
  bool done_ = false, two_colourable_once_ = false, odd_cycle_seen_ = false, best_misses_floor_ = false;
  double floor_checked_score_ = std::numeric_limits<double>::quiet_NaN();
  bool finished_misses_floor_ = true;
};

// The finishing step: the kept runs are finished (each moves differently: how much the fit recovers,
// what the angle repair costs) and the best as finished goes into `result`. Returns its notes.
std::vector<std::string> take_best_finished(RunPool& pool, RemeshResult& result) {
  std::vector<std::string> notes;
  double best_finished = -std::numeric_limits<double>::infinity();
  for (Scored& k : pool.all()) {
    pool.finished(k);  // the best run may have been finished already for the floor check
    auto& [run, a] = *k.finished;
    if (&k != &pool.best() && !(a.score > best_finished)) continue;
    best_finished = a.score;
    result.stats.smooth_min_angle_deg = a.shape.min_angle_deg;
    result.stats.smooth_angle_p1_deg = a.shape.angle_p1_deg;
    result.stats.smooth_area_cv = a.shape.area_cv;
    result.stats.output = std::move(a.stats);
    result.positions = std::move(run.positions);
    result.faces = std::move(run.faces);
    result.parity = std::move(run.parity);
    result.features = std::move(run.features);
    result.stats.odd_nodes_before_repair = run.stats.odd_nodes_before_repair;
    result.stats.repair_splits = run.stats.repair_splits;
    result.stats.repair_collapses = run.stats.repair_collapses;
    result.stats.repair_double_flips = run.stats.repair_double_flips;
    result.stats.odd_cycles_before_repair = run.stats.odd_cycles_before_repair;
    result.stats.cycle_splits = run.stats.cycle_splits;
    result.stats.refine_steps = run.stats.refine_steps;
    result.stats.held_rims = run.stats.held_rims;
    notes = std::move(run.notes);
  }
  // A folded or self-overlapping input can bring two parts of the result onto each other; a face of no
  // area would break the subdivision's invariants downstream: the same test as the input's
  // validation, so the result meets what the input had to.
  if (const int64_t f = first_degenerate(result); f >= 0) {
    const Vec3& a = result.positions[result.faces[f][0]];
    throw InputError("remeshing produced a face of no area near (" + std::to_string(a[0]) + ", " +
                     std::to_string(a[1]) + ", " + std::to_string(a[2]) +
                     "): the input folds or overlaps itself there (remove the overlap, or try another seed or "
                     "base_faces)");
  }
  return notes;
}

// The result's feature and topology statistics, and notes on corners or topology not kept.
void describe_features_and_topology(const RemeshContext& c, RemeshResult& result) {
  result.stats.two_colourable = !result.parity.empty();
  result.stats.feature_edges_in = int64_t(c.lines.edges.size());
  result.stats.corners_in = int64_t(c.lines.corners.size());
  result.stats.feature_edges_out = int64_t(result.features.edges.size());
  result.stats.corners_out = corners_kept(c.input.positions, c.lines, result);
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
}

// The two-sided Hausdorff figures, and a note where the base lost detail.
void measure_hausdorff(const RemeshContext& c, RemeshResult& result) {
  if (!c.options.measure_distance) {
    result.stats.hausdorff_rel = result.stats.hausdorff_mean_rel = -1;
    return;
  }
  const double diagonal = c.diagonal;
  const SurfaceDistance d = surface_distance(c.input.positions, c.input.faces, result.positions, result.faces);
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
                  c.want_parity ? " (so does two_colourable=\"off\", at the price of the colouring)" : "");
    result.notes.push_back(text);
  }
}

// remesh() with the caller's feature edges already in the input's vertex numbers.
RemeshResult remesh_with_features(const InputMesh& input, const RemeshOptions& o, const std::vector<Edge>& given) {
  const auto start = std::chrono::steady_clock::now();
  check_options(o);
  SURFSYNTH_CHECK(!input.faces.empty(), "remesh of an empty mesh");
  FeatureOptions feature_options;
  feature_options.mode = o.features;
  feature_options.angle_deg = o.feature_angle;
  const double area = surface_area(input.positions, input.faces);
  const FeatureLines lines = find_feature_lines(input.positions, input.faces, feature_options, given,
                                                kMinLineEdges * uniform_edge_length(area, double(o.target_faces)));
  const ReferenceSurface reference(input.positions, input.faces, lines);
  RemeshResult result;
  result.notes = input.notes;
  result.stats.input = mesh_topology(input.positions, input.faces);
  RemeshContext c{input, o, lines, reference};
  c.want_parity = o.two_colourable == TwoColourable::Auto;
  c.area = area;
  c.target = double(o.target_faces);
  c.diagonal = bbox_diagonal(input.positions);
  c.genus = result.stats.input.genus;

  AttemptPolicy policy(c);
  RunPool pool(c);
  while (const std::optional<AttemptPlan> plan = policy.next(pool)) {
    Candidate k = run_attempt(c, *plan);
    policy.record(*plan, k);
    // The best few runs by this score are finished and scored again as finished.
    pool.keep(std::move(k.run), k.assessed.score);
    result.stats.attempts = plan->index + 1;
  }
  const std::vector<std::string> attempt_notes = take_best_finished(pool, result);
  result.notes.insert(result.notes.end(), attempt_notes.begin(), attempt_notes.end());
  describe_features_and_topology(c, result);
  measure_hausdorff(c, result);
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

// A number as the tables write it (1000000, not 1e+06).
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
