// Remeshing (§4.2, docs/design.md "Remeshing calibration"): closest points, stats, the parity repair and the whole remesh on
// procedural fixtures, the meshes shipped in tests/data and, when present, the shared meshes.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>

#include <tbb/global_control.h>

#include "surface_fixtures.hpp"
#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/remesh/isotropic_remesh.hpp"
#include "surfsynth/mesh/mesh_stats.hpp"
#include "surfsynth/remesh/dual_cycles.hpp"
#include "surfsynth/remesh/parity_repair.hpp"
#include "surfsynth/remesh/remesh.hpp"

using namespace surfsynth;

namespace {

int64_t valence_count(const std::vector<int64_t>& hist, size_t k) { return k < hist.size() ? hist[k] : 0; }

bool bfs_colourable(const std::vector<Vec3>& p, const std::vector<Triangle>& f) {
  Level level;
  level.positions = p;
  level.faces = f;
  complete_level(level);
  return parity_by_bfs(level);
}

// Checks what every remesh must give: topology kept, face count near the target, colours valid.
void expect_sound(const RemeshResult& r, int64_t target) {
  const RemeshStats& s = r.stats;
  EXPECT_EQ(s.input.components, s.output.topology.components);
  EXPECT_EQ(s.input.genus, s.output.topology.genus);
  EXPECT_EQ(s.input.boundary_loops, s.output.topology.boundary_loops);
  EXPECT_NEAR(double(r.faces.size()) / double(target), 1.0, 0.10) << r.faces.size() << " faces";
  EXPECT_EQ(s.two_colourable, !r.parity.empty());
  if (!r.parity.empty()) {
    Level level;
    level.positions = r.positions;
    level.faces = r.faces;
    complete_level(level);
    ASSERT_EQ(r.parity.size(), r.faces.size());
    for (int32_t f = 0; f < level.face_count(); ++f)
      for (int32_t t : level.twins[f]) {
        if (t != kNone) {
          EXPECT_NE(r.parity[f], r.parity[t / 3]);
        }
      }
  }
}

RemeshResult run(const fixtures::Mesh& m, int64_t target, const std::string& mode, uint64_t seed = 0) {
  RemeshOptions o;
  o.target_faces = target;
  o.two_colourable = parse_mode(kTwoColourableModes, "two_colourable", mode);
  o.seed = seed;
  return remesh(m.positions, m.faces, o);
}

}  // namespace

TEST(ClosestPoint, TriangleRegionsAndSegments) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  const Vec3 in = closest_point_on_triangle({0.2, 0.2, 3}, a, b, c);
  EXPECT_NEAR(in[0], 0.2, 1e-15);
  EXPECT_NEAR(in[1], 0.2, 1e-15);
  EXPECT_EQ(in[2], 0.0);
  EXPECT_EQ(closest_point_on_triangle({-1, -1, 0}, a, b, c), a);
  EXPECT_EQ(closest_point_on_triangle({2, -1, 0}, a, b, c), b);
  const Vec3 e = closest_point_on_triangle({1, 1, 0}, a, b, c);  // on edge bc
  EXPECT_NEAR(e[0], 0.5, 1e-15);
  EXPECT_NEAR(e[1], 0.5, 1e-15);
  const Vec3 s = closest_point_on_triangle({0.25, 2, 1}, a, b, b);  // segment ab
  EXPECT_EQ(s, (Vec3{0.25, 0, 0}));
}

