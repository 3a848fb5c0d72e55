// libFuzzer harness: bytes -> a small vertex/face array -> validate_mesh -> remesh -> butterfly
// subdivision. Bad meshes must be refused with InputError; everything else must remesh and
// subdivide into a hierarchy that passes check_hierarchy. Any other exception, a sanitizer report
// or a crash is a finding.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fuzz_bytes.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/mesh/mesh_input.hpp"
#include "surfsynth/remesh/remesh.hpp"
#include "surfsynth/hierarchy/surface_hierarchy.hpp"

using namespace surfsynth;


extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  const int nv = int(in.range(0, 40));
  const int nf = int(in.range(0, 48));
  const uint8_t flags = in.u8();
  std::vector<Vec3> vertices(nv);
  for (Vec3& p : vertices)
    for (double& c : p) c = in.coordinate();
  std::vector<Triangle> faces(nf);
  for (Triangle& t : faces)
    for (int32_t& i : t) {
      const uint8_t b = in.u8();
      // Mostly valid indices, sometimes just past the end, negative or huge.
      i = b < 250 || nv == 0 ? (nv ? b % nv : b) : b == 250 ? nv : b == 251 ? -1 : b == 252 ? INT32_MAX : INT32_MIN;
    }

  InputMesh mesh;
  try {
    mesh = validate_mesh(vertices, faces);
  } catch (const InputError&) {
    return 0;  // refused with a message: what should happen to bad input
  }
  RemeshOptions options;
  options.target_faces = 8 + int64_t(flags & 0x3f) * 4;  // 8 .. 260 faces
  options.two_colourable = (flags & 0x40) ? TwoColourable::Off : TwoColourable::Auto;
  // attempts and iterations stay at their defaults, what every caller of the Python API gets.
  options.seed = in.u8() + ((flags & 0x80) ? 256 : 0);
  // Known limitation, left to the remesher (docs/design.md "Remeshing calibration"): on needle-shaped input, an
  // edge thousands of target edge lengths long, the first split pass of the isotropic stage runs for
  // tens of seconds before its face-count bound (checked once per pass) stops it. Such inputs are
  // skipped here so that the fuzzer keeps looking for other faults; regressions/mesh/needle-* keep one.
  {
    double area = 0, longest = 0;
    for (const Triangle& t : mesh.faces) {
      const Vec3 &p = mesh.positions[t[0]], &q = mesh.positions[t[1]], &r = mesh.positions[t[2]];
      const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, w[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
      const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int e = 0; e < 3; ++e) {
        const Vec3 &a = mesh.positions[t[e]], &b = mesh.positions[t[(e + 1) % 3]];
        longest = std::max(longest, std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
      }
    }
    const double target_edge = std::sqrt(4.0 * area / (std::sqrt(3.0) * double(options.target_faces)));
    if (!(longest < 64.0 * target_edge)) return 0;
  }
  RemeshResult base;
  try {
    base = remesh(mesh, options);
  } catch (const InputError&) {
    return 0;  // e.g. a surface the remesher refuses with a message
  }
  if (base.faces.empty()) return 0;
  const Hierarchy h = subdivide_hierarchy(base, 2);
  const auto problems = check_hierarchy(h);
  if (!problems.empty()) {
    std::fprintf(stderr, "fuzz_mesh: hierarchy check failed: %s\n", problems.front().c_str());
    std::abort();
  }
  return 0;
}
