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

#include "surfsynth/remesh/feature_lines.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/mesh/mesh_input.hpp"
#include "surfsynth/mesh/mesh_repair.hpp"
#include "surfsynth/mesh/mesh_stats.hpp"

namespace surfsynth {

struct RemeshOptions {
  int64_t target_faces = 2000;          // faces wanted in the result (met within a few percent)
  uint64_t seed = 0;                    // drives the flip order and tie-breaks: same seed, same result
  int iterations = 12;                  // split / collapse / flip / relax rounds of the isotropic stage
  std::string two_colourable = "auto";  // "auto": aim for a 2-colourable base, report when not; "off": plain isotropic
  double parity_weight = 2.0;           // flip-energy penalty on odd interior valences in "auto" (design.md §12)
  int relax_iterations = 40;            // vertex-only smoothing rounds after the parity repair
  double relax_area_exponent = 1.0;     // their neighbour weights: vertex area^this (1 evens areas, 0 angles)
  int attempts = 6;                     // "auto": runs with derived seeds; the best-shaped one is kept
  int refine_steps = -1;                // "auto" only: repair a 4^s times coarser mesh, then refine it s
                                        // times by midpoint splits (-1: s from target_faces)
  bool valence_lookahead = true;        // flips also by Delaunay ties and by pairs (more valence 6)
  int feature_attempts = 4;             // "auto": runs more when the best lost a thin part, whose
                                        // smoothing after the repair holds rim vertices
  int fit_iterations = 10;              // rounds pulling vertices into missed thin features (0: off)
  bool measure_distance = true;         // compute the two-sided Hausdorff figures
  bool repair = true;                   // repair messy input (mesh_repair.hpp); false: refuse it
  std::string features = "auto";        // feature lines kept sharp (feature_lines.hpp): "auto" (dihedral
                                        // angle and feature_edges), "edges" (feature_edges only), "off"
  double feature_angle = kDefaultFeatureAngle;  // degrees between face normals that make a feature edge
  std::vector<Edge> feature_edges;      // edges marked sharp by the caller: vertex pairs of the mesh given
                                        // to remesh() (of the caller's arrays; of input for an InputMesh)
};

// The knobs of RemeshOptions that the Python binding's `tuning` dict may set, with their ranges:
// remesh() checks them, and the binding sets and checks them, from this one table.
struct TuningKnob {
  const char* name;
  int RemeshOptions::*integer;  // the field when it is an int, else null
  double RemeshOptions::*real;  // the field when it is a double, else null
  double lowest, highest;       // allowed: lowest <= value <= highest (a double: value < highest)
};
inline constexpr int kMaxRefineSteps = 4;  // 4^4 = 256 result faces per repaired face
inline constexpr std::array<TuningKnob, 7> kTuningKnobs{{
    {"iterations", &RemeshOptions::iterations, nullptr, 1, 1000},
    {"relax_iterations", &RemeshOptions::relax_iterations, nullptr, 0, 10000},
    {"fit_iterations", &RemeshOptions::fit_iterations, nullptr, 0, 1000},
    {"feature_attempts", &RemeshOptions::feature_attempts, nullptr, 0, 32},
    {"attempts", &RemeshOptions::attempts, nullptr, 1, 32},
    {"refine_steps", &RemeshOptions::refine_steps, nullptr, -1, kMaxRefineSteps},
    {"parity_weight", nullptr, &RemeshOptions::parity_weight, 0, 1e6},
}};

// The knob called `name`, or null.
const TuningKnob* find_tuning_knob(const std::string& name);
// The knobs' names, comma-separated (for messages).
std::string tuning_knob_names();
// Throws InputError naming the knob, its range and o's value when that is outside the range.
void check_tuning_knob(const TuningKnob& knob, const RemeshOptions& o);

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

// Remeshes a validated mesh. Throws InputError for bad options (target_faces outside 4..50,000,000,
// an unknown mode, a knob of kTuningKnobs outside its range). Deterministic for a given seed.
RemeshResult remesh(const InputMesh& input, const RemeshOptions& options);

// Repairs (options.repair: repair_and_validate) or strictly validates (validate_mesh), and remeshes.
RemeshResult remesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                    const RemeshOptions& options);

}  // namespace surfsynth