TEST(ClosestPoint, TreeMatchesBruteForce) {
  const fixtures::Mesh m = fixtures::torus(20, 10);
  const ClosestPointTree tree(m.positions, m.faces);
  uint64_t s = 1;
  for (int i = 0; i < 300; ++i) {
    Vec3 q;
    for (double& x : q) s = mix_seed(s), x = double(s % 10000) / 2500.0 - 2.0;
    double best = 1e300;
    for (const Triangle& t : m.faces) {
      const Vec3 p = closest_point_on_triangle(q, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
      best = std::min(best, (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
    }
    EXPECT_DOUBLE_EQ(tree.closest(q).distance2, best);
  }
}

TEST(MeshStats, TopologyAndValencesOfFixtures) {
  const MeshStats sphere = mesh_stats(fixtures::octasphere(2).positions, fixtures::octasphere(2).faces);
  EXPECT_EQ(sphere.topology.genus, 0);
  EXPECT_EQ(sphere.topology.components, 1);
  EXPECT_EQ(sphere.topology.boundary_loops, 0);
  EXPECT_EQ(valence_count(sphere.valence_interior, 4), 6);
  EXPECT_EQ(sphere.odd_interior, 0);
  const fixtures::Mesh t = fixtures::torus(12, 8);
  const MeshStats torus = mesh_stats(t.positions, t.faces);
  EXPECT_EQ(torus.topology.genus, 1);
  EXPECT_DOUBLE_EQ(torus.valence6_fraction, 1.0);
  const fixtures::Mesh c = fixtures::cylinder(12, 5);
  const MeshStats cyl = mesh_stats(c.positions, c.faces);
  EXPECT_EQ(cyl.topology.boundary_loops, 2);
  EXPECT_EQ(cyl.topology.genus, 0);
  const fixtures::Mesh l = fixtures::lattice(6, 6);
  const MeshStats lat = mesh_stats(l.positions, l.faces);
  EXPECT_NEAR(lat.min_angle_deg, 60.0, 1e-9);
  EXPECT_NEAR(lat.area_cv, 0.0, 1e-9);
  EXPECT_EQ(lat.topology.boundary_loops, 1);
}

TEST(MeshStats, SurfaceDistanceOfShiftedPlane) {
  fixtures::Mesh a = fixtures::lattice(4, 4), b = a;
  for (Vec3& p : b.positions) p[2] += 0.25;
  const SurfaceDistance d = surface_distance(a.positions, a.faces, b.positions, b.faces);
  EXPECT_NEAR(d.max, 0.25, 1e-12);
  EXPECT_NEAR(d.mean, 0.25, 1e-12);
}

TEST(MeshStats, SurfaceDistanceSaysWhereItIsReached) {
  fixtures::Mesh a = fixtures::lattice(6, 6), b = a;
  Vec3& raised = b.positions[3 * 7 + 3];  // an inner vertex, lifted out of the plane
  raised[2] += 0.5;
  const SurfaceDistance d = surface_distance(a.positions, a.faces, b.positions, b.faces);
  EXPECT_NEAR(d.max, 0.5, 1e-12);
  EXPECT_NEAR(d.max_at[0], raised[0], 1e-12);
  EXPECT_NEAR(d.max_at[1], raised[1], 1e-12);
  EXPECT_NEAR(d.max_at[2], raised[2], 1e-12);
  // Either order: the farthest point is on whichever surface holds it.
  const SurfaceDistance e = surface_distance(b.positions, b.faces, a.positions, a.faces);
  EXPECT_NEAR(e.max, 0.5, 1e-12);
  EXPECT_NEAR(e.max_at[2], raised[2], 1e-12);
}

TEST(Parity, EvenButNotTwoColourableTorusIsDetected) {
  const fixtures::Mesh m = fixtures::even_odd_torus();
  const MeshStats s = mesh_stats(m.positions, m.faces);
  EXPECT_EQ(s.odd_interior, 0);
  EXPECT_EQ(valence_count(s.valence_interior, 4), 6);
  EXPECT_EQ(valence_count(s.valence_interior, 6), 30);
  EXPECT_EQ(valence_count(s.valence_interior, 8), 6);
  EXPECT_FALSE(bfs_colourable(m.positions, m.faces));
  EXPECT_TRUE(bfs_colourable(fixtures::torus(6, 6, 3.0, 1.0).positions, fixtures::torus(6, 6, 3.0, 1.0).faces));
  // The remesher's own check says so too: the repair finds nothing odd, the colouring fails.
  SurfaceMesh om = to_surface_mesh(m.positions, m.faces);
  const ReferenceSurface ref(m.positions, m.faces);
  EXPECT_EQ(repair_parity(om, ref, 0).odd_nodes_before, 0);
}

TEST(Parity, RepairEvensTheOddCycleOfATorus) {
  // The lattice torus is 2-colourable: two generators, both even.
  const fixtures::Mesh lattice = fixtures::torus(6, 6, 3.0, 1.0);
  const OddCycleStrip even = odd_cycle_strip(to_surface_mesh(lattice.positions, lattice.faces));
  EXPECT_EQ(even.generators, 2);
  EXPECT_EQ(even.odd, 0);
  EXPECT_TRUE(even.edges.empty());
  // The split chain makes a generator odd; a closed strip of splits across it makes it even again.
  const fixtures::Mesh m = fixtures::even_odd_torus();
  SurfaceMesh om = to_surface_mesh(m.positions, m.faces);
  const OddCycleStrip odd = odd_cycle_strip(om);
  EXPECT_EQ(odd.generators, 2);
  EXPECT_GE(odd.odd, 1);
  EXPECT_FALSE(odd.edges.empty());
  const ReferenceSurface ref(m.positions, m.faces);
  const ParityRepairReport rep = repair_parity(om, ref, 0);
  EXPECT_GE(rep.odd_cycles_before, 1);
  EXPECT_EQ(rep.odd_cycles_after, 0);
  EXPECT_EQ(rep.odd_nodes_after, 0);
  EXPECT_GT(rep.cycle_splits, 0);
  std::vector<Vec3> p;
  std::vector<Triangle> f;
  from_surface_mesh(om, p, f);
  EXPECT_TRUE(bfs_colourable(p, f));
  EXPECT_EQ(mesh_topology(p, f).genus, 1);
}

TEST(Parity, RepairMakesIcosphereAndCylinderTwoColourable) {
  // The icosahedron: 12 valence-5 vertices, nothing else odd.
  const fixtures::Mesh ico = fixtures::icosahedron();
  // A cylinder with one boundary edge split: its apex turns odd and so does the loop's valence sum.
  fixtures::Mesh cyl = fixtures::cylinder(13, 6);
  fixtures::split_edge(cyl, 0, 1);
  for (const fixtures::Mesh& m : {ico, cyl}) {
    SurfaceMesh om = to_surface_mesh(m.positions, m.faces);
    const ReferenceSurface ref(m.positions, m.faces);
    const ParityRepairReport rep = repair_parity(om, ref, 3);
    EXPECT_GT(rep.odd_nodes_before, 0);
    EXPECT_EQ(rep.odd_nodes_after, 0);
    EXPECT_EQ(count_odd_nodes(om), 0);
    std::vector<Vec3> p;
    std::vector<Triangle> f;
    from_surface_mesh(om, p, f);
    EXPECT_TRUE(bfs_colourable(p, f));
    const Topology t0 = mesh_topology(m.positions, m.faces), t1 = mesh_topology(p, f);
    EXPECT_EQ(t0.genus, t1.genus);
    EXPECT_EQ(t0.boundary_loops, t1.boundary_loops);
  }
}

TEST(Remesh, RejectsBadOptions) {
  const fixtures::Mesh m = fixtures::octasphere(2);
  RemeshOptions o;
  o.target_faces = 3;
  EXPECT_THROW(remesh(m.positions, m.faces, o), InputError);
  o.target_faces = 100;
  EXPECT_THROW(parse_mode(kTwoColourableModes, "two_colourable", "sometimes"), InputError);
  o.two_colourable = TwoColourable::Off;
  o.iterations = 0;
  EXPECT_THROW(remesh(m.positions, m.faces, o), InputError);
}

TEST(Remesh, EveryNumberOfTheFieldTableIsRangeCheckedByName) {
  check_remesh_options(RemeshOptions{});  // the defaults are in range
  int checked = 0;
  for (const RemeshField& field : kRemeshFields) {
    EXPECT_EQ(find_field(kRemeshFields, field.name), &field);
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(RemeshOptions{}.*member)>;
          if constexpr (std::is_same_v<T, int> || std::is_same_v<T, double> || std::is_same_v<T, int64_t>) {
            ++checked;
            for (double v : {field.lowest - 1, field.highest + 1}) {
              RemeshOptions o;
              o.*member = T(v);
              try {
                check_remesh_options(o);
                ADD_FAILURE() << field.name << " = " << v << " was accepted";
              } catch (const InputError& e) {
                EXPECT_EQ(std::string(e.what()).rfind(std::string(field.name) + " must be ", 0), 0u) << e.what();
              }
            }
          }
        },
        field.member);
  }
  EXPECT_EQ(checked, 9);  // target_faces, feature_angle and the seven tuning numbers
  EXPECT_EQ(find_field(kRemeshFields, "refine"), nullptr);
  RemeshOptions o;
  o.feature_angle = 180;  // an open range: its ends are out
  EXPECT_THROW(check_remesh_options(o), InputError);
}

TEST(Remesh, ProceduralGenusZeroCasesBecomeTwoColourable) {
  const std::vector<std::pair<std::string, fixtures::Mesh>> cases = {
      {"sphere", fixtures::octasphere(4)}, {"cylinder", fixtures::cylinder(48, 30)}, {"disk", fixtures::lattice(30, 30)}};
  for (const auto& [name, m] : cases) {
    SCOPED_TRACE(name);
    const RemeshResult r = run(m, 1500, "auto");
    expect_sound(r, 1500);
    EXPECT_TRUE(r.stats.two_colourable);
    EXPECT_EQ(r.stats.output.odd_interior, 0);
    const RemeshResult plain = run(m, 1500, "off");
    expect_sound(plain, 1500);
    EXPECT_TRUE(plain.parity.empty());
    EXPECT_GE(plain.stats.output.min_angle_deg, 20.0);
  }
}

TEST(Remesh, TorusKeepsGenusAndReportsColouring) {
  const RemeshResult r = run(fixtures::torus(60, 24), 2000, "auto");
  expect_sound(r, 2000);
  EXPECT_EQ(r.stats.output.topology.genus, 1);
  if (!r.stats.two_colourable) {
    bool said = false;
    for (const std::string& n : r.notes) said |= n.find("not 2-colourable") != std::string::npos;
    EXPECT_TRUE(said);
  }
}

TEST(Remesh, DeterministicForASeed) {
  const fixtures::Mesh m = fixtures::octasphere(3);
  const RemeshResult a = run(m, 400, "auto", 7), b = run(m, 400, "auto", 7);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.parity, b.parity);
}

