#pragma once
// The steps of isotropic remeshing (Botsch and Kobbelt 2004, "A remeshing approach to
// multiresolution modeling"; docs/design.md) on an OpenMesh mesh, used by remesh() (§4.2). Each step
// returns how many operations it performed. None changes the topology (components, genus, loops).
#include <cstdint>
#include <limits>
#include <vector>

#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/remesh/feature_lines.hpp"
#include "surfsynth/mesh/surface_mesh.hpp"

namespace surfsynth {

// The input surface that remeshed vertices are projected back onto.
// Vertices marked on a feature line (feature_marks.hpp) move along `features` only, as boundary
// vertices move along the boundary, and corners not at all; every operation below keeps the marks.
struct ReferenceSurface {
  ClosestPointTree surface;   // the input triangles
  ClosestPointTree boundary;  // the input boundary edges, loop by loop; empty for a closed input
  FeatureCurves features;     // the input's feature lines; empty without features
  ReferenceSurface(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                   const FeatureLines& lines = {});

  // The closest input point to p on the side that `normal` (the mesh's normal there) faces: a point
  // on the far side of a sheet thinner than the move (a lip, an ear) is refused, because jumping
  // there folds the mesh across the sheet and loses the sheet's rim. False when refused.
  bool project_facing(const Vec3& p, const Vec3& normal, Vec3& out) const;
  // The same, starting from `face` (an input face near p, or kNone), which then holds the face hit:
  // with the face a vertex last landed on, a query visits a few tree nodes instead of a path's worth.
  bool project_facing(const Vec3& p, const Vec3& normal, Vec3& out, int32_t& face) const;

  // A place on the input boundary: loop and arc length from the loop's first vertex.
  struct CurvePoint {
    int32_t loop = kNone;
    double s = 0;
  };
  CurvePoint locate(const Vec3& p) const;                // the closest boundary point of p
  Vec3 point_at(int32_t loop, double s) const;           // s taken modulo the loop's length
  // The point halfway along the boundary arc from a forward to b (the loop's direction, which is
  // that of the faces' boundary edges), or the closest boundary point to their midpoint if they are
  // on different loops.
  Vec3 arc_midpoint(const Vec3& a, const Vec3& b) const;
  // Arc length going forward (the loop's direction) from s0 to s1, in [0, length).
  double forward_arc(int32_t loop, double s0, double s1) const;
  double loop_length(int32_t loop) const;
  bool has_boundary() const { return !boundary.empty(); }
  // The shorter arc along the input boundary between the boundary points closest to a and b, or
  // +infinity if those are on different loops.
  double boundary_arc(const Vec3& a, const Vec3& b) const;

