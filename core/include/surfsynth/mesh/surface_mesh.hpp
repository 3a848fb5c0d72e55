#pragma once
// The OpenMesh triangle mesh type used by the surface side (double precision, with status flags so
// that remeshing can delete elements) and its conversion from and to flat arrays.
#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh headers (OpenMesh rule)
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

struct SurfaceMeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
  FaceAttributes(OpenMesh::Attributes::Status);
};
using SurfaceMesh = OpenMesh::TriMesh_ArrayKernelT<SurfaceMeshTraits>;

// Builds an OpenMesh mesh from validated arrays (see validate_mesh). Throws InternalError if OpenMesh
// refuses a face, so that no face can be dropped silently.
SurfaceMesh to_surface_mesh(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces);

// Flat arrays of a mesh without deleted elements (call garbage_collection first if any were deleted).
void from_surface_mesh(const SurfaceMesh& mesh, std::vector<Vec3>& positions,
                       std::vector<Triangle>& faces);

}  // namespace surfsynth