// The vertex sweeps move independent classes in parallel chunks of 256: at 12,000 faces each class
// splits, so one thread and two must still give the same mesh, bit for bit.
TEST(Remesh, SameResultOnOneAndTwoThreads) {
  const fixtures::Mesh m = fixtures::octasphere(5);
  auto on_threads = [&](int threads, const std::string& mode) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    return run(m, 12000, mode, 3);
  };
  for (const std::string mode : {"off", "auto"}) {
    const RemeshResult one = on_threads(1, mode), two = on_threads(2, mode);
    EXPECT_EQ(one.positions, two.positions) << mode;
    EXPECT_EQ(one.faces, two.faces) << mode;
    EXPECT_EQ(one.parity, two.parity) << mode;
  }
}

// Checks a closed result from first principles (not through the remesher's own stats): indices in
// range and every vertex used, no face repeating a vertex, every edge in exactly two faces with
// opposite directions (closed, manifold, consistently oriented), every vertex's faces one fan
// (vertex-manifold), Euler characteristic 2 - 2 genus, the same orientation as the input (signed
// volume of the same sign), no degenerate face (smallest angle, area), every vertex within `near` of
// the input surface and the reported topology equal to the counted one.
void expect_valid_closed(const RemeshResult& r, const fixtures::Mesh& input, int genus, double min_angle_deg,
                         double near) {
  const auto& p = r.positions;
  const auto& f = r.faces;
  ASSERT_GE(f.size(), 4u);
  std::vector<int> used(p.size(), 0);
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const Triangle& t : f) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(t[k], 0);
      ASSERT_LT(size_t(t[k]), p.size());
      used[t[k]] = 1;
      ++directed[{t[k], t[(k + 1) % 3]}];
    }
    ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) << "a face repeats a vertex";
  }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "unreferenced vertices";
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1) << "edge " << e.first << "-" << e.second << " twice in one direction (orientation)";
    EXPECT_EQ(directed.count({e.second, e.first}), 1u) << "edge " << e.first << "-" << e.second << " open";
  }
  // Vertex-manifold: walking the faces around each vertex by their edges visits all of them.
  std::vector<std::vector<std::pair<int32_t, int32_t>>> fan(p.size());  // per vertex: (next, previous) corners
  for (const Triangle& t : f)
    for (int k = 0; k < 3; ++k) fan[t[k]].push_back({t[(k + 1) % 3], t[(k + 2) % 3]});
  for (size_t v = 0; v < p.size(); ++v) {
    if (fan[v].empty()) continue;
    size_t steps = 0;
    int32_t at = fan[v][0].first;
    do {
      const auto it = std::find_if(fan[v].begin(), fan[v].end(), [&](const auto& c) { return c.second == at; });
      ASSERT_NE(it, fan[v].end()) << "vertex " << v << ": its fan is not closed";
      at = it->first;
      ++steps;
    } while (at != fan[v][0].first && steps <= fan[v].size());
    EXPECT_EQ(steps, fan[v].size()) << "vertex " << v << " is not manifold (several fans)";
  }
  const int64_t chi = int64_t(p.size()) - int64_t(directed.size() / 2) + int64_t(f.size());
  EXPECT_EQ(chi, 2 - 2 * genus);
  EXPECT_EQ(r.stats.output.topology.genus, genus);
  EXPECT_EQ(r.stats.output.topology.components, 1);
  EXPECT_EQ(r.stats.output.topology.boundary_loops, 0);
  auto sub = [](const Vec3& a, const Vec3& b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto cross = [](const Vec3& a, const Vec3& b) {
    return Vec3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto dot = [](const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto volume = [&](const std::vector<Vec3>& q, const std::vector<Triangle>& g) {
    double sum = 0;
    for (const Triangle& t : g) sum += dot(q[t[0]], cross(q[t[1]], q[t[2]])) / 6;
    return sum;
  };
  const double v_in = volume(input.positions, input.faces), v_out = volume(p, f);
  EXPECT_GT(v_in * v_out, 0) << "orientation flipped: volume " << v_in << " -> " << v_out;
  Vec3 lo = input.positions[0], hi = lo;
  for (const Vec3& q : input.positions)
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], q[c]), hi[c] = std::max(hi[c], q[c]);
  const double diag = std::sqrt(dot(sub(hi, lo), sub(hi, lo)));
  for (const Triangle& t : f) {
    const Vec3 n = cross(sub(p[t[1]], p[t[0]]), sub(p[t[2]], p[t[0]]));
    EXPECT_GT(std::sqrt(dot(n, n)) / 2, 1e-4 * diag * diag) << "degenerate face";
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = sub(p[t[(k + 1) % 3]], p[t[k]]), b = sub(p[t[(k + 2) % 3]], p[t[k]]);
      const double angle = std::atan2(std::sqrt(dot(cross(a, b), cross(a, b))), dot(a, b)) * 180 / M_PI;
      EXPECT_GE(angle, min_angle_deg) << "corner of face " << t[0] << "," << t[1] << "," << t[2];
    }
  }
  for (size_t v = 0; v < p.size(); ++v) {
    double best = HUGE_VAL;
    for (const Triangle& t : input.faces) {
      const Vec3 c = closest_point_on_triangle(p[v], input.positions[t[0]], input.positions[t[1]], input.positions[t[2]]);
      best = std::min(best, std::sqrt(dot(sub(c, p[v]), sub(c, p[v]))));
    }
    EXPECT_LE(best, near * diag) << "vertex " << v << " is off the input surface";
  }
}