 private:
  std::vector<Vec3> face_normals_;                 // unit normals of the input faces
  std::vector<int32_t> segment_loop_;             // per boundary segment (tree primitive): its loop
  std::vector<double> segment_start_;             // arc length at the segment's first point
  std::vector<int32_t> segment_index_;            // index of that point in its loop
  std::vector<std::vector<Vec3>> loop_points_;    // per loop: its vertices in order
  std::vector<std::vector<double>> loop_arc_;     // per loop: arc length at each vertex, then the total
};

// Splits every edge longer than `high` at its midpoint, repeatedly (at most 12 passes), and stops
// once the mesh has more than max_faces faces (a needle-thin input can otherwise triple its faces every
// pass). With a reference, boundary edges are split halfway along the input boundary curve instead.
int64_t split_long_edges(SurfaceMesh& mesh, double high, const ReferenceSurface* reference = nullptr,
                         int64_t max_faces = std::numeric_limits<int64_t>::max());

// Collapses edges shorter than `low` unless that would create an edge longer than `high`, flip a
// face, or change the topology; boundary vertices only move along the boundary. With a reference,
// a boundary collapse must also leave boundary edges that span at most 2 `high` of the input
// boundary curve: otherwise a hole narrower than `low` would be zipped shut from its ends (its two sides
// collapsed onto each other). A collapse must also leave the removed vertex's place within
// `max_deviation` of the faces that replace its own: the removed vertex lies on the input, so the
// surface moves by at most that much. This keeps the floor of a slit, the tip of a horn or an ear,
// a thin fin, which collapses towards the rim would otherwise shave off an edge at a time.
// Deletes elements (call garbage_collection afterwards).
int64_t collapse_short_edges(SurfaceMesh& mesh, double low, double high,
                             const ReferenceSurface* reference = nullptr,
                             double max_deviation = std::numeric_limits<double>::infinity());

// Flips edges that lower sum over the four touched vertices of (valence - target)^2
// + parity_weight * [interior and odd valence]; target 6 inside, 4 on the boundary. Visits edges in
// an order drawn from `seed`; at most `passes` passes. With `lookahead`, also energy-neutral flips
// that make an edge Delaunay and pairs of flips whose sum lowers the energy.
int64_t equalize_valences(SurfaceMesh& mesh, double parity_weight, uint64_t seed, int passes = 4,
                          bool lookahead = false);

// One round of tangential smoothing towards the mean of the neighbours weighted by their vertex
// area^area_exponent (1: Botsch-Kobbelt's area weights, which even out areas; 0: plain mean, which
// evens out angles), interior vertices within their tangent plane, boundary vertices along the
// boundary; then projection onto the reference. With `hold_rims`, vertices on a rim or crease
// sharper than 120 degrees (thin fins, tips) are only projected. `step` in (0, 1].
void tangential_relaxation(SurfaceMesh& mesh, const ReferenceSurface& reference, double step = 1.0,
                           double area_exponent = 1.0, bool hold_rims = false);

// Moves every vertex to its closest point on the reference (boundary vertices: on its boundary).
// With `normals` (per vertex; zero for none), an interior vertex with a normal goes to the closest
// point on the side it faces (project_facing), or, where that is refused, to its `fallback` position.
void project_to_reference(SurfaceMesh& mesh, const ReferenceSurface& reference,
                          const std::vector<SurfaceMesh::Point>* normals = nullptr,
                          const std::vector<SurfaceMesh::Point>* fallback = nullptr);

// Locks (status bit) the boundary vertices where the boundary turns by more than `min_turn_deg`,
// measured between the boundary points about `window` (a length) ahead and behind: collapses,
// smoothing and projection leave them where they are, so corners survive. Returns the count.
int64_t lock_boundary_corners(SurfaceMesh& mesh, double min_turn_deg, double window);

// Vertex-only angle repair: every interior vertex whose faces have an angle below `below_deg` moves
// to the best of a few points towards the mean of its neighbours (projected on the reference) if that
// raises its smallest angle. At most `sweeps` sweeps; returns the number of moves. Keeps connectivity
// (and so any colouring).
// Vertices with an angle below `search_below_deg` also try short steps in eight tangent directions,
// which raise angles the mean cannot (an obtuse face at the boundary) but uneven the areas more.
int64_t improve_angles(SurfaceMesh& mesh, const ReferenceSurface& reference, double below_deg = 35.0, int sweeps = 8,
                       double search_below_deg = 25.0);

// Vertex-only area evening: `rounds` rounds moving each interior vertex towards the area-weighted
// mean of its neighbours (in its tangent plane, then onto the reference), each move kept only if the
// smallest angle of its faces stays at least min(what it was, floor_deg). For after improve_angles,
// whose moves trade area evenness for angle. Keeps connectivity. Returns the number of moves.
// The default floor sits above the 1st-percentile target of a 2-colourable base (32 degrees): at 30 the
// evened runs landed at 31.3-31.8 there (bunny 2000, seeds 1 and 2), at 33 at 33.1-33.9.
// With `hold_rims`, rim vertices (see tangential_relaxation) stay where they are.
int64_t even_areas(SurfaceMesh& mesh, const ReferenceSurface& reference, int rounds = 20, double floor_deg = 33.0,
                   bool hold_rims = false);

// Vertex-only shape repair beside feature lines, whose vertices move only along them, so that the
// free vertices next to them carry the shape: every interior vertex within `rings` rings of a feature
// vertex moves to the best of a few nearby points (projected on the reference) when that lowers the
// shape energy of its faces (the shortfall of angles below 36 degrees, and a small weight on areas
// far from the mean), never taking its smallest angle below min(what it was, floor_deg). At most
// `sweeps` sweeps; keeps connectivity (and any colouring). Returns the number of moves. No lines: no-op.
int64_t shape_near_lines(SurfaceMesh& mesh, const ReferenceSurface& reference, int rings = 3, int sweeps = 10,
                         double floor_deg = 24.0);

// Vertex-only fitting of features the mesh misses (thin parts, slits): reference points farther than
// `threshold` from the mesh pull the corners of their closest mesh face towards them (then projection
// and an angle repair round), for `iterations` rounds; no move makes an angle below `min_angle_deg`.
// Keeps connectivity (and any colouring). Returns the number of vertex moves.
int64_t fit_missed_features(SurfaceMesh& mesh, const std::vector<Vec3>& reference_points,
                            const ReferenceSurface& reference, double threshold, int iterations,
                            double min_angle_deg = 22.0);

// Flips the longest edge of every face with an angle below `below_deg` when that raises the smaller
// of the two faces' smallest angles (slivers along boundaries and creases); a boundary ear (a vertex
// in one face only) is collapsed onto its neighbour instead. At most `sweeps` sweeps; returns the
// number of changes (garbage-collects after collapses). Changes valences, so it belongs before any
// parity repair. lines_only: only faces whose three corners are on feature lines (a curved line's
// consecutive vertices make a face as thin as half its turning, which no vertex move mends).
int64_t remove_slivers(SurfaceMesh& mesh, double below_deg = 25.0, int sweeps = 4, bool lines_only = false);

// Interior vertices of odd valence.
int64_t count_odd_interior(const SurfaceMesh& mesh);

// Deterministic 64-bit mixer used for all seeded choices on the surface side (splitmix64).
uint64_t mix_seed(uint64_t x);

}  // namespace surfsynth
