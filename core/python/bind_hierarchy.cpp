// Hierarchy (either side) and pyramids over it.
#include <memory>

#include "bindings.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"
#include "surfsynth/hierarchy/pyramid.hpp"

namespace surfsynth::python {

FaceValues values_from_array(const InArray<float>& a, const std::string& what) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(what + " must be an (F, 3) array, got shape " + std::string(py::str(py::make_tuple(a.request().shape))));
  FaceValues out(a.shape(0));
  if (!out.empty()) std::memcpy(out.data(), a.data(), out.size() * sizeof(Rgb));
  for (size_t f = 0; f < out.size(); ++f)
    for (float v : out[f])
      if (!std::isfinite(v)) throw InputError(what + " has a non-finite value at row " + std::to_string(f));
  return out;
}

namespace {

// A pyramid together with the operators that made it, so reconstruct() needs nothing else.
struct PyramidHandle {
  std::shared_ptr<const PyramidOperators> operators;
  Pyramid pyramid;
  UpsampleMode mode;
};

const Level& level_at(const Hierarchy& h, int k) {
  if (k < 0 || k >= h.level_count())
    throw py::index_error("level " + std::to_string(k) + " out of range 0.." + std::to_string(h.level_count() - 1));
  return h.levels[k];
}

py::list values_list(const std::vector<FaceValues>& levels) {
  py::list out;
  for (const FaceValues& v : levels) {
    if (v.empty()) out.append(py::none());
    else out.append(rows_to_array<float>(v, 3));
  }
  return out;
}

}  // namespace