TEST(Remesh, TinyTargetsStayValid) {
  // Targets far below the input (512 faces): the result is still a sound closed surface on the input.
  const fixtures::Mesh sphere = fixtures::octasphere(3);
  for (const char* mode : {"auto", "off"}) {
    for (int64_t target : {4, 8, 20, 60}) {
      SCOPED_TRACE(std::string(mode) + " " + std::to_string(target));
      const RemeshResult r = run(sphere, target, mode);
      expect_valid_closed(r, sphere, 0, 15.0, 1e-3);
      EXPECT_LE(double(r.faces.size()), std::max(4.0 * double(target), 32.0));
      EXPECT_EQ(r.stats.two_colourable, !r.parity.empty());
      if (std::string(mode) == "auto") {
        EXPECT_TRUE(r.stats.two_colourable);
      }
    }
  }
  const fixtures::Mesh torus = fixtures::torus(30, 12);
  for (int64_t target : {40, 100}) {
    SCOPED_TRACE("torus " + std::to_string(target));
    expect_valid_closed(run(torus, target, "off"), torus, 1, 15.0, 1e-3);
  }
}

// The check above must be able to fail: each kind of broken result is caught, with its own message.
TEST(Remesh, ValidityCheckCatchesBrokenResults) {
  const fixtures::Mesh sphere = fixtures::octasphere(3);
  const RemeshResult good = run(sphere, 60, "off");
  auto failures = [&](const std::function<void(RemeshResult&)>& damage) {
    RemeshResult r = good;
    damage(r);
    ::testing::TestPartResultArray results;
    {
      ::testing::ScopedFakeTestPartResultReporter reporter(
          ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
      expect_valid_closed(r, sphere, 0, 15.0, 1e-3);
    }
    std::string all;
    for (int i = 0; i < results.size(); ++i) all += std::string(results.GetTestPartResult(i).message()) + "\n";
    return all;
  };
  EXPECT_EQ(failures([](RemeshResult&) {}), "");
  EXPECT_NE(failures([](RemeshResult& r) { std::swap(r.faces[0][1], r.faces[0][2]); }).find("(orientation)"),
            std::string::npos);
  EXPECT_NE(failures([](RemeshResult& r) {
              for (Triangle& t : r.faces) std::swap(t[1], t[2]);
            }).find("orientation flipped"),
            std::string::npos);
  EXPECT_NE(failures([](RemeshResult& r) { r.faces.pop_back(); }).find("open"), std::string::npos);
  EXPECT_NE(failures([](RemeshResult& r) { r.positions.push_back({0, 0, 0}); }).find("unreferenced"),
            std::string::npos);
  EXPECT_NE(failures([](RemeshResult& r) {
              for (double& x : r.positions[0]) x *= 1.05;
            }).find("off the input surface"),
            std::string::npos);
  EXPECT_NE(failures([](RemeshResult& r) {  // a corner moved onto its opposite edge: a sliver
              const Triangle t = r.faces[0];
              for (int c = 0; c < 3; ++c) r.positions[t[0]][c] = 0.5 * (r.positions[t[1]][c] + r.positions[t[2]][c]);
            }).find("corner of face"),
            std::string::npos);
}

// A needle (one side 1e8 times the others) needs about 1e8 / high splits along it: the split pass
// stops at its face budget instead of tripling the faces every pass (a fuzzing finding), and remesh()
// reports the failure.
TEST(Remesh, NeedleStopsAtTheFaceBudget) {
  fixtures::Mesh needle;
  needle.positions = {{0, 0, 0}, {1.3e8, 0, 0}, {0, 1, 0}};
  needle.faces = {{0, 1, 2}};
  SurfaceMesh mesh = to_surface_mesh(needle.positions, needle.faces);
  split_long_edges(mesh, 1.0, nullptr, 1000);
  EXPECT_LE(mesh.n_faces(), 1002u);
  EXPECT_GT(mesh.n_faces(), 1000u);
  EXPECT_THROW(run(needle, 12, "off"), InputError);
}

// The unit square as an n x n grid of split cells, without the cells whose centre lies in a band
// 0.04 wide along the diagonal (|x - y| / sqrt 2 < 0.02, 0.35 < (x + y) / sqrt 2 < 1.05): a disk
// with a hole narrower than the remeshing edge length, its sides staircases like a scan's.
fixtures::Mesh square_with_diagonal_slit(int n) {
  fixtures::Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back({double(i) / n, double(j) / n, 0.0});
  auto id = [&](int i, int j) { return int32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = (i + 0.5) / n, y = (j + 0.5) / n;
      const double u = (x - y) / std::sqrt(2.0), t = (x + y) / std::sqrt(2.0);
      if (std::abs(u) < 0.02 && t > 0.35 && t < 1.05) continue;
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

TEST(Remesh, NarrowHoleStaysOpen) {
  // Regression (the bunny's holes): boundary vertices slid the wrong way along the input curve and
  // a hole narrower than an edge was zipped from its ends, leaving faces over the hole and angles of
  // 0 degrees (measured before the fix: minimum angle 0, area CV 0.89 on this case).
  const fixtures::Mesh m = square_with_diagonal_slit(100);
  const RemeshResult r = run(m, 1000, "off");
  expect_sound(r, 1000);
  EXPECT_EQ(r.stats.output.topology.boundary_loops, 2);
  EXPECT_GE(r.stats.output.min_angle_deg, 25.0);
  EXPECT_LE(r.stats.output.area_cv, 0.25);
  for (const Triangle& t : r.faces) {
    double c[2] = {0, 0};
    for (int32_t v : t)
      for (int k = 0; k < 2; ++k) c[k] += r.positions[v][k] / 3.0;
    const double u = (c[0] - c[1]) / std::sqrt(2.0), s = (c[0] + c[1]) / std::sqrt(2.0);
    EXPECT_FALSE(std::abs(u) < 0.015 && s > 0.37 && s < 1.03) << "a face covers the hole at " << c[0] << ", " << c[1];
  }
}

TEST(Remesh, PlainModeMeetsQualityTargets) {
  // The targets without the colouring (docs/design.md "Remeshing calibration"): >= 78% interior valence 6,
  // angles >= 30 degrees, area CV <= 0.2, on the procedural surfaces of scripts/measure/remesh_report.py (closed,
  // genus 1, two boundary loops).
  const std::vector<std::pair<std::string, fixtures::Mesh>> cases = {
      {"sphere", fixtures::octasphere(5)}, {"torus", fixtures::torus(120, 48)}, {"cylinder", fixtures::cylinder(120, 60)}};
  for (const auto& [name, m] : cases) {
    SCOPED_TRACE(name);
    const RemeshResult r = run(m, 2000, "off");
    expect_sound(r, 2000);
    EXPECT_GE(r.stats.output.valence6_fraction, 0.78);
    EXPECT_GE(r.stats.output.min_angle_deg, 30.0);
    EXPECT_LE(r.stats.output.area_cv, 0.2);
    EXPECT_LE(r.stats.hausdorff_rel, 0.02);
    EXPECT_LE(r.stats.hausdorff_mean_rel, 0.002);
  }
}

TEST(Remesh, TwoColourableModeMeetsQualityTargets) {
  // The targets with the colouring on genus 0: minimum angle >= 20, 1st percentile >= 32, area CV <= 0.25,
  // >= 70% valence 6 and the rest 4 and 8.
  const std::vector<std::pair<std::string, fixtures::Mesh>> cases = {
      {"sphere", fixtures::octasphere(5)}, {"cylinder", fixtures::cylinder(120, 60)}};
  for (const auto& [name, m] : cases) {
    SCOPED_TRACE(name);
    const RemeshResult r = run(m, 2000, "auto");
    expect_sound(r, 2000);
    ASSERT_TRUE(r.stats.two_colourable);
    const MeshStats& s = r.stats.output;
    EXPECT_GE(s.min_angle_deg, 20.0);
    EXPECT_GE(s.angle_p1_deg, 32.0);
    EXPECT_LE(s.area_cv, 0.25);
    EXPECT_GE(s.valence6_fraction, 0.70);
    for (size_t k = 0; k < s.valence_interior.size(); ++k) {
      if (k != 4 && k != 6 && k != 8) {
        EXPECT_EQ(s.valence_interior[k], 0) << "valence " << k;
      }
    }
  }
}

TEST(Remesh, DataMeshes) {
  // Shipped (tests/data/SOURCES.md): closed genus 0 and 1, an open surface, holes with unreferenced
  // vertices. The shared scans they stand in for are remeshed too when that data set is present.
  std::vector<std::string> paths;
  for (const char* name : {"spot.obj", "bob.obj", "bumpy_disk.off", "holey_sphere.obj"})
    paths.push_back(fixtures::test_data_dir() + "/meshes/" + name);
  for (const char* name : {"spot_triangulated.obj", "camelhead.off", "bob_tri.obj", "stanford-bunny.obj"}) {
    const std::string path = fixtures::shared_data_dir() + "/meshes/" + name;
    if (std::filesystem::exists(path)) paths.push_back(path);
  }
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    const fixtures::Mesh m = fixtures::read_mesh(path);
    ASSERT_FALSE(m.faces.empty());
    const RemeshResult r = run(m, 2000, "auto");
    expect_sound(r, 2000);
    EXPECT_LT(r.stats.hausdorff_mean_rel, 0.01);
    if (r.stats.input.genus == 0) {
      EXPECT_TRUE(r.stats.two_colourable);
    }
  }
}

// A thin fin (a sheet ~0.3% of the bounding diagonal thick) used to erode away (5.4% Hausdorff on
// camelhead's fin). The shipped finned_disk.off has such a fin, 0.27% of its diagonal thick at the foot;
// camelhead is checked too when the shared data is present. The procedural fin's crest is sharp enough
// to be a feature line, so it is remeshed both without features (the uniform remesher alone must keep
// the sheet, as on camelhead) and with them (only faces off the lines have the 30-degree floor there).
TEST(Remesh, ThinFinIsKept) {
  auto expect_kept = [](const RemeshResult& r) {
    expect_sound(r, 8000);
    EXPECT_LE(r.stats.hausdorff_rel, 0.02);
    EXPECT_LE(r.stats.hausdorff_mean_rel, 0.002);
  };
  const fixtures::Mesh fin = fixtures::read_mesh(fixtures::test_data_dir() + "/meshes/finned_disk.off");
  ASSERT_EQ(fin.faces.size(), 8400u);
  RemeshOptions o;
  o.target_faces = 8000;
  o.two_colourable = TwoColourable::Off;
  o.features = FeatureMode::Off;
  const RemeshResult plain = remesh(fin.positions, fin.faces, o);
  expect_kept(plain);
  EXPECT_GE(plain.stats.output.min_angle_deg, 30.0);
  const RemeshResult featured = run(fin, 8000, "off");
  expect_kept(featured);
  EXPECT_GT(featured.stats.feature_edges_in, 0);
  EXPECT_GE(featured.stats.smooth_min_angle_deg, 30.0);
  const std::string camel_path = fixtures::shared_data_dir() + "/meshes/camelhead.off";
  if (std::filesystem::exists(camel_path)) {
    const RemeshResult camel = run(fixtures::read_mesh(camel_path), 8000, "off");
    expect_kept(camel);
    EXPECT_GE(camel.stats.output.min_angle_deg, 30.0);
  }
}

TEST(ReferenceSurface, BoundaryCurvePlacesAndArcMidpoints) {
  const fixtures::Mesh m = fixtures::cylinder(12, 3);  // unit circle loops at z = 0 and z = 2
  const ReferenceSurface ref(m.positions, m.faces);
  const auto a = ref.locate(m.positions[0]), b = ref.locate(m.positions[1]);
  ASSERT_NE(a.loop, kNone);
  EXPECT_EQ(a.loop, b.loop);
  const double chord = 2 * std::sin(M_PI / 12);
  EXPECT_NEAR(ref.forward_arc(a.loop, a.s, b.s), chord, 1e-12);
  EXPECT_NEAR(ref.loop_length(a.loop), 12 * chord, 1e-12);
  // Halfway along the curve between two loop vertices is the chord midpoint here (straight segment).
  const Vec3 mid = ref.arc_midpoint(m.positions[0], m.positions[1]);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mid[c], 0.5 * (m.positions[0][c] + m.positions[1][c]), 1e-12);
  // From vertex 0 forward to vertex 3: the middle is vertex 1.5 of the loop, i.e. on segment 1-2.
  const Vec3 far = ref.arc_midpoint(m.positions[0], m.positions[3]);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(far[c], 0.5 * (m.positions[1][c] + m.positions[2][c]), 1e-12);
}

TEST(Remesh, VertexOnlyStepsKeepConnectivity) {
  const fixtures::Mesh m = fixtures::octasphere(3);
  SurfaceMesh om = to_surface_mesh(m.positions, m.faces);
  for (auto v : om.vertices()) om.set_point(v, om.point(v) * (1.0 + 0.05 * std::sin(7.0 * v.idx())));
  const ReferenceSurface ref(m.positions, m.faces);
  improve_angles(om, ref, 35.0, 4);
  fit_missed_features(om, m.positions, ref, 0.01, 3);
  std::vector<Vec3> p;
  std::vector<Triangle> f;
  from_surface_mesh(om, p, f);
  ASSERT_EQ(f.size(), m.faces.size());
  for (size_t i = 0; i < f.size(); ++i) {
    Triangle a = f[i];
    while (a[0] != m.faces[i][0]) std::rotate(a.begin(), a.begin() + 1, a.end());
    EXPECT_EQ(a, m.faces[i]);
  }
  for (const Vec3& q : p) EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]), 1.0, 0.05);
}

