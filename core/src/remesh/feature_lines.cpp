#include "surfsynth/remesh/feature_lines.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <unordered_set>

#include "surfsynth/base/disjoint_sets.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/vec3.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {
namespace {

Vec3 face_normal(const std::vector<Vec3>& p, const Triangle& t) {
  return normalised(cross(sub(p[t[1]], p[t[0]]), sub(p[t[2]], p[t[0]])));
}

// Feature neighbours of every vertex.
std::vector<std::vector<int32_t>> feature_adjacency(size_t vertex_count, const std::vector<Edge>& edges) {
  std::vector<std::vector<int32_t>> adjacent(vertex_count);
  for (const Edge& e : edges) {
    adjacent[e[0]].push_back(e[1]);
    adjacent[e[1]].push_back(e[0]);
  }
  return adjacent;
}

// The lines as vertex chains from corner to corner, and loops without corners (closed; the first
// vertex not repeated).
struct Chain {
  std::vector<int32_t> vertices;
  bool closed = false;
};
std::vector<Chain> feature_chains(size_t vertex_count, const FeatureLines& lines) {
  const auto adjacent = feature_adjacency(vertex_count, lines.edges);
  std::vector<uint8_t> corner(vertex_count, 0);
  for (int32_t c : lines.corners) corner[c] = 1;
  std::unordered_set<uint64_t> walked;
  std::vector<Chain> chains;
  // Walks from a along (a, b) until a corner, or back to the start; marks the edges walked.
  auto walk = [&](int32_t a, int32_t b) {
    Chain chain;
    chain.vertices = {a};
    int32_t prev = a, cur = b;
    walked.insert(edge_key(a, b));
    while (cur != a && !corner[cur]) {
      chain.vertices.push_back(cur);
      int32_t next = kNone;
      for (int32_t n : adjacent[cur])
        if (n != prev && !walked.count(edge_key(cur, n))) next = n;
      if (next == kNone) break;
      walked.insert(edge_key(cur, next));
      prev = cur, cur = next;
    }
    chain.closed = cur == a && !corner[a];
    if (!chain.closed) chain.vertices.push_back(cur);
    chains.push_back(std::move(chain));
  };
  for (int32_t c : lines.corners)
    for (int32_t n : adjacent[c])
      if (!walked.count(edge_key(c, n))) walk(c, n);
  for (const Edge& e : lines.edges)  // what is left are loops without corners
    if (!walked.count(edge_key(e[0], e[1]))) walk(e[0], e[1]);
  return chains;
}

double chain_length(const std::vector<Vec3>& p, const Chain& c) {
  double s = 0;
  for (size_t i = 1; i < c.vertices.size(); ++i) s += length(sub(p[c.vertices[i]], p[c.vertices[i - 1]]));
  return s;
}

// The direction in which chain c leaves its end `at_start ? first : last`, measured to its point
// `reach` along it (or its other end when shorter).
Vec3 leaving_direction(const std::vector<Vec3>& p, const Chain& c, bool at_start, double reach) {
  const size_t n = c.vertices.size();
  const Vec3& origin = p[c.vertices[at_start ? 0 : n - 1]];
  Vec3 far = origin;
  double s = 0;
  for (size_t k = 1; k < n; ++k) {
    const Vec3& q = p[c.vertices[at_start ? k : n - 1 - k]];
    s += length(sub(q, far));
    far = q;
    if (s >= reach) break;
  }
  return normalised(sub(far, origin));
}

}  // namespace

std::vector<int32_t> feature_corners(const std::vector<Vec3>& positions, const std::vector<uint8_t>& on_boundary,
                                     const std::vector<Edge>& edges) {
  const auto adjacent = feature_adjacency(positions.size(), edges);
  const double cos_turn = pmath::cos(kCornerTurnAngle * M_PI / 180.0);
  std::vector<int32_t> corners;
  for (size_t v = 0; v < positions.size(); ++v) {
    const auto& n = adjacent[v];
    if (n.empty()) continue;
    bool corner = n.size() != 2 || on_boundary[v];
    if (!corner) {
      const Vec3 in = normalised(sub(positions[v], positions[n[0]]));
      const Vec3 out = normalised(sub(positions[n[1]], positions[v]));
      corner = dot(in, out) < cos_turn;
    }
    if (corner) corners.push_back(int32_t(v));
  }
  return corners;
}

