#pragma once
// Feature lines of the input surface (creases of a hard-surface model): edges where the surface
// turns sharply, found by dihedral angle or given by the caller, and the corners where such lines
// meet, end, turn sharply or reach the boundary. Remeshing keeps them (a feature vertex moves only
// along its line, a corner not at all; Botsch and Kobbelt 2004), and the butterfly subdivision
// treats them as creases (the boundary 4-point rule along them; Zorin, Schroeder and Sweldens 1996,
// Biermann, Levin and Zorin 2000). `FeatureCurves` is the input's lines as curves to move along.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/base/option_fields.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

// Faces meeting at more than this dihedral angle (between their normals) make a feature edge. Chosen
// from the measured spread: a smooth mesh's largest dihedral angles stay below 30 degrees (the
// bunny 29, spot 27, the 40-segment sphere 9) while machined edges are 45 degrees (a chamfer) to 90.
constexpr double kDefaultFeatureAngle = 40.0;

// A detected feature line (a connected set of edges sharper than the angle) must also be this many
// times sharper than its flanks, in the median over its edges: an edge's flanks are the other edges of
// its two faces that are not sharp themselves, measured by their mean angle. A modelled crease has
// flat or finely tessellated flanks (the procedural solids: no flank angle; a 12-sided cylinder's rim:
// 25 times), a scan's crest and a low-poly model's facets bend their surroundings nearly as much
// (the shared scans' lines: at most 14 times, Suzanne's 6 in the median).
constexpr double kCreaseContrast = 20.0;

// Detected feature lines (connected sets of feature edges) shorter than this many base edges are
// dropped: a base that coarse cannot keep them (a fold of a scan, a short scratch). Lines the caller
// gives are always kept.
constexpr double kMinLineEdges = 6.0;

// Detected lines with more corners than one per this many base edges of their length are dropped:
// a scan's ragged crest zigzags (turns by more than kCornerTurnAngle) every few input edges, a modelled
// crease only where its lines meet (the shared scans' lines: 20 corners on 26 edges of the bunny).
constexpr double kMinCornerSpacing = 2.0;

// Two detected lines leaving a corner closer than this (measured half a base edge along them) are
// one too many: the face between them could not be wider. The shorter one is dropped.
constexpr double kMinJunctionAngle = 25.0;

// Detected chains between two corners shorter than this many base edges are dropped (two corners
// closer than that cannot both be base vertices with well-shaped faces around them).
constexpr double kMinChainEdges = 0.5;

// A feature line turning by more than this at a vertex makes a corner there (a notch's inner corner
// on one line); a circle of 12 or more segments turns by at most 30 degrees per vertex.
constexpr double kCornerTurnAngle = 40.0;

using Edge = std::array<int32_t, 2>;

// The key of the undirected edge (a, b): the same for (b, a).
inline uint64_t edge_key(int32_t a, int32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// Which feature lines are kept: Auto, found by dihedral angle plus the given edges; Edges, the given
// edges only; Off, none (plain smooth remeshing).
enum class FeatureMode { Auto, Edges, Off };
inline constexpr std::array<ModeName<FeatureMode>, 3> kFeatureModes{
    {{FeatureMode::Auto, "auto"}, {FeatureMode::Edges, "edges"}, {FeatureMode::Off, "off"}}};
inline const auto& mode_names(FeatureMode*) { return kFeatureModes; }

struct FeatureOptions {
  FeatureMode mode = FeatureMode::Auto;
  double angle_deg = kDefaultFeatureAngle;  // dihedral threshold of Auto, in (0, 180)
};

// Feature edges and corners of one mesh, by its vertex indices.
struct FeatureLines {
  std::vector<Edge> edges;       // interior edges, each once, (a, b) with a < b
  std::vector<int32_t> corners;  // vertices, ascending
  bool empty() const { return edges.empty(); }
};

// Feature edges of (positions, faces) by `options` (a validated manifold mesh): in mode "auto", the
// interior edges sharper than options.angle_deg, in lines kCreaseContrast times sharper than their
// flanks and at least `min_line_length` long; plus `given`, the options' edges already in this mesh's
// vertex numbers (boundary edges among them are dropped: the boundary is kept anyway), the caller's
// marked edges.
// Throws InputError for a bad mode or angle.
FeatureLines find_feature_lines(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                                const FeatureOptions& options, const std::vector<Edge>& given,
                                double min_line_length = 0.0);

// The corners of a set of feature edges: vertices with one or with three or more feature edges, on a
// feature and on the boundary (`boundary_vertices`, as Level has them), or where a line turns by more
// than kCornerTurnAngle.
std::vector<int32_t> feature_corners(const std::vector<Vec3>& positions, const std::vector<uint8_t>& boundary_vertices,
                                     const std::vector<Edge>& edges);

// The input's feature lines as polylines to move along: chains from corner to corner, and closed
// loops without corners, each parametrised by arc length.
class FeatureCurves {
 public:
  FeatureCurves() = default;
  FeatureCurves(const std::vector<Vec3>& positions, const FeatureLines& lines);

  bool empty() const { return curves_.empty(); }
  struct Place {
    int32_t curve = kNone;
    double s = 0;  // arc length from the curve's first point
  };
  Place locate(const Vec3& p) const;  // the closest curve point of p
  Vec3 closest(const Vec3& p) const;
  // The point halfway along the curve between a and b; the closest curve point to their midpoint
  // when they are not on one curve.
  Vec3 midpoint(const Vec3& a, const Vec3& b) const;
  // Arc length between a and b along their curve, +infinity if they are not on one curve.
  double arc(const Vec3& a, const Vec3& b) const;
  // p moved `step` of the way, along its curve, to halfway between its curve neighbours a and b.
  Vec3 slide_between(const Vec3& p, const Vec3& a, const Vec3& b, double step) const;

 private:
  struct Curve {
    std::vector<Vec3> points;  // in order; a closed curve does not repeat its first point
    std::vector<double> arc;   // arc length at each point, then the total
    bool closed = false;
  };
  Vec3 point_at(const Curve& c, double s) const;
  // Arc position of q on curve c: a curve end q stands on (nearest `hint` when it is both ends), or
  // its closest point when that is on c; false otherwise.
  bool place_on(int32_t curve, const Vec3& q, double hint, double& s) const;
  double signed_arc(const Curve& c, double from, double to) const;

  std::vector<Curve> curves_;
  ClosestPointTree tree_;                 // the curves' segments
  std::vector<int32_t> segment_curve_;    // per segment: its curve
  std::vector<int32_t> segment_index_;    // per segment: index of its first point in the curve
  double tolerance2_ = 0;                 // squared distance under which two points are one
};

}  // namespace surfsynth
