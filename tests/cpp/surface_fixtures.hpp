#pragma once
// Test meshes for the surface side: tiny OBJ/OFF readers for the meshes shipped in tests/data (see
// tests/data/SOURCES.md) and for the optional, larger shared data set, and procedural fixtures with
// known topology.
#include <cmath>
#include <cstdlib>
#include <array>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth::fixtures {

struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> faces;
};

// The shipped test data (always there) and the shared data set (tested as well when present, never needed).
inline std::string test_data_dir() { return SURFSYNTH_TEST_DATA; }
inline std::string shared_data_dir() {
  const char* env = std::getenv("SURFSYNTH_SHARED_DATA");
  return env && *env ? env : SURFSYNTH_SHARED_DATA;
}

// Reads OBJ ("v", "f" with optional /vt/vn, polygons fanned) or OFF. Returns an empty mesh on failure.
inline Mesh read_mesh(const std::string& path) {
  Mesh m;
  std::ifstream in(path);
  if (!in) return m;
  const bool off = path.size() > 4 && path.substr(path.size() - 4) == ".off";
  std::string line;
  if (off) {
    std::string header;
    in >> header;
    long nv = 0, nf = 0, ne = 0;
    in >> nv >> nf >> ne;
    m.positions.resize(nv);
    for (auto& p : m.positions) in >> p[0] >> p[1] >> p[2];
    for (long f = 0; f < nf; ++f) {
      int n = 0;
      in >> n;
      std::vector<int32_t> idx(n);
      for (auto& i : idx) in >> i;
      for (int k = 1; k + 1 < n; ++k) m.faces.push_back({idx[0], idx[k], idx[k + 1]});
    }
    return m;
  }
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Vec3 p{};
      s >> p[0] >> p[1] >> p[2];
      m.positions.push_back(p);
    } else if (tag == "f") {
      std::vector<int32_t> idx;
      std::string tok;
      while (s >> tok) {
        int i = std::stoi(tok.substr(0, tok.find('/')));
        idx.push_back(i < 0 ? int32_t(m.positions.size()) + i : i - 1);
      }
      for (size_t k = 1; k + 1 < idx.size(); ++k) m.faces.push_back({idx[0], idx[k], idx[k + 1]});
    }
  }
  return m;
}

// Octahedron refined `n` times by 1-to-4 midpoint splits, projected on the unit sphere:
// 2-colourable, six valence-4 vertices, the rest valence 6.
inline Mesh octasphere(int n) {
  Mesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int it = 0; it < n; ++it) {
    std::vector<Triangle> out;
    std::vector<std::pair<std::pair<int32_t, int32_t>, int32_t>> mids;
    auto mid = [&](int32_t a, int32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      for (const auto& [k, v] : mids)
        if (k == key) return v;
      Vec3 p;
      for (int c = 0; c < 3; ++c) p[c] = 0.5 * (m.positions[a][c] + m.positions[b][c]);
      const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      for (double& x : p) x /= l;
      m.positions.push_back(p);
      mids.push_back({key, int32_t(m.positions.size() - 1)});
      return int32_t(m.positions.size() - 1);
    };
    for (const Triangle& t : m.faces) {
      const int32_t a = mid(t[0], t[1]), b = mid(t[1], t[2]), c = mid(t[2], t[0]);
      out.push_back({a, b, c});
      out.push_back({t[0], a, c});
      out.push_back({t[1], b, a});
      out.push_back({t[2], c, b});
    }
    m.faces = out;
  }
  return m;
}