namespace {

// Rounds of drop_crowded_lines at most (each drops a chain or ends the pruning).
constexpr int kPruneRounds = 8;

// Mode "auto"'s feature edges (edge keys): sharper than `angle_deg`, in lines long enough for the base,
// far sharper than their flanks and not ragged.
std::unordered_set<uint64_t> detect_feature_edges(const Level& level, double angle_deg, double min_line_length) {
  const std::vector<Vec3>& positions = level.positions;
  const std::vector<Triangle>& faces = level.faces;
  std::unordered_set<uint64_t> chosen;
  // Dihedral angle (between the normals) per halfedge, -1 on the boundary.
  const int32_t nf = level.face_count();
  std::vector<Vec3> normal(nf);
  for (int32_t f = 0; f < nf; ++f) normal[f] = face_normal(positions, faces[f]);
  std::vector<double> angle(size_t(3) * nf, -1.0);
  for (int32_t h = 0; h < 3 * nf; ++h) {
    const int32_t t = level.twins[h / 3][h % 3];
    if (t != kNone) angle[h] = pmath::acos(std::clamp(dot(normal[h / 3], normal[t / 3]), -1.0, 1.0)) * 180.0 / M_PI;
  }
  auto sharp = [&](int32_t h) { return angle[h] > angle_deg; };
  std::vector<Edge> detected;
  std::vector<double> contrast;  // per detected edge: its angle over the mean angle of its flanks
  for (int32_t h = 0; h < 3 * nf; ++h) {
    const int32_t t = level.twins[h / 3][h % 3];
    if (t == kNone || t < h || !sharp(h)) continue;
    // The flanks: the other edges of both faces that are not sharp themselves.
    double flank = 0;
    int flanks = 0;
    for (const int32_t g : {h, t})
      for (int k = 1; k < 3; ++k) {
        const int32_t o = 3 * (g / 3) + (g % 3 + k) % 3;
        if (angle[o] >= 0 && !sharp(o)) flank += angle[o], ++flanks;
      }
    detected.push_back({faces[h / 3][h % 3], faces[h / 3][(h % 3 + 1) % 3]});
    contrast.push_back(flanks > 0 && flank > 0 ? angle[h] * flanks / flank : std::numeric_limits<double>::infinity());
  }
  // Lines too short for the base are dropped (connected sets of detected edges).
  DisjointSets sets(positions.size());
  for (const Edge& e : detected) sets.unite(e[0], e[1]);
  auto find = [&](int32_t v) { return sets.find(v); };
  std::vector<double> line_length(positions.size(), 0.0);
  std::vector<int32_t> line_corners(positions.size(), 0);
  for (const Edge& e : detected) line_length[find(e[0])] += length(sub(positions[e[0]], positions[e[1]]));
  for (int32_t c : feature_corners(positions, level.boundary_vertices, detected)) ++line_corners[find(c)];
  // The line's median contrast: a modelled crease is far sharper than its flanks along most of its
  // length (only near its corners do other creases' faces bend the flanks), a scan's crest or a
  // low-poly model's facets about as sharp as theirs.
  std::vector<std::vector<double>> line_contrast(positions.size());
  for (size_t i = 0; i < detected.size(); ++i) line_contrast[find(detected[i][0])].push_back(contrast[i]);
  std::vector<double> median(positions.size(), 0.0);
  for (size_t r = 0; r < positions.size(); ++r) {
    auto& c = line_contrast[r];
    if (c.empty()) continue;
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    median[r] = c[c.size() / 2];
  }
  // A line that turns or branches sharply more often than every few base edges is a scan's ragged
  // crest, not a crease a base that coarse can follow.
  const double corner_spacing = kMinCornerSpacing * min_line_length / kMinLineEdges;
  for (const Edge& e : detected) {
    const int32_t r = find(e[0]);
    if (median[r] >= kCreaseContrast && line_length[r] >= min_line_length &&
        line_length[r] >= corner_spacing * line_corners[r])
      chosen.insert(edge_key(e[0], e[1]));
  }
  return chosen;
}

// One round of the pruning: drops chains between two corners too short for the base and the shorter
// of two detected lines leaving a corner almost together (kMinJunctionAngle), then what is left of a
// detected line too short. Lines the caller gave (`user`) stay. False when nothing was dropped.
bool drop_crowded_lines(const std::vector<Vec3>& positions, const FeatureLines& lines,
                        const std::unordered_set<uint64_t>& user, double min_line_length,
                        std::unordered_set<uint64_t>& chosen) {
  const double cos_together = pmath::cos(kMinJunctionAngle * M_PI / 180.0);
  const std::vector<Chain> chains = feature_chains(positions.size(), lines);
  std::vector<std::vector<std::pair<size_t, bool>>> leaving(positions.size());  // (chain, from its start)
  for (size_t i = 0; i < chains.size(); ++i) {
    if (chains[i].closed) continue;
    leaving[chains[i].vertices.front()].push_back({i, true});
    leaving[chains[i].vertices.back()].push_back({i, false});
  }
  std::vector<uint8_t> drop(chains.size(), 0);
  auto given_chain = [&](const Chain& ch) {
    for (size_t k = 1; k < ch.vertices.size(); ++k)
      if (user.count(edge_key(ch.vertices[k - 1], ch.vertices[k]))) return true;
    return false;
  };
  // A chain between two corners shorter than kMinChainEdges base edges would pin two vertices that
  // close together, and the faces around them thin (Suzanne's eye rims at 9,500 faces: 7.7 degrees).
  const double base_edge = min_line_length / kMinLineEdges;
  for (size_t i = 0; i < chains.size(); ++i)
    if (!chains[i].closed && chain_length(positions, chains[i]) < kMinChainEdges * base_edge &&
        !given_chain(chains[i]))
      drop[i] = 1;
  for (int32_t c : lines.corners)
    for (size_t x = 0; x < leaving[c].size(); ++x)
      for (size_t y = x + 1; y < leaving[c].size(); ++y) {
        const auto [i, si] = leaving[c][x];
        const auto [j, sj] = leaving[c][y];
        if (i == j || drop[i] || drop[j]) continue;
        const double reach = 0.5 * base_edge;
        const Vec3 di = leaving_direction(positions, chains[i], si, reach);
        if (dot(di, leaving_direction(positions, chains[j], sj, reach)) < cos_together) continue;
        const size_t shorter = chain_length(positions, chains[i]) < chain_length(positions, chains[j]) ? i : j;
        if (!given_chain(chains[shorter])) drop[shorter] = 1;
      }
  bool dropped = false;
  for (size_t i = 0; i < chains.size(); ++i) {
    if (!drop[i]) continue;
    dropped = true;
    for (size_t k = 1; k < chains[i].vertices.size(); ++k)
      chosen.erase(edge_key(chains[i].vertices[k - 1], chains[i].vertices[k]));
  }
  if (!dropped) return false;
  // What is left of a detected line must still be long enough for the base (a needle's four edges
  // leave its tip together: one is left, alone too short to keep).
  DisjointSets sets(positions.size());
  for (const uint64_t k : chosen) sets.unite(int32_t(k >> 32), int32_t(k & 0xffffffffu));
  auto find = [&](int32_t v) { return sets.find(v); };
  std::vector<double> left(positions.size(), 0.0);
  std::vector<uint8_t> given_line(positions.size(), 0);
  for (const uint64_t k : chosen) {
    const int32_t a = int32_t(k >> 32), b = int32_t(k & 0xffffffffu);
    left[find(a)] += length(sub(positions[a], positions[b]));
    given_line[find(a)] |= user.count(k) > 0;
  }
  for (auto it = chosen.begin(); it != chosen.end();) {
    const int32_t r = find(int32_t(*it >> 32));
    it = !given_line[r] && left[r] < min_line_length ? chosen.erase(it) : std::next(it);
  }
  return true;
}

}  // namespace

