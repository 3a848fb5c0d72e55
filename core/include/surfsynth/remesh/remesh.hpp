#pragma once
// Remeshing the input surface into the base G0 of the surface hierarchy (§4.2; docs/design.md "Surface side:
// remeshing" and "Remeshing calibration"): isotropic remeshing to a chosen face count with the topology kept
// and the vertices on the input. Mode "auto" remeshes 4^s times coarser (s = refine_steps, 1 from 1,000, 2
// from 6,000 and 3 from 40,000 target faces), repairs the valence parity there (parity_repair.hpp; odd cycles around handles:
// dual_cycles.hpp), then refines s times by midpoint splits (which keep the parity and give every new vertex
// valence 6) with projection, vertex-only smoothing, angle repair and area evening. Several seeded runs; when
// the best one lost a thin part, further runs hold rim vertices (a slit's floor, a lip, a tip) in place while
// smoothing after the repair. Collapses never move the surface by more than a fifth of an edge. The three
// best-shaped runs within the face count are finished with a vertex-only fit into thin features the uniform
// edge length missed, and the best as finished is returned (one with a face of no area never is). Projections
// never land on the far side of a thin sheet (project_facing). Vertex moves never break a colouring.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "surfsynth/base/limits.hpp"
#include "surfsynth/base/option_fields.hpp"
#include "surfsynth/remesh/feature_lines.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/mesh/mesh_input.hpp"
#include "surfsynth/mesh/mesh_repair.hpp"
#include "surfsynth/mesh/mesh_stats.hpp"