TEST(ReferenceSurface, ProjectFacingRefusesTheFarSideOfASheet) {
  // A slab 0.01 thick: bottom face at z = 0 facing down, top face at z = 0.01 facing up.
  const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0.01}, {1, 0, 0.01}, {0, 1, 0.01}};
  const std::vector<Triangle> f = {{0, 2, 1}, {3, 4, 5}};
  const ReferenceSurface ref(p, f);
  Vec3 out;
  // A vertex of the top sheet (normal +z) moved to z = 0.004 is closer to the bottom: refused.
  EXPECT_FALSE(ref.project_facing({0.2, 0.2, 0.004}, {0, 0, 1}, out));
  // At z = 0.008 the top is closest: projected onto it.
  ASSERT_TRUE(ref.project_facing({0.2, 0.2, 0.008}, {0, 0, 1}, out));
  EXPECT_NEAR(out[2], 0.01, 1e-12);
  // A vertex of the bottom sheet (normal -z) at z = 0.004 lands on the bottom.
  ASSERT_TRUE(ref.project_facing({0.2, 0.2, 0.004}, {0, 0, -1}, out));
  EXPECT_NEAR(out[2], 0.0, 1e-12);
}

TEST(Remesh, EvenAreasNeverLowersAnglesBelowItsFloor) {
  const fixtures::Mesh m = fixtures::octasphere(6);
  SurfaceMesh om = to_surface_mesh(m.positions, m.faces);
  // Squeeze one cap of the sphere: uneven areas, still on the sphere.
  for (auto v : om.vertices()) {
    auto q = om.point(v);
    if (q[2] > 0) q[2] *= 1.6, om.set_point(v, q.normalized());
  }
  const ReferenceSurface ref(m.positions, m.faces);
  std::vector<Vec3> p0, p1;
  std::vector<Triangle> f;
  from_surface_mesh(om, p0, f);
  const MeshStats before = mesh_stats(p0, f);
  EXPECT_GT(even_areas(om, ref, 20, 30.0), 0);
  from_surface_mesh(om, p1, f);
  const MeshStats after = mesh_stats(p1, f);
  EXPECT_LT(after.area_cv, 0.8 * before.area_cv) << before.area_cv << " -> " << after.area_cv;
  EXPECT_GE(after.min_angle_deg, std::min(before.min_angle_deg, 30.0) - 1e-9);
  for (const Vec3& q : p1) EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]), 1.0, 0.02);
}

TEST(Remesh, CollapsesKeepASpikeWithinTheirDeviationBound) {
  // A unit lattice with one inner vertex lifted into a spike 1.2 high, then collapsed at 2.5.
  fixtures::Mesh m = fixtures::lattice(16, 16);
  const int32_t tip = 8 * 17 + 4;
  m.positions[tip][2] = 1.2;
  auto highest_after = [&](double max_deviation) {
    SurfaceMesh mesh = to_surface_mesh(m.positions, m.faces);
    EXPECT_GT(collapse_short_edges(mesh, 2.5, 5.0, nullptr, max_deviation), 50);
    mesh.garbage_collection();
    double z = 0;
    for (auto v : mesh.vertices()) z = std::max(z, mesh.point(v)[2]);
    return z;
  };
  // Unbounded, the spike is collapsed away; bounded, each removed vertex stays within 0.3 of the
  // faces that replace it, and the tip stays.
  EXPECT_LT(highest_after(std::numeric_limits<double>::infinity()), 0.5);
  EXPECT_NEAR(highest_after(0.3), 1.2, 1e-12);
}