void bind_hierarchy(py::module_& m) {
  py::class_<Hierarchy, std::shared_ptr<Hierarchy>>(m, "Hierarchy",
      "Triangulations per level, four children per face (centre, corners at v0, v1, v2).")
      .def_property_readonly("face_counts", &Hierarchy::face_counts)
      .def_property_readonly("level_count", &Hierarchy::level_count)
      .def_property_readonly("has_parity", &Hierarchy::has_parity)
      .def("vertices", [](const Hierarchy& h, int k) { return rows_to_array<double>(level_at(h, k).positions, 3); })
      .def("faces", [](const Hierarchy& h, int k) { return rows_to_array<int32_t>(level_at(h, k).faces, 3); })
      .def("centroids", [](const Hierarchy& h, int k) { return rows_to_array<double>(level_at(h, k).centroids, 3); })
      .def("areas", [](const Hierarchy& h, int k) { return vector_to_array(level_at(h, k).areas); })
      .def("twins", [](const Hierarchy& h, int k) { return rows_to_array<int32_t>(level_at(h, k).twins, 3); })
      .def("parents", [](const Hierarchy& h, int k) { return vector_to_array(level_at(h, k).parents); })
      .def("children", [](const Hierarchy& h, int k) -> py::object {
        const Level& l = level_at(h, k);
        if (l.children.empty()) return py::none();
        return rows_to_array<int32_t>(l.children, 4);
      })
      .def("parity", [](const Hierarchy& h, int k) -> py::object {
        const Level& l = level_at(h, k);
        if (!l.has_parity()) return py::none();
        return vector_to_array(l.parity);
      })
      .def("boundary_vertices", [](const Hierarchy& h, int k) { return vector_to_array(level_at(h, k).boundary_vertices); })
      .def("creases", [](const Hierarchy& h, int k) -> py::object {
        const Level& l = level_at(h, k);
        if (!l.has_creases()) return py::none();
        return rows_to_array<uint8_t>(l.creases, 3);
      })
      .def("crease_edges", [](const Hierarchy& h, int k) {
        // Each crease edge once, as (a, b) with a < b.
        const Level& l = level_at(h, k);
        std::vector<std::array<int32_t, 2>> edges;
        for (size_t f = 0; f < l.creases.size(); ++f)
          for (int e = 0; e < 3; ++e) {
            const int32_t a = l.faces[f][e], b = l.faces[f][(e + 1) % 3];
            if (l.creases[f][e] && a < b) edges.push_back({a, b});
          }
        return rows_to_array<int32_t>(edges, 2);
      })
      .def("corner_vertices", [](const Hierarchy& h, int k) -> py::object {
        const Level& l = level_at(h, k);
        if (l.corner_vertices.empty()) return py::none();
        return vector_to_array(l.corner_vertices);
      })
      .def("neighbourhoods", [](const Hierarchy& h, int k, int size) {
        const Level& l = level_at(h, k);
        const Neighbourhoods n = build_neighbourhoods(l, size > 0 ? size : neighbourhood_size(k));
        py::array_t<int32_t> out({static_cast<py::ssize_t>(l.face_count()), static_cast<py::ssize_t>(n.size)});
        if (!n.faces.empty()) std::memcpy(out.mutable_data(), n.faces.data(), n.faces.size() * sizeof(int32_t));
        return out;
      }, py::arg("k"), py::arg("size") = 0)
      .def("eligible", [](const Hierarchy& h, int k) {
        const Level& l = level_at(h, k);
        const auto e = eligible_faces(l, build_neighbourhoods(l, neighbourhood_size(k)));
        py::array_t<bool> out(static_cast<py::ssize_t>(e.size()));
        for (size_t i = 0; i < e.size(); ++i) out.mutable_at(i) = e[i] != 0;
        return out;
      })
      .def("sigma", [](const Hierarchy& h, int k) { return max_adjacent_centroid_distance(level_at(h, k)); })
      .def("check", &check_hierarchy, "List of violated invariants (empty when the hierarchy is sound).");

  py::class_<PyramidHandle, std::shared_ptr<PyramidHandle>>(m, "Pyramid")
      .def_property_readonly("gaussian", [](const PyramidHandle& p) { return values_list(p.pyramid.gaussian); })
      .def_property_readonly("laplacian", [](const PyramidHandle& p) { return values_list(p.pyramid.laplacian); })
      .def_property_readonly("upsample", [](const PyramidHandle& p) { return std::string(to_string(p.mode)); })
      .def("reconstruct", [](const PyramidHandle& p) {
        FaceValues out;
        {
          py::gil_scoped_release release;
          out = reconstruct(*p.operators, p.pyramid, p.mode);
        }
        return rows_to_array<float>(out, 3);
      });

  m.def("laplacian_pyramid",
        [](std::shared_ptr<Hierarchy> h, const InArray<float>& finest, const std::string& upsample,
           const std::string& kernel_width) {
          auto handle = std::make_shared<PyramidHandle>();
          handle->mode = parse_upsample_mode(upsample);
          const KernelWidth width = parse_kernel_width(kernel_width);
          FaceValues values = values_from_array(finest, "finest_values");
          py::gil_scoped_release release;
          handle->operators = std::make_shared<PyramidOperators>(h, true, width);
          handle->pyramid = build_pyramid(*handle->operators, values, handle->mode);
          return handle;
        },
        py::arg("hierarchy"), py::arg("finest_values"), py::arg("upsample"), py::arg("kernel_width") = "largest");

  m.def("band_energies",
        [](std::shared_ptr<Hierarchy> h, const InArray<float>& finest, const std::string& upsample,
           const std::string& kernel_width, int32_t faces, uint64_t seed) {
          const UpsampleMode mode = parse_upsample_mode(upsample);
          const KernelWidth width = parse_kernel_width(kernel_width);
          if (faces < 1) throw InputError("faces must be at least 1");
          FaceValues values = values_from_array(finest, "finest_values");
          py::gil_scoped_release release;
          const PyramidOperators operators(h, false, width);
          return band_energies(operators, values, mode, faces, seed);
        },
        py::arg("hierarchy"), py::arg("finest_values"), py::arg("upsample"), py::arg("kernel_width") = "largest",
        py::arg("faces") = 20000, py::arg("seed") = 0,
        "Per level k >= 1, the area-weighted mean squared Laplacian of the values' pyramid over at most "
        "`faces` faces of each level drawn at random (seeded).");

}

}  // namespace surfsynth::python