namespace surfsynth {

// two_colourable: Auto aims for a 2-colourable base and reports when the surface does not allow one
// (docs/design.md "Surface side: remeshing"); Off is plain isotropic remeshing.
enum class TwoColourable { Auto, Off };
inline constexpr std::array<ModeName<TwoColourable>, 2> kTwoColourableModes{
    {{TwoColourable::Auto, "auto"}, {TwoColourable::Off, "off"}}};
inline const auto& mode_names(TwoColourable*) { return kTwoColourableModes; }

struct RemeshOptions {
  int64_t target_faces = 2000;
  uint64_t seed = 0;
  TwoColourable two_colourable = TwoColourable::Auto;
  bool repair = true;
  FeatureMode features = FeatureMode::Auto;
  double feature_angle = kDefaultFeatureAngle;
  std::vector<Edge> feature_edges;      // edges marked sharp by the caller: vertex pairs of the mesh given
                                        // to remesh() (of the caller's arrays; of input for an InputMesh)
  // Tuning (docs/design.md, remeshing calibration; scripts/measure/remesh_report.py --tuning):
  int iterations = 12;
  double parity_weight = 2.0;
  int relax_iterations = 40;
  double relax_area_exponent = 1.0;     // their neighbour weights: vertex area^this (1 evens areas, 0 angles)
  int attempts = 6;
  int refine_steps = -1;
  bool valence_lookahead = true;        // flips also by Delaunay ties and by pairs (more valence 6)
  int feature_attempts = 4;
  int fit_iterations = 10;
  bool measure_distance = true;         // compute the two-sided Hausdorff figures
};

// One caller-facing option of remesh() (option_fields.hpp): name, member, range, meaning. The first six
// are remesh()'s keywords; the rest are tuning knobs (remesh(tuning={...}) or keywords alike).
using RemeshField = OptionField<RemeshOptions, int64_t, uint64_t, int, double, bool, TwoColourable, FeatureMode>;
inline constexpr int kMaxRefineSteps = 4;  // 4^4 = 256 result faces per repaired face
inline constexpr int kRemeshKeywords = 6;  // rows before the tuning knobs
inline const std::array<RemeshField, 13> kRemeshFields{{
    {"target_faces", &RemeshOptions::target_faces, double(limits::kMinBaseFaces), double(limits::kMaxRemeshFaces),
     "faces wanted in the result (met within a few percent)"},
    {"seed", &RemeshOptions::seed, 0, double(limits::kMaxSeed),
     "drives the flip order and tie-breaks: same seed, same result"},
    {"two_colourable", &RemeshOptions::two_colourable, 0, 0,
     "'auto' aims for a face 2-colourable result (always reached on genus 0, with or without boundary; tried "
     "and reported on higher genus); 'off' gives the plain isotropic remesh"},
    {"repair", &RemeshOptions::repair, 0, 1,
     "messy input repaired where the repair is unambiguous (mesh_repair.hpp), each repair noted; False refuses it"},
    {"features", &RemeshOptions::features, 0, 0,
     "feature lines kept sharp: 'auto' (edges sharper than feature_angle, plus feature_edges), 'edges' (only "
     "feature_edges) or 'off' (every crease smoothed like the rest)"},
    {"feature_angle", &RemeshOptions::feature_angle, 0, 180,
     "degrees between face normals above which 'auto' makes an edge a feature edge", true},
    {"iterations", &RemeshOptions::iterations, 1, 1000,
     "tuning: split / collapse / flip / relax rounds of the isotropic stage"},
    {"relax_iterations", &RemeshOptions::relax_iterations, 0, 10000,
     "tuning: vertex-only smoothing rounds after the parity repair"},
    {"fit_iterations", &RemeshOptions::fit_iterations, 0, 1000,
     "tuning: rounds pulling vertices into missed thin features (0: off)"},
    {"feature_attempts", &RemeshOptions::feature_attempts, 0, 32,
     "tuning: 'auto' runs more when the best lost a thin part (those hold rim vertices while smoothing)"},
    {"attempts", &RemeshOptions::attempts, 1, 32, "tuning: 'auto' runs with derived seeds; the best-shaped one is kept"},
    {"refine_steps", &RemeshOptions::refine_steps, -1, kMaxRefineSteps,
     "tuning: 'auto' repairs a 4^s times coarser mesh, then refines it s times by midpoint splits (-1: s from "
     "target_faces: 1 from 1,000, 2 from 6,000, 3 from 40,000 faces)"},
    {"parity_weight", &RemeshOptions::parity_weight, 0, 1e6,
     "tuning: flip-energy penalty on odd interior valences in 'auto' (design.md section 12)"},
}};

inline void check_remesh_options(const RemeshOptions& o) { check_fields(kRemeshFields, o); }

// A base farther than this (times the input's bounding-box diagonal) from the input gets a note: the
// Hausdorff target at 8,000 faces (docs/design.md "Remeshing calibration").
constexpr double kLostDetail = 0.02;

struct RemeshStats {
  Topology input;                 // of the validated input
  MeshRepairs repairs;            // what repairing the input did (all zero without repair)
  MeshStats output;               // valences, angles, area CV and topology of the result
  double hausdorff_rel = 0;       // two-sided Hausdorff distance / input bbox diagonal (-1 if not measured)
  double hausdorff_mean_rel = 0;  // mean two-sided distance / input bbox diagonal (-1 if not measured)
  Vec3 hausdorff_at{};            // where the Hausdorff distance is reached (a point on the input or result)
  bool two_colourable = false;    // the result carries a face 2-colouring
  int64_t odd_nodes_before_repair = 0;  // odd interior vertices + odd loops before the repair
  int64_t repair_splits = 0;            // edge splits the repair made
  int64_t repair_collapses = 0;         // edge collapses the repair made
  int64_t repair_double_flips = 0;      // flip pairs the repair made
  int64_t odd_cycles_before_repair = 0; // odd non-contractible dual cycles once the valences were even
  int64_t cycle_splits = 0;             // splits of the strips that made them even (in repair_splits too)
  int attempts = 0;                     // isotropic runs made to meet the face count
  int refine_steps = 0;                 // midpoint refinements after the repair in the kept run
  bool held_rims = false;               // the kept run held rim vertices in place (a lost thin part)
  int64_t feature_edges_in = 0;         // feature edges of the input
  int64_t corners_in = 0;               // their corners (feature_corners)
  int64_t feature_edges_out = 0;        // feature edges of the result (each input one becomes about
                                        // input length / base edge length of them)
  int64_t corners_out = 0;              // input corners that are result corners at the same place
  // The shape floors apart: faces with no corner on a feature line ("smooth", where the floors of
  // a smooth mesh apply and what the runs are ranked by) and faces touching one (shaped by the line).
  double smooth_min_angle_deg = 0, smooth_angle_p1_deg = 0, smooth_area_cv = 0;
  double feature_min_angle_deg = 0, feature_angle_p1_deg = 0;  // 0 without features
  double seconds = 0;                   // wall time of remesh(), measuring included
};

struct RemeshResult {
  std::vector<Vec3> positions;       // #V
  std::vector<Triangle> faces;       // #F, ccw as the input
  std::vector<uint8_t> parity;      // #F kWhite/kBlack, empty when not 2-colourable (or mode "off")
  FeatureLines features;             // the result's feature edges and corners (its vertex numbers)
  RemeshStats stats;
  std::vector<std::string> notes;    // input repairs and what the remesher could not do
};

// Remeshes a validated mesh. Throws InputError for bad options (a row of kRemeshFields outside its
// range). Deterministic for a given seed.
RemeshResult remesh(const InputMesh& input, const RemeshOptions& options);

// Repairs (options.repair: repair_and_validate) or strictly validates (validate_mesh), and remeshes.
RemeshResult remesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                    const RemeshOptions& options);

}  // namespace surfsynth
