#include "surfsynth/synthesis/neighbourhood.hpp"

#include <tbb/parallel_for.h>

#include "surfsynth/base/errors.hpp"

namespace surfsynth {

namespace {

// Walk codes of one sector (§5.1; docs/design.md "Neighbourhoods"): the first 4 are vertex ring 1, all 12
// rings 1 and 2.
constexpr std::string_view kSectorCodes[12] = {"",   "n",   "p",   "nn",  "np",   "pn",
                                               "nnp", "npn", "npp", "pnp", "nnpn", "nnpp"};

}  // namespace

int32_t walk_halfedge(const Level& level, int32_t face, int edge, std::string_view code) {
  int32_t t = level.twins[face][edge];
  for (char step : code) {
    if (t == kNone) return kNone;
    const int32_t g = t / 3, l = t % 3;
    t = level.twins[g][step == 'n' ? (l + 1) % 3 : (l + 2) % 3];
  }
  return t;
}

int32_t walk(const Level& level, int32_t face, int edge, std::string_view code) {
  const int32_t t = walk_halfedge(level, face, edge, code);
  return t == kNone ? kNone : t / 3;
}

int32_t walk_back(const Level& level, int32_t halfedge, std::string_view code) {
  int32_t t = level.twins[halfedge / 3][halfedge % 3];
  for (auto step = code.rbegin(); step != code.rend(); ++step) {
    if (t == kNone) return kNone;
    const int32_t g = t / 3, l = t % 3;
    // Entered by the edge the forward step left by: 'n' left by l + 1, so going back leaves by l + 2.
    t = level.twins[g][*step == 'n' ? (l + 2) % 3 : (l + 1) % 3];
  }
  return t;
}

std::string_view sector_code(int index) { return kSectorCodes[index]; }

namespace {

// Rows for `count` faces, row t for face_of(t).
template <class FaceOf>
Neighbourhoods neighbourhood_rows(const Level& level, int size, int32_t count, const FaceOf& face_of) {
  if (size != kSmallNeighbourhood && size != kLargeNeighbourhood)
    throw InputError("neighbourhood size must be 12 or 36, got " + std::to_string(size));
  Neighbourhoods n;
  n.size = size;
  const int p = size / 3;
  n.faces.resize(static_cast<size_t>(count) * size);
  tbb::parallel_for(int32_t(0), count, [&](int32_t t) {
    const int32_t f = face_of(t);
    int32_t* out = n.faces.data() + static_cast<size_t>(t) * size;
    for (int s = 0; s < 3; ++s)
      for (int q = 0; q < p; ++q) out[s * p + q] = walk(level, f, kSectorEdge[s], kSectorCodes[q]);
  });
  return n;
}

}  // namespace

Neighbourhoods build_neighbourhoods(const Level& level, int size) {
  return neighbourhood_rows(level, size, level.face_count(), [](int32_t f) { return f; });
}

Neighbourhoods build_neighbourhoods(const Level& level, int size, const std::vector<int32_t>& faces) {
  for (int32_t f : faces)
    if (f < 0 || f >= level.face_count()) throw InputError("face index out of range");
  return neighbourhood_rows(level, size, int32_t(faces.size()), [&](int32_t t) { return faces[size_t(t)]; });
}

std::vector<uint8_t> eligible_faces(const Level& level, const Neighbourhoods& n) {
  std::vector<uint8_t> eligible(level.faces.size(), 0);
  auto touches_boundary = [&](int32_t f) {
    for (int32_t v : level.faces[f])
      if (level.boundary_vertices[v]) return true;
    return false;
  };
  tbb::parallel_for(int32_t(0), level.face_count(), [&](int32_t f) {
    if (touches_boundary(f)) return;
    const int32_t* nb = n.of(f);
    for (int q = 0; q < n.size; ++q)
      if (nb[q] == kNone || touches_boundary(nb[q])) return;
    eligible[f] = 1;
  });
  return eligible;
}

}  // namespace surfsynth
