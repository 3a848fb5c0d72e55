// The surface side: remesh (§4.2) and the remeshed, butterfly-subdivided hierarchy (§4.3).
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>

#include "bindings.hpp"
#include "surfsynth/mesh/mesh_extent.hpp"
#include "surfsynth/mesh/seam_zipping.hpp"
#include "surfsynth/remesh/closest_point.hpp"
#include "surfsynth/remesh/remesh.hpp"
#include "surfsynth/hierarchy/surface_hierarchy.hpp"

namespace surfsynth::python {
namespace {

std::string shape_of(const py::array& a) { return std::string(py::str(py::make_tuple(a.request().shape))); }

std::vector<Vec3> vertices_from(const InArray<double>& a) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError("vertices must be a (V, 3) float array, got shape " + shape_of(a));
  std::vector<Vec3> out(a.shape(0));
  if (!out.empty()) std::memcpy(out.data(), a.data(), out.size() * sizeof(Vec3));
  return out;
}

// Rows of K vertex indices from an (N, K) int64 array; `row` names row i in messages. Indices beyond
// int32 must not wrap into valid ones; validate_mesh and check_feature_edges report the rest.
template <size_t K>
std::vector<std::array<int32_t, K>> index_rows(const InArray<int64_t>& a, const std::string& what,
                                               const std::function<std::string(size_t)>& row) {
  if (a.ndim() != 2 || a.shape(1) != py::ssize_t(K))
    throw InputError(what + ", got shape " + shape_of(a));
  std::vector<std::array<int32_t, K>> out(a.shape(0));
  const int64_t* p = a.data();
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t k = 0; k < K; ++k) {
      const int64_t v = p[K * i + k];
      if (v < INT32_MIN || v > INT32_MAX)
        throw InputError(row(i) + " refers to vertex " + std::to_string(v) + ", outside the int32 range");
      out[i][k] = int32_t(v);
    }
  return out;
}

std::vector<Triangle> faces_from(const InArray<int64_t>& a) {
  return index_rows<3>(a, "faces must be an (F, 3) integer array",
                       [](size_t f) { return "face " + std::to_string(f); });
}

// (E, 2) integer pairs of the caller's vertices, or None for none.
std::vector<Edge> edges_from(const py::object& edges) {
  if (edges.is_none()) return {};
  const auto a = edges.cast<InArray<int64_t>>();
  if (a.size() == 0) return {};
  return index_rows<2>(a, "feature_edges must be an (E, 2) integer array of vertex pairs",
                       [](size_t i) { return "feature_edges[" + std::to_string(i) + "]"; });
}

py::list histogram(const std::vector<int64_t>& h) {
  py::list out;
  for (int64_t c : h) out.append(c);
  return out;
}

py::dict repairs_dict(const MeshRepairs& r) {
  py::dict d;
  d["welded_vertices"] = r.welded_vertices;
  d["collapsed_faces"] = r.collapsed_faces;
  d["degenerate_faces"] = r.degenerate_faces;
  d["duplicate_faces"] = r.duplicate_faces;
  d["nonmanifold_edges"] = r.nonmanifold_edges;
  d["overlapping_faces"] = r.overlapping_faces;
  d["stranded_faces"] = r.stranded_faces;
  d["split_vertices"] = r.split_vertices;
  return d;
}

py::dict stats_dict(const RemeshStats& s) {
  py::dict d;
  d["genus_in"] = s.input.genus;
  d["genus_out"] = s.output.topology.genus;
  d["boundary_loops_in"] = s.input.boundary_loops;
  d["boundary_loops_out"] = s.output.topology.boundary_loops;
  d["components_in"] = s.input.components;
  d["components_out"] = s.output.topology.components;
  d["face_count"] = s.output.face_count;
  d["vertex_count"] = s.output.vertex_count;
  d["valence_interior"] = histogram(s.output.valence_interior);
  d["valence_boundary"] = histogram(s.output.valence_boundary);
  d["valence6_fraction"] = s.output.valence6_fraction;
  d["odd_interior"] = s.output.odd_interior;
  d["min_angle_deg"] = s.output.min_angle_deg;
  d["angle_p1_deg"] = s.output.angle_p1_deg;
  d["area_cv"] = s.output.area_cv;
  d["hausdorff_rel"] = s.hausdorff_rel;
  d["hausdorff_mean_rel"] = s.hausdorff_mean_rel;
  d["hausdorff_at"] = py::make_tuple(s.hausdorff_at[0], s.hausdorff_at[1], s.hausdorff_at[2]);
  d["two_colourable"] = s.two_colourable;
  d["odd_nodes_before_repair"] = s.odd_nodes_before_repair;
  d["repair_splits"] = s.repair_splits;
  d["repair_collapses"] = s.repair_collapses;
  d["repair_double_flips"] = s.repair_double_flips;
  d["odd_cycles_before_repair"] = s.odd_cycles_before_repair;
  d["cycle_splits"] = s.cycle_splits;
  d["held_rims"] = s.held_rims;
  d["attempts"] = s.attempts;
  d["refine_steps"] = s.refine_steps;
  d["seconds"] = s.seconds;
  d["repairs"] = repairs_dict(s.repairs);
  d["feature_edges_in"] = s.feature_edges_in;
  d["feature_edges_out"] = s.feature_edges_out;
  d["corners_in"] = s.corners_in;
  d["corners_out"] = s.corners_out;
  d["smooth_min_angle_deg"] = s.smooth_min_angle_deg;
  d["smooth_angle_p1_deg"] = s.smooth_angle_p1_deg;
  d["smooth_area_cv"] = s.smooth_area_cv;
  d["feature_min_angle_deg"] = s.feature_min_angle_deg;
  d["feature_angle_p1_deg"] = s.feature_angle_p1_deg;
  return d;
}

