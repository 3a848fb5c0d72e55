#pragma once
// The one data type both sides of the method share (docs/design.md "Vocabulary"): a hierarchy of
// triangulations in which every face of level k has four children at level k+1, one centre child and
// three corner children, and a black/white colour. The analysis side (triangular grids made from the
// sample, image_grid.hpp) and the synthesis side (remeshed, butterfly-subdivided surface) both build
// one; pyramids, neighbourhoods and sampling are written against this type only.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace surfsynth {

using Vec3 = std::array<double, 3>;
using Triangle = std::array<int32_t, 3>;
using Rgb = std::array<float, 3>;
// One RGB value per face of a level, #F entries (contiguous, so it maps to an (F, 3) float32 array).
using FaceValues = std::vector<Rgb>;

inline constexpr int32_t kNone = -1;

// Child slots in Level::children: the centre child, then the corner child at each parent vertex.
enum ChildSlot : int { kCentre = 0, kCornerAtV0 = 1, kCornerAtV1 = 2, kCornerAtV2 = 3 };

// Colours (§4.4). A face's colour is white (0) or black (1); edge-adjacent faces differ.
inline constexpr uint8_t kWhite = 0;
inline constexpr uint8_t kBlack = 1;

// One triangulation. Faces are counter-clockwise seen from outside (the analysis plane is seen from +z).
// Local edge e of face f runs from faces[f][e] to faces[f][(e+1)%3].
struct Level {
  std::vector<Vec3> positions;                 // #V vertex positions
  std::vector<Triangle> faces;                 // #F vertex indices, ccw
  std::vector<std::array<int32_t, 3>> twins;   // #F: per local edge, 3*g + l of the same edge in the
                                               // neighbouring face g, or kNone on the boundary
  std::vector<Vec3> centroids;                 // #F
  std::vector<double> areas;                   // #F
  std::vector<uint8_t> boundary_vertices;      // #V: 1 if the vertex lies on a boundary edge
  std::vector<int32_t> parents;                // #F: face of level k-1, kNone at level 0
  std::vector<std::array<int32_t, 4>> children;  // #F: {centre, corner@v0, corner@v1, corner@v2} at
                                                  // level k+1; empty at the finest level
  std::vector<uint8_t> parity;                // #F kWhite/kBlack; empty when not 2-coloured
  std::vector<std::array<uint8_t, 3>> creases;  // #F: per local edge, 1 on a feature line (the surface is
                                                // sharp there; both sides marked); empty: no creases
  std::vector<uint8_t> corner_vertices;         // #V: 1 where feature lines meet, end or turn; empty with
                                                // no creases
  bool has_creases() const { return !creases.empty(); }

  int32_t face_count() const { return static_cast<int32_t>(faces.size()); }
  int32_t vertex_count() const { return static_cast<int32_t>(positions.size()); }
  bool has_parity() const { return !parity.empty(); }
};

struct Hierarchy {
  std::vector<Level> levels;  // levels[0] is the coarsest (G0), levels.back() the finest

  int level_count() const { return static_cast<int>(levels.size()); }
  std::vector<int64_t> face_counts() const;
  // True when every level carries a proper 2-colouring (the paper's upsampling can be used).
  bool has_parity() const;
};

// A halfedge of a face list by its undirected edge.
struct HalfedgeKey {
  uint64_t key;  // (min vertex << 32) | max vertex
  int32_t id;    // 3 * face + local edge
};

// The 3F halfedges of `faces` sorted by key, then id: the halves of one edge are neighbours.
std::vector<HalfedgeKey> sorted_halfedges(const std::vector<Triangle>& faces);

// Computes twins, centroids, areas and boundary flags of a level from its positions and faces.
// Throws InputError if an edge is shared by more than two faces or used twice in the same direction.
void complete_level(Level& level);

// Colours the children of `parent` into `child` (§4.4): centre keeps the parent's colour, corners take
// the opposite. Requires parent.parity and parent.children; child.parents must be filled.
void inherit_parity(const Level& parent, Level& child);

// 2-colours a level by breadth-first search over its dual graph, one component at a time (white at the
// root). Returns false (and leaves colours empty) when some interior edge joins two faces of the same
// colour, i.e. the dual graph is not bipartite.
bool parity_by_bfs(Level& level);

// Checks every structural invariant (sizes, twin symmetry, parent/child consistency, corner children
// touching exactly their parent vertex, colours alternating across interior edges) and returns a list
// of violations, empty when all hold. Used by tests and as a debug aid, never on hot paths.
std::vector<std::string> check_hierarchy(const Hierarchy& h);

}  // namespace surfsynth
