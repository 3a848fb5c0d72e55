#include "surfsynth/mesh/surface_mesh.hpp"

#include "surfsynth/base/errors.hpp"

namespace surfsynth {

SurfaceMesh to_surface_mesh(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces) {
  SurfaceMesh mesh;
  mesh.reserve(positions.size(), positions.size() + faces.size(), faces.size());
  for (const Vec3& p : positions) mesh.add_vertex(SurfaceMesh::Point(p[0], p[1], p[2]));
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    const auto fh = mesh.add_face(mesh.vertex_handle(t[0]), mesh.vertex_handle(t[1]), mesh.vertex_handle(t[2]));
    // OpenMesh drops complex faces with only a log line; validated input must never hit this.
    SURFSYNTH_CHECK(fh.is_valid(), "OpenMesh refused face " + std::to_string(f));
  }
  SURFSYNTH_CHECK(mesh.n_faces() == faces.size(), "OpenMesh face count differs from the input");
  return mesh;
}

void from_surface_mesh(const SurfaceMesh& mesh, std::vector<Vec3>& positions, std::vector<Triangle>& faces) {
  positions.resize(mesh.n_vertices());
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    positions[v.idx()] = {p[0], p[1], p[2]};
  }
  faces.clear();
  faces.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    Triangle t{};
    int i = 0;
    for (auto v : mesh.fv_range(f)) t[i++] = v.idx();
    faces.push_back(t);
  }
}

}  // namespace surfsynth