FeatureLines find_feature_lines(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                                const FeatureOptions& options, const std::vector<Edge>& given,
                                double min_line_length) {
  if (!(options.angle_deg > 0 && options.angle_deg < 180))
    throw InputError("feature_angle must be in (0, 180) degrees, got " + std::to_string(options.angle_deg));
  FeatureLines lines;
  if (options.mode == FeatureMode::Off) return lines;
  Level level;
  level.positions = positions;
  level.faces = faces;
  complete_level(level);
  std::unordered_set<uint64_t> interior;
  std::unordered_set<uint64_t> chosen =
      options.mode == FeatureMode::Auto ? detect_feature_edges(level, options.angle_deg, min_line_length)
                             : std::unordered_set<uint64_t>{};
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int e = 0; e < 3; ++e)
      if (level.twins[f][e] != kNone) interior.insert(edge_key(faces[f][e], faces[f][(e + 1) % 3]));
  for (const Edge& e : given)
    if (interior.count(edge_key(e[0], e[1]))) chosen.insert(edge_key(e[0], e[1]));
  std::unordered_set<uint64_t> user;
  for (const Edge& e : given) user.insert(edge_key(e[0], e[1]));
  auto collect = [&] {
    lines.edges.clear();
    for (const uint64_t k : chosen) lines.edges.push_back({int32_t(k >> 32), int32_t(k & 0xffffffffu)});
    std::sort(lines.edges.begin(), lines.edges.end());
    lines.corners = feature_corners(positions, level.boundary_vertices, lines.edges);
  };
  collect();
  // Two detected lines leaving a corner almost together (the lips of a slit meeting at its end) would
  // pin a face of that tiny angle there: the shorter one goes (lines the caller gave stay). Each round
  // can leave new corners; the rounds are bounded.
  for (int round = 0; round < kPruneRounds && !lines.corners.empty(); ++round) {
    if (!drop_crowded_lines(positions, lines, user, min_line_length, chosen)) break;
    collect();
  }
  return lines;
}

