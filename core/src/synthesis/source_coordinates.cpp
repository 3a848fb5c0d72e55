#include "surfsynth/synthesis/source_coordinates.hpp"

#include <tbb/parallel_for.h>

#include <atomic>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"

namespace surfsynth {

namespace {

int local_index(const Triangle& t, int32_t v) { return t[0] == v ? 0 : t[1] == v ? 1 : t[2] == v ? 2 : -1; }

bool contains(const Triangle& t, int32_t v) { return local_index(t, v) >= 0; }

int mod3(int x) { return ((x % 3) + 3) % 3; }

// A point of grid `grid`'s sample plane in the input image: the plane point (X, Y) is the prepared
// sample's point (X, m - Y); grid 1 holds that sample rotated by 90 degrees, whose point (u, v) is the
// original's (m - v, u) = (Y, X).
std::array<float, 2> plane_to_input(int grid, double X, double Y, int32_t m, const SampleFrame& frame) {
  const double x = grid == 0 ? X : Y;
  const double y = grid == 0 ? m - Y : X;
  return {float(x * frame.scale + frame.offset_x), float(y * frame.scale + frame.offset_y)};
}

}  // namespace

std::vector<std::array<int8_t, 4>> child_anchors(const Level& parent, const Level& child) {
  SURFSYNTH_CHECK(parent.children.size() == parent.faces.size(), "child_anchors needs a level with children");
  std::vector<std::array<int8_t, 4>> anchors(parent.faces.size());
  std::atomic<bool> broken{false};
  tbb::parallel_for(int32_t(0), parent.face_count(), [&](int32_t f) {
    const auto& c = parent.children[f];
    const Triangle& centre = child.faces[c[kCentre]];
    for (int s = 1; s < 4; ++s) {
      const Triangle& corner = child.faces[c[s]];
      int found = -1;
      for (int l = 0; l < 3; ++l)
        if (!contains(centre, corner[l])) found = l;
      anchors[f][s] = int8_t(found);
      broken = broken || found < 0;
    }
    int found = -1;
    for (int l = 0; l < 3; ++l)
      if (contains(child.faces[c[kCornerAtV0]], centre[l]) && contains(child.faces[c[kCornerAtV1]], centre[l])) found = l;
    anchors[f][kCentre] = int8_t(found);
    broken = broken || found < 0;
  });
  SURFSYNTH_CHECK(!broken, "children do not share vertices as a 1-to-4 split does");
  return anchors;
}

ChildFrames child_frames(const Level& parent, const Level& child) {
  return ChildFrames{&parent, &child, child_anchors(parent, child)};
}

Sources inherit_sources(const ChildFrames& surface, const ChildFrames& lattice, const Sources& parent) {
  const int32_t lattice_parent_faces = lattice.parent->face_count();
  const int32_t lattice_child_faces = lattice.child->face_count();
  Sources out;
  out.id.assign(surface.child->faces.size(), kNone);
  out.rotation.assign(surface.child->faces.size(), 0);
  tbb::parallel_for(int32_t(0), parent.size(), [&](int32_t i) {
    if (parent.id[i] == kNone) return;
    const int32_t grid = parent.id[i] / lattice_parent_faces, j = parent.id[i] % lattice_parent_faces;
    const int rho = parent.rotation[i];
    const auto& mine = surface.parent->children[i];
    const auto& theirs = lattice.parent->children[j];
    const auto& a = surface.anchors[i];
    const auto& b = lattice.anchors[j];
    // Centre: my vertex on edge 0 is its anchor; it lies on their edge rho, at their anchor + rho.
    out.id[mine[kCentre]] = grid * lattice_child_faces + theirs[kCentre];
    out.rotation[mine[kCentre]] = int8_t(mod3(b[kCentre] + rho - a[kCentre]));
    for (int v = 0; v < 3; ++v) {
      const int w = (v + rho) % 3;
      out.id[mine[1 + v]] = grid * lattice_child_faces + theirs[1 + w];
      out.rotation[mine[1 + v]] = int8_t(mod3(b[1 + w] - a[1 + v]));
    }
  });
  return out;
}

Proposal coherent_proposal(const Level& surface, const Level& lattice, const Sources& sources, int32_t face,
                           int edge, std::string_view code) {
  const int32_t there = walk_halfedge(surface, face, edge, code);
  if (there == kNone || walk_back(surface, there, code) != 3 * face + edge) return {};
  const int32_t n = there / 3;
  const int32_t src = sources.id[n];
  if (src == kNone) return {};
  const int32_t nf = lattice.face_count();
  const int32_t grid = src / nf, j = src % nf;
  const int rho = sources.rotation[n];
  const int32_t back = walk_back(lattice, 3 * j + (there % 3 + rho) % 3, code);
  if (back == kNone) return {};
  return Proposal{grid * nf + back / 3, int8_t(mod3(back % 3 - edge))};
}

double coherence(const Level& surface, const Level& lattice, const Sources& sources) {
  std::atomic<int64_t> pairs{0}, continued{0};
  tbb::parallel_for(int32_t(0), surface.face_count(), [&](int32_t i) {
    int64_t p = 0, c = 0;
    for (int e = 0; e < 3; ++e) {
      if (surface.twins[i][e] == kNone || sources.id[i] == kNone) continue;
      ++p;
      const Proposal q = coherent_proposal(surface, lattice, sources, i, e, "");
      c += q.id == sources.id[i] && q.rotation == sources.rotation[i];
    }
    pairs += p;
    continued += c;
  });
  return pairs == 0 ? 0.0 : double(continued) / double(pairs);
}

CornerCoordinates source_corners(const Level& lattice, int32_t m, const SampleFrame& frame, const Sources& sources) {
  const int32_t nf = lattice.face_count();
  CornerCoordinates out(sources.id.size());
  tbb::parallel_for(int32_t(0), sources.size(), [&](int32_t i) {
    const int32_t src = sources.id[i];
    if (src == kNone) {
      out[i] = {};
      return;
    }
    const int32_t grid = src / nf, j = src % nf;
    for (int c = 0; c < 3; ++c) {
      const Vec3& p = lattice.positions[lattice.faces[j][(c + sources.rotation[i]) % 3]];
      out[i][c] = plane_to_input(grid, p[0], p[1], m, frame);
    }
  });
  return out;
}

CornerCoordinates copy_corners(const Level& surface, const Level& lattice, int32_t m, const SampleFrame& frame,
                               const Sources& sources, double scale) {
  SURFSYNTH_CHECK(sources.copy.size() == sources.id.size(), "copy_corners needs copy frames");
  const int32_t nf = lattice.face_count();
  CornerCoordinates out(sources.id.size());
  tbb::parallel_for(int32_t(0), sources.size(), [&](int32_t i) {
    if (sources.id[i] == kNone) {
      out[i] = {};
      return;
    }
    const int grid = sources.id[i] / nf;
    const FaceFrame f = face_frame(surface, i);
    for (int c = 0; c < 3; ++c) {
      const auto p = map_point(f, sources.copy[i], scale, surface.positions[surface.faces[i][c]]);
      out[i][c] = plane_to_input(grid, p[0], p[1], m, frame);
    }
  });
  return out;
}

Sources inherit_unfolded(const ChildFrames& surface, const ChildFrames& lattice, const Sources& parent, double scale,
                         const std::vector<float>* axis_angles, bool realign) {
  Sources out = inherit_sources(surface, lattice, parent);
  out.copy.resize(out.id.size());
  const SampleBounds bounds = sample_bounds(*lattice.child);
  tbb::parallel_for(int32_t(0), parent.size(), [&](int32_t i) {
    if (parent.id[i] == kNone) return;
    const FaceFrame from = face_frame(*surface.parent, i);
    const int32_t child_faces = lattice.child->face_count();
    for (int32_t c : surface.parent->children[i]) {
      const FaceFrame to = face_frame(*surface.child, c);
      const CopyFrame copy = continue_copy(from, parent.copy[i], to, scale);
      out.copy[c] = continued_or_fresh_copy(&copy, bounds, *surface.child, c, to, *lattice.child,
                                            out.id[c] % child_faces, out.id[c] / child_faces, out.rotation[c],
                                            axis_angles ? (*axis_angles)[c] : NAN, realign);
    }
  });
  return out;
}

Sources inherit_copies(const ChildFrames& surface, const ChildFrames& lattice, const LatticeCells& child_cells,
                       const Sources& parent, double scale, const std::vector<float>* axis_angles) {
  Sources out = inherit_sources(surface, lattice, parent);
  out.copy.resize(out.id.size());
  const Level& child = *surface.child;
  const Level& grid_child = *lattice.child;
  const int32_t parent_faces = lattice.parent->face_count(), child_faces = grid_child.face_count();
  tbb::parallel_for(int32_t(0), parent.size(), [&](int32_t i) {
    if (parent.id[i] == kNone) return;
    const int grid = parent.id[i] / parent_faces;
    const FaceFrame from = face_frame(*surface.parent, i);
    for (int32_t c : surface.parent->children[i]) {
      const FaceFrame to = face_frame(child, c);
      const CopyFrame copy = continue_copy(from, parent.copy[i], to, scale);
      const Snap snap = snap_copy(child_cells, child, c, to, grid_child, copy);
      if (snap.face != kNone) {
        out.id[c] = grid * child_faces + snap.face;
        out.rotation[c] = snap.rotation;
        out.copy[c] = copy;
      } else {
        out.copy[c] = aligned_fresh_copy(child, c, to, grid_child, out.id[c] % child_faces, out.id[c] / child_faces,
                                         out.rotation[c], axis_angles ? (*axis_angles)[c] : NAN);
      }
    }
  });
  return out;
}

}  // namespace surfsynth