py::dict result_dict(const RemeshResult& r) {
  py::dict d;
  d["vertices"] = rows_to_array<double>(r.positions, 3);
  d["faces"] = rows_to_array<int32_t>(r.faces, 3);
  d["parity"] = r.parity.empty() ? py::object(py::none()) : py::object(vector_to_array(r.parity));
  d["stats"] = stats_dict(r.stats);
  d["feature_edges"] = rows_to_array<int32_t>(r.features.edges, 2);
  d["corners"] = vector_to_array(r.features.corners);
  py::list notes;
  for (const std::string& n : r.notes) notes.append(n);
  d["notes"] = notes;
  return d;
}

}  // namespace

void bind_surface(py::module_& m) {
  bind_modes(m, "TwoColourable", kTwoColourableModes, "remesh(two_colourable=...): 'auto' or 'off'.");
  bind_modes(m, "FeatureMode", kFeatureModes, "remesh(features=...): 'auto', 'edges' or 'off'.");
  py::class_<RemeshOptions> options(m, "RemeshOptions",
                                    "The remesher's options (remesh.hpp): one attribute per field of RemeshOptions.FIELDS; "
                                    "check() raises for a value out of range. The caller's feature edges are an argument "
                                    "of remesh() beside them.");
  options.def(py::init<>());
  bind_option_fields(options, kRemeshFields);
  m.def(
      "mesh_extent",
      [](const InArray<double>& vertices, const InArray<int64_t>& faces) {
        const MeshExtent e = mesh_extent(vertices_from(vertices), faces_from(faces));
        return py::make_tuple(e.diagonal, e.area);
      },
      py::arg("vertices"), py::arg("faces"),
      "(bounding-box diagonal of the used vertices, total area); InputError for bad references.");
  // The remesh tuning knobs (the table's rows after remesh()'s keywords): name -> (type, lowest, highest).
  py::dict knobs;
  for (size_t i = kRemeshKeywords; i < kRemeshFields.size(); ++i) {
    const RemeshField& knob = kRemeshFields[i];
    const bool integer = std::holds_alternative<int RemeshOptions::*>(knob.member);
    knobs[knob.name] = py::make_tuple(integer ? "int" : "float", knob.lowest, knob.highest);
  }
  m.attr("REMESH_TUNING") = knobs;
  m.def(
      "closest_points",
      [](const InArray<double>& vertices, const InArray<int64_t>& elements, const InArray<double>& queries) {
        const std::vector<Vec3> v = vertices_from(vertices);
        const std::vector<Vec3> q = vertices_from(queries);
        if (elements.ndim() != 2 || (elements.shape(1) != 3 && elements.shape(1) != 2) || elements.shape(0) == 0)
          throw InputError("elements must be a non-empty (F, 3) array of triangles or (E, 2) of segments, got shape " +
                           shape_of(elements));
        const int64_t* e = elements.data();
        const size_t n = size_t(elements.shape(0)), k = size_t(elements.shape(1));
        for (size_t i = 0; i < n * k; ++i)
          if (e[i] < 0 || size_t(e[i]) >= v.size())
            throw InputError("element " + std::to_string(i / k) + " refers to vertex " + std::to_string(e[i]) +
                             ", outside 0.." + std::to_string(int64_t(v.size()) - 1));
        py::array_t<double> distance(static_cast<py::ssize_t>(q.size()));
        py::array_t<double> points({static_cast<py::ssize_t>(q.size()), py::ssize_t(3)});
        double* d = distance.mutable_data();
        double* p = points.mutable_data();
        {
          py::gil_scoped_release release;
          ClosestPointTree tree;
          if (k == 3) {
            std::vector<Triangle> t(n);
            for (size_t i = 0; i < n; ++i) t[i] = {int32_t(e[3 * i]), int32_t(e[3 * i + 1]), int32_t(e[3 * i + 2])};
            tree = ClosestPointTree(v, t);
          } else {
            std::vector<std::array<int32_t, 2>> s(n);
            for (size_t i = 0; i < n; ++i) s[i] = {int32_t(e[2 * i]), int32_t(e[2 * i + 1])};
            tree = ClosestPointTree::from_segments(v, s);
          }
          int32_t hint = kNone;
          for (size_t i = 0; i < q.size(); ++i) {
            const ClosestHit hit = tree.closest(q[i], hint);
            hint = hit.primitive;
            d[i] = std::sqrt(hit.distance2);
            for (int c = 0; c < 3; ++c) p[3 * i + c] = hit.point[c];
          }
        }
        return py::make_tuple(distance, points);
      },
      py::arg("vertices"), py::arg("elements"), py::arg("queries"),
      "Distances from (Q, 3) query points to the closest of the triangles (F, 3) or segments (E, 2) over\n"
      "(V, 3) vertices, and the closest points: (distances (Q,), points (Q, 3)). For measurements.");
  m.def(
      "zip_seams",
      [](const InArray<double>& vertices, const InArray<int64_t>& faces) {
        std::vector<Vec3> v = vertices_from(vertices);
        std::vector<Triangle> f = faces_from(faces);
        ZippedMesh zipped;
        {
          py::gil_scoped_release release;
          zipped = zip_split_seams(v, f);
        }
        return py::make_tuple(rows_to_array<double>(zipped.positions, 3), rows_to_array<int32_t>(zipped.faces, 3),
                              zipped.merged_vertices, vector_to_array(zipped.new_index));
      },
      py::arg("vertices"), py::arg("faces"),
      "Split seams closed (seam_zipping.hpp): (vertices, faces, merged vertex count, new index of every\n"
      "caller vertex).");
  m.def(
      "repair_mesh",
      [](const InArray<double>& vertices, const InArray<int64_t>& faces, bool repair) {
        std::vector<Vec3> v = vertices_from(vertices);
        std::vector<Triangle> f = faces_from(faces);
        InputMesh mesh;
        MeshRepairs repairs;
        {
          py::gil_scoped_release release;
          mesh = repair ? repair_and_validate(v, f, &repairs) : validate_mesh(v, f);
        }
        py::dict d;
        d["vertices"] = rows_to_array<double>(mesh.positions, 3);
        d["faces"] = rows_to_array<int32_t>(mesh.faces, 3);
        d["input_vertex"] = vector_to_array(mesh.input_vertex);
        d["repairs"] = repairs_dict(repairs);
        py::list notes;
        for (const std::string& n : mesh.notes) notes.append(n);
        d["notes"] = notes;
        return d;
      },
      py::arg("vertices"), py::arg("faces"), py::arg("repair") = true,
      "The mesh as remesh() takes it in: repaired (repair=True) and validated, or only validated.\n"
      "Returns a dict: vertices, faces, input_vertex, repairs (counts), notes.");
  m.def(
      "remesh",
      [](const InArray<double>& vertices, const InArray<int64_t>& faces, RemeshOptions options,
         const py::object& feature_edges) {
        std::vector<Vec3> v = vertices_from(vertices);
        std::vector<Triangle> f = faces_from(faces);
        options.feature_edges = edges_from(feature_edges);
        RemeshResult r;
        {
          py::gil_scoped_release release;
          r = remesh(v, f, options);
        }
        return result_dict(r);
      },
      py::arg("vertices"), py::arg("faces"), py::arg("options"), py::arg("feature_edges") = py::none(),
      "Remeshes (V, 3) vertices and (F, 3) faces with RemeshOptions (§4.2); feature_edges: (E, 2) vertex pairs\n"
      "kept sharp. Returns a dict: vertices, faces, parity (None or (F,) uint8 0/1: the 2-colouring),\n"
      "feature_edges (E, 2), corners, stats, notes.");
  m.def(
      "build_surface_hierarchy",
      [](const InArray<double>& vertices, const InArray<int64_t>& faces, int levels, RemeshOptions options,
         const py::object& feature_edges) {
        std::vector<Vec3> v = vertices_from(vertices);
        std::vector<Triangle> f = faces_from(faces);
        options.feature_edges = edges_from(feature_edges);
        SurfaceHierarchy s;
        {
          py::gil_scoped_release release;
          s = build_surface_hierarchy(v, f, levels, options);
        }
        auto hierarchy = std::make_shared<Hierarchy>(std::move(s.hierarchy));
        return py::make_tuple(py::cast(hierarchy), result_dict(s.remesh));
      },
      py::arg("vertices"), py::arg("faces"), py::arg("levels"), py::arg("options"), py::arg("feature_edges") = py::none(),
      "Remeshes to options.target_faces faces, then subdivides levels-1 times with the modified butterfly\n"
      "(§4.3). Returns (Hierarchy, remesh dict as from remesh()).");
}

}  // namespace surfsynth::python
