#include "surfsynth/remesh/mesh_predicates.hpp"

namespace surfsynth {

FlipNormals flip_normals(const SurfaceMesh& mesh, OpenMesh::EdgeHandle e) {
  const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
  const Point& pa = mesh.point(mesh.from_vertex_handle(h0));
  const Point& pb = mesh.point(mesh.to_vertex_handle(h0));
  const Point& pc = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)));
  const Point& pd = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h1)));
  FlipNormals f;
  f.old = triangle_normal(pa, pb, pc) + triangle_normal(pb, pa, pd);
  f.n1 = triangle_normal(pa, pd, pc);
  f.n2 = triangle_normal(pd, pb, pc);
  f.l1 = f.n1.norm(), f.l2 = f.n2.norm(), f.lo = f.old.norm();
  return f;
}

double mean_edge_length(const SurfaceMesh& mesh) {
  double total = 0;
  for (auto e : mesh.edges()) total += mesh.calc_edge_length(e);
  return mesh.n_edges() ? total / double(mesh.n_edges()) : 0.0;
}

double mean_boundary_edge_length(const SurfaceMesh& mesh) {
  double sum = 0;
  int64_t n = 0;
  for (auto e : mesh.edges())
    if (mesh.is_boundary(e)) sum += mesh.calc_edge_length(e), ++n;
  return n ? sum / double(n) : 0.0;
}

}  // namespace surfsynth