FeatureCurves::FeatureCurves(const std::vector<Vec3>& positions, const FeatureLines& lines) {
  if (lines.edges.empty()) return;
  for (const Chain& chain : feature_chains(positions.size(), lines)) {
    Curve c;
    c.closed = chain.closed;
    double s = 0;
    for (size_t i = 0; i < chain.vertices.size(); ++i) {
      if (i > 0) s += length(sub(positions[chain.vertices[i]], positions[chain.vertices[i - 1]]));
      c.points.push_back(positions[chain.vertices[i]]);
      c.arc.push_back(s);
    }
    if (chain.closed) s += length(sub(positions[chain.vertices.front()], positions[chain.vertices.back()]));
    c.arc.push_back(s);
    curves_.push_back(std::move(c));
  }

  std::vector<Vec3> points;
  std::vector<std::array<int32_t, 2>> segments;
  Vec3 lo = positions[lines.edges[0][0]], hi = lo;
  for (int32_t k = 0; k < int32_t(curves_.size()); ++k) {
    const Curve& c = curves_[k];
    const int32_t first = int32_t(points.size()), n = int32_t(c.points.size());
    for (const Vec3& p : c.points) {
      points.push_back(p);
      for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
    }
    for (int32_t i = 0; i + 1 < n + int32_t(c.closed); ++i) {
      segments.push_back({first + i, first + (i + 1) % n});
      segment_curve_.push_back(k);
      segment_index_.push_back(i);
    }
  }
  tree_ = ClosestPointTree::from_segments(points, segments);
  const double tol = 1e-9 * length(sub(hi, lo));
  tolerance2_ = tol * tol;
}

