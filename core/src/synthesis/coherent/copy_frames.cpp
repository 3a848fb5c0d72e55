#include "surfsynth/synthesis/coherent/copy_frames.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {

namespace {

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

FaceFrame face_frame(const Level& level, int32_t f) {
  const Vec3& a = level.positions[level.faces[f][0]];
  const Vec3& b = level.positions[level.faces[f][1]];
  const Vec3& c = level.positions[level.faces[f][2]];
  const Vec3 e1 = sub(b, a), e2 = sub(c, a);
  Vec3 n = cross(e1, e2);
  const double ln = std::sqrt(dot(n, n)), l1 = std::sqrt(dot(e1, e1));
  FaceFrame fr;
  fr.origin = level.centroids[f];
  if (!(ln > 0) || !(l1 > 0)) {
    fr.t1 = {1, 0, 0};
    fr.t2 = {0, 1, 0};
    return fr;
  }
  for (int k = 0; k < 3; ++k) fr.t1[k] = e1[k] / l1, n[k] /= ln;
  fr.t2 = cross(n, fr.t1);
  return fr;
}

std::array<double, 2> map_point(const FaceFrame& face, const CopyFrame& copy, double scale, const Vec3& p) {
  const Vec3 d = sub(p, face.origin);
  const double u = dot(d, face.t1), v = dot(d, face.t2);
  const double c = pmath::cos(copy.angle) * scale, s = pmath::sin(copy.angle) * scale;
  return {copy.x + c * u - s * v, copy.y + s * u + c * v};
}

CopyFrame continue_copy(const FaceFrame& from, const CopyFrame& copy, const FaceFrame& to, double scale) {
  const auto at = map_point(from, copy, scale, to.origin);
  // to's first axis seen in from's frame (the planes of neighbouring faces nearly agree).
  const double turn = pmath::atan2(dot(to.t1, from.t2), dot(to.t1, from.t1));
  return CopyFrame{float(at[0]), float(at[1]), float(wrap(copy.angle + turn))};
}

double copy_angle(const Level& surface, int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j, int rho) {
  double q[3][2], p[3][2], qc[2] = {0, 0}, pc[2] = {0, 0};
  for (int c = 0; c < 3; ++c) {
    const Vec3 d = sub(surface.positions[surface.faces[i][c]], frame.origin);
    q[c][0] = dot(d, frame.t1), q[c][1] = dot(d, frame.t2);
    const Vec3& l = lattice.positions[lattice.faces[j][(c + rho) % 3]];
    p[c][0] = l[0], p[c][1] = l[1];
    for (int k = 0; k < 2; ++k) qc[k] += q[c][k] / 3, pc[k] += p[c][k] / 3;
  }
  double dots = 0, crosses = 0;
  for (int c = 0; c < 3; ++c) {
    const double u = q[c][0] - qc[0], v = q[c][1] - qc[1], x = p[c][0] - pc[0], y = p[c][1] - pc[1];
    dots += u * x + v * y;
    crosses += u * y - v * x;
  }
  return pmath::atan2(crosses, dots);
}

Snap snap_copy(const LatticeCells& cells, const Level& surface, int32_t i, const FaceFrame& frame,
               const Level& lattice, const CopyFrame& copy) {
  Snap snap;
  snap.face = cells.face_at(copy.x, copy.y);
  if (snap.face == kNone) return snap;
  double best = INFINITY;
  for (int rho = 0; rho < 3; ++rho) {
    const double off = std::abs(wrap(copy_angle(surface, i, frame, lattice, snap.face, rho) - copy.angle));
    if (off < best) best = off, snap.rotation = int8_t(rho);
  }
  return snap;
}

CopyFrame fresh_copy(const Level& surface, int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j, int rho) {
  const Vec3& c = lattice.centroids[j];
  return CopyFrame{float(c[0]), float(c[1]), float(copy_angle(surface, i, frame, lattice, j, rho))};
}

double turn_to_aligned(double angle, double axis_angle, int grid) {
  const double alpha = angle + axis_angle;
  const double shown = grid == 0 ? 0.0 : M_PI / 2;  // the image's turn at alpha = 0
  const double a = std::remainder(shown - alpha, 2 * M_PI), b = std::remainder(shown - M_PI / 2 - alpha, 2 * M_PI);
  return std::abs(a) <= std::abs(b) ? a : b;
}

CopyFrame aligned_fresh_copy(const Level& surface, int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j,
                             int grid, int rho, float axis_angle) {
  CopyFrame copy = fresh_copy(surface, i, frame, lattice, j, rho);
  if (std::isnan(axis_angle)) return copy;
  const double turn = turn_to_aligned(copy.angle, axis_angle, grid);
  if (std::abs(turn) <= kAlignedFreshTurn) copy.angle = float(wrap(copy.angle + turn));
  return copy;
}

double StartTurns::of(int32_t j, int grid, int rho) {
  const Triangle& t = lattice_.faces[j];
  const Vec3 first = sub(lattice_.positions[t[1]], lattice_.positions[t[0]]);
  const int up = std::abs(first[1]) < std::abs(first[0]);  // up faces start along a row, down faces across
  double& angle = angle_[up][rho];
  if (std::isnan(angle)) angle = copy_angle(surface_, i_, frame_, lattice_, j, rho);
  return std::abs(turn_to_aligned(angle, axis_angle_, grid));
}

int StartTurns::most_aligned(int32_t j, int grid, int rho) {
  int best = rho;
  for (int r = 0; r < 3; ++r)
    if (of(j, grid, r) < of(j, grid, best)) best = r;
  return best;
}

SampleBounds sample_bounds(const Level& lattice) {
  SURFSYNTH_CHECK(lattice.face_count() > 0, "empty lattice level");
  SampleBounds b{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const Vec3& c : lattice.centroids) {
    b.x0 = std::min(b.x0, c[0]), b.y0 = std::min(b.y0, c[1]);
    b.x1 = std::max(b.x1, c[0]), b.y1 = std::max(b.y1, c[1]);
  }
  const Triangle& t = lattice.faces[0];
  const double edge = length(sub(lattice.positions[t[1]], lattice.positions[t[0]]));
  return {b.x0 + edge, b.y0 + edge, b.x1 - edge, b.y1 - edge};
}

bool copy_over_sample(const CopyFrame& copy, const SampleBounds& bounds) {
  return copy.x >= bounds.x0 && copy.x <= bounds.x1 && copy.y >= bounds.y0 && copy.y <= bounds.y1;
}

CopyFrame continued_or_fresh_copy(const CopyFrame* continued, const SampleBounds& bounds, const Level& surface,
                                  int32_t i, const FaceFrame& frame, const Level& lattice, int32_t j, int grid,
                                  int8_t& rho, float axis_angle, bool realign) {
  if (continued && copy_over_sample(*continued, bounds)) return *continued;
  if (realign && !std::isnan(axis_angle)) {
    auto turn = [&](int r) { return std::abs(turn_to_aligned(copy_angle(surface, i, frame, lattice, j, r), axis_angle, grid)); };
    if (turn(rho) > kAlignedFreshTurn) {
      int best = rho;
      for (int r = 0; r < 3; ++r)
        if (turn(r) < turn(best)) best = r;
      rho = int8_t(best);
    }
  }
  return aligned_fresh_copy(surface, i, frame, lattice, j, grid, rho, axis_angle);
}

double copy_scale(const Level& surface_finest, const Level& lattice_finest) {
  auto mean = [](const std::vector<double>& a) { return a.empty() ? 0.0 : std::accumulate(a.begin(), a.end(), 0.0) / a.size(); };
  const double s = mean(surface_finest.areas), l = mean(lattice_finest.areas);
  return s > 0 ? std::sqrt(l / s) : 1.0;
}

}  // namespace surfsynth