// The regular icosahedron: twelve vertices of valence 5, edge length 2.
inline Mesh icosahedron() {
  const double g = (1 + std::sqrt(5.0)) / 2;
  Mesh m;
  m.positions = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                 {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  m.faces = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
             {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  return m;
}

// Periodic lattice on a torus (n x m vertices, radii R > r), all valence 6.
inline Mesh torus(int n, int m, double R = 1.0, double r = 0.4) {
  Mesh out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
      out.positions.push_back({(R + r * surfsynth::pmath::cos(v)) * surfsynth::pmath::cos(u), (R + r * surfsynth::pmath::cos(v)) * surfsynth::pmath::sin(u), r * surfsynth::pmath::sin(v)});
    }
  auto id = [&](int i, int j) { return int32_t(((i % n + n) % n) * m + ((j % m + m) % m)); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      out.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      out.faces.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return out;
}

// Open cylinder (n around, m rows): two boundary loops.
inline Mesh cylinder(int n, int m, double radius = 1.0, double height = 2.0) {
  Mesh out;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = 2 * M_PI * (i + 0.5 * j) / n;
      out.positions.push_back({radius * surfsynth::pmath::cos(u), radius * surfsynth::pmath::sin(u), height * j / (m - 1)});
    }
  auto id = [&](int i, int j) { return int32_t(j * n + (i % n + n) % n); };
  for (int j = 0; j + 1 < m; ++j)
    for (int i = 0; i < n; ++i) {
      out.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      out.faces.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return out;
}

// Planar equilateral lattice patch (a parallelogram: a disk), (n+1) x (m+1) vertices, edge length 1.
inline Mesh lattice(int n, int m) {
  Mesh out;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) out.positions.push_back({i + 0.5 * j, j * std::sqrt(3.0) / 2, 0.0});
  auto id = [&](int i, int j) { return int32_t(j * (n + 1) + i); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      out.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      out.faces.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return out;
}

// Splits edge (a, b) of a face list at its midpoint (both faces on it).
inline void split_edge(Mesh& mesh, int32_t a, int32_t b) {
  Vec3 p;
  for (int c = 0; c < 3; ++c) p[c] = 0.5 * (mesh.positions[a][c] + mesh.positions[b][c]);
  mesh.positions.push_back(p);
  const int32_t v = int32_t(mesh.positions.size() - 1);
  std::vector<Triangle> out;
  for (const Triangle& t : mesh.faces) {
    int e = -1;
    for (int k = 0; k < 3; ++k)
      if ((t[k] == a && t[(k + 1) % 3] == b) || (t[k] == b && t[(k + 1) % 3] == a)) e = k;
    if (e < 0) {
      out.push_back(t);
      continue;
    }
    out.push_back({t[e], v, t[(e + 2) % 3]});
    out.push_back({v, t[(e + 1) % 3], t[(e + 2) % 3]});
  }
  mesh.faces = out;
}

// docs/design.md "Surface side": a 6 x 6 lattice torus with the six edges under the closed apex chain
// (k, -2k) split.
// Valences {4: 6, 6: 30, 8: 6}, all even, and not 2-colourable.
inline Mesh even_odd_torus() {
  Mesh m = torus(6, 6, 3.0, 1.0);
  auto id = [](int i, int j) { return int32_t(((i % 6 + 6) % 6) * 6 + ((j % 6 + 6) % 6)); };
  for (int k = 0; k < 6; ++k) split_edge(m, id(k, -2 * k - 1), id(k + 1, -2 * k - 1));
  return m;
}

// The cube [-1, 1]^3 with n x n quads (two triangles each) per side, ccw seen from outside: 12
// feature edges of 90 degrees (n mesh edges each) and 8 corners.
inline Mesh box(int n) {
  Mesh out;
  std::map<std::array<int, 3>, int32_t> index;  // integer grid coordinates in 0..n
  auto vertex = [&](std::array<int, 3> g) {
    const auto it = index.find(g);
    if (it != index.end()) return it->second;
    out.positions.push_back({2.0 * g[0] / n - 1, 2.0 * g[1] / n - 1, 2.0 * g[2] / n - 1});
    return index[g] = int32_t(out.positions.size() - 1);
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      auto at = [&](int i, int j) {
        std::array<int, 3> g{};
        g[axis] = side * n, g[u] = i, g[w] = j;
        return vertex(g);
      };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const int32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
          // (u, w, axis) is right-handed, so (a, b, c) is ccw seen from +axis.
          if (side == 1) out.faces.push_back({a, b, c}), out.faces.push_back({a, c, d});
          else out.faces.push_back({a, c, b}), out.faces.push_back({a, d, c});
        }
    }
  return out;
}

}  // namespace surfsynth::fixtures
