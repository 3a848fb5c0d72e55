#pragma once
// Source coordinates, what every synthesized face copies (an analysis face of one of the two grids
// and the rotation of the copy). They exist so that picks can continue each other (coherent patches),
// children can start from their parent's copy, and rendering can read the user's own pixels.
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "surfsynth/synthesis/coherent/copy_frames.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/image/lattice_cells.hpp"
#include "surfsynth/image/image_grid.hpp"

namespace surfsynth {

// Where the faces of one surface level copy from. id = grid * F_k + lattice face (F_k: faces of the
// lattice level), kNone when not chosen. rotation rho: surface vertex v of the face lies on analysis
// vertex (v + rho) % 3 of its source (so local edge e lies on analysis edge (e + rho) % 3).
struct Sources {
  std::vector<int32_t> id;
  std::vector<int8_t> rotation;
  std::vector<CopyFrame> copy;  // geometric continuation only (copy_frames.hpp): the copy as a similarity

  int32_t size() const { return static_cast<int32_t>(id.size()); }
};

// Per face of `parent`, the local vertex (0..2) of each child {centre, @v0, @v1, @v2} that anchors its
// orientation: a corner child's vertex on its parent's corner; the centre child's vertex on the
// parent's edge 0 (the one it shares with the corner children at v0 and v1). Purely combinatorial, so
// it serves the subdivided surface and the lattice alike.
std::vector<std::array<int8_t, 4>> child_anchors(const Level& parent, const Level& child);

// One hierarchy level's connectivity and anchors, as inherit_sources needs them.
struct ChildFrames {
  const Level* parent = nullptr;
  const Level* child = nullptr;
  std::vector<std::array<int8_t, 4>> anchors;
};
ChildFrames child_frames(const Level& parent, const Level& child);

// Sources of the children from their parents' (before sampling a level: a kept pick stays continuous).
// The centre child copies its parent source's centre child, the corner child at surface vertex v the
// corner child at analysis vertex v + rho, each rotated so that the copy continues across the level.
Sources inherit_sources(const ChildFrames& surface, const ChildFrames& lattice, const Sources& parent);

// The same for copies held as similarities (parent.copy filled): each child extends its parent's map
// and snaps to the child lattice level (its cells: `child_cells`); where that leaves the lattice it keeps
// the combinatorial child (aligned as inherit_unfolded's fresh copies with axis_angles).
Sources inherit_copies(const ChildFrames& surface, const ChildFrames& lattice, const LatticeCells& child_cells,
                       const Sources& parent, double scale, const std::vector<float>* axis_angles = nullptr);

// inherit_sources, with each child's similarity its parent's extended to it (no snapping).
// axis_angles: the child level's (copy_frames.hpp), to align the copies that start afresh; or nullptr.
// realign: such fresh copies may change rotation to align (continued_or_fresh_copy; framed matching).
Sources inherit_unfolded(const ChildFrames& surface, const ChildFrames& lattice, const Sources& parent, double scale,
                         const std::vector<float>* axis_angles = nullptr, bool realign = false);

// The source face i would have if it continued the copy of its neighbour n = walk(i, edge, code): the
// analysis face that stands to source(n) as i stands to n, found by walking back from source(n) on
// the lattice through source(n)'s rotation. kNone (id) when the walk leaves either mesh, does not
// lead back to i (next to an irregular vertex), or n has no source yet.
struct Proposal {
  int32_t id = kNone;
  int8_t rotation = 0;
};
Proposal coherent_proposal(const Level& surface, const Level& lattice, const Sources& sources, int32_t face,
                           int edge, std::string_view code);

// The share of interior edges of `surface` whose two faces continue each other's copy (the same
// grid and rotation, and sources adjacent exactly as the faces are): 1 for a verbatim copy.
double coherence(const Level& surface, const Level& lattice, const Sources& sources);

// Corner positions of each face's copy in the input image the user gave (pixels, x right, y down,
// origin at the top-left; grid 1 mapped back through its 90 degree rotation): corners[f][c] is where
// surface corner c of face f reads. lattice is the lattice level the sources index, m the sample side.
using CornerCoordinates = std::vector<std::array<std::array<float, 2>, 3>>;
CornerCoordinates source_corners(const Level& lattice, int32_t m, const SampleFrame& frame, const Sources& sources);

// The same through the copies' similarities (sources.copy filled) of the faces of `surface`.
CornerCoordinates copy_corners(const Level& surface, const Level& lattice, int32_t m, const SampleFrame& frame,
                               const Sources& sources, double scale);

}  // namespace surfsynth