Vec3 FeatureCurves::point_at(const Curve& c, double s) const {
  const double total = c.arc.back();
  if (total <= 0) return c.points[0];
  if (c.closed) {
    s = std::fmod(s, total);
    if (s < 0) s += total;
  } else {
    s = std::clamp(s, 0.0, total);
  }
  size_t k = size_t(std::upper_bound(c.arc.begin(), c.arc.end() - 1, s) - c.arc.begin());
  k = std::min(k == 0 ? 0 : k - 1, c.points.size() - (c.closed ? 1 : 2));
  const Vec3& a = c.points[k];
  const Vec3& b = c.points[(k + 1) % c.points.size()];
  const double len = c.arc[k + 1] - c.arc[k];
  const double t = len > 0 ? std::clamp((s - c.arc[k]) / len, 0.0, 1.0) : 0.0;
  return axpy(a, t, sub(b, a));
}

double FeatureCurves::signed_arc(const Curve& c, double from, double to) const {
  double d = to - from;
  if (c.closed) {
    const double total = c.arc.back();
    d = std::fmod(d, total);
    if (d > 0.5 * total) d -= total;
    if (d < -0.5 * total) d += total;
  }
  return d;
}

FeatureCurves::Place FeatureCurves::locate(const Vec3& p) const {
  if (curves_.empty()) return {};
  const ClosestHit hit = tree_.closest(p);
  const int32_t k = segment_curve_[hit.primitive];
  const int32_t i = segment_index_[hit.primitive];
  const Curve& c = curves_[k];
  return {k, c.arc[i] + length(sub(hit.point, c.points[i]))};
}

Vec3 FeatureCurves::closest(const Vec3& p) const { return curves_.empty() ? p : tree_.closest(p).point; }

bool FeatureCurves::place_on(int32_t curve, const Vec3& q, double hint, double& s) const {
  const Curve& c = curves_[curve];
  if (!c.closed) {
    const bool at_start = dot(sub(q, c.points.front()), sub(q, c.points.front())) <= tolerance2_;
    const bool at_end = dot(sub(q, c.points.back()), sub(q, c.points.back())) <= tolerance2_;
    if (at_start || at_end) {
      s = at_start && (!at_end || std::abs(hint) < std::abs(c.arc.back() - hint)) ? 0.0 : c.arc.back();
      return true;
    }
  }
  const Place at = locate(q);
  if (at.curve != curve) return false;
  s = at.s;
  return true;
}

Vec3 FeatureCurves::midpoint(const Vec3& a, const Vec3& b) const {
  const Place pa = locate(a), pb = locate(b);
  double s = 0;
  if (pa.curve != kNone && place_on(pa.curve, b, pa.s, s))
    return point_at(curves_[pa.curve], pa.s + 0.5 * signed_arc(curves_[pa.curve], pa.s, s));
  if (pb.curve != kNone && place_on(pb.curve, a, pb.s, s))
    return point_at(curves_[pb.curve], s + 0.5 * signed_arc(curves_[pb.curve], s, pb.s));
  return closest(scaled(add(a, b), 0.5));
}

double FeatureCurves::arc(const Vec3& a, const Vec3& b) const {
  const Place pa = locate(a), pb = locate(b);
  double s = 0;
  if (pa.curve != kNone && place_on(pa.curve, b, pa.s, s)) return std::abs(signed_arc(curves_[pa.curve], pa.s, s));
  if (pb.curve != kNone && place_on(pb.curve, a, pb.s, s)) return std::abs(signed_arc(curves_[pb.curve], s, pb.s));
  return std::numeric_limits<double>::infinity();
}

Vec3 FeatureCurves::slide_between(const Vec3& p, const Vec3& a, const Vec3& b, double step) const {
  const Place at = locate(p);
  if (at.curve == kNone) return p;
  const Curve& c = curves_[at.curve];
  double sa = 0, sb = 0;
  if (!place_on(at.curve, a, at.s, sa) || !place_on(at.curve, b, at.s, sb)) return point_at(c, at.s);
  const double da = signed_arc(c, at.s, sa), db = signed_arc(c, at.s, sb);
  if (!(da * db < 0)) return point_at(c, at.s);  // not between its neighbours: stay on the curve
  return point_at(c, at.s + step * 0.5 * (da + db));
}

}  // namespace surfsynth
