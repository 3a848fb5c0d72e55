// The analysis side: sample image -> two triangular-grid pyramids.
#include <memory>

#include "bindings.hpp"
#include "surfsynth/hierarchy/analysis_pyramid.hpp"

namespace surfsynth::python {

void bind_analysis(py::module_& m) {
  py::class_<AnalysisPyramid, std::shared_ptr<AnalysisPyramid>>(m, "AnalysisPyramid")
      .def_readonly("size", &AnalysisPyramid::size)
      .def_readonly("notes", &AnalysisPyramid::notes)
      .def_property_readonly("upsample", [](const AnalysisPyramid& a) { return std::string(to_string(a.upsample)); })
      .def_property_readonly("hierarchy", [](const AnalysisPyramid& a) {
        // The lattice is shared by both grids and owned by the operators; expose it read-only.
        return std::const_pointer_cast<Hierarchy>(a.operators->hierarchy);
      })
      .def("gaussian", [](const AnalysisPyramid& a, int grid, int k) {
        return rows_to_array<float>(a.grids.at(grid).gaussian.at(k), 3);
      })
      .def("laplacian", [](const AnalysisPyramid& a, int grid, int k) -> py::object {
        const FaceValues& l = a.grids.at(grid).laplacian.at(k);
        if (l.empty()) return py::none();
        return rows_to_array<float>(l, 3);
      })
      .def("reconstruct", [](const AnalysisPyramid& a, int grid) {
        FaceValues out;
        {
          py::gil_scoped_release release;
          out = reconstruct(*a.operators, a.grids.at(grid), a.upsample);
        }
        return rows_to_array<float>(out, 3);
      });

  m.def("minimum_sample_size", &minimum_sample_size, py::arg("levels"));
  m.def("prepared_sample_size", [](int64_t height, int64_t width, int levels, int max_size) {
    SampleOptions options;
    options.levels = levels;
    options.max_size = max_size;
    minimum_sample_size(levels);  // validates levels
    return prepared_sample_size(height, width, options);
  }, py::arg("height"), py::arg("width"), py::arg("levels"), py::arg("max_size"));

  m.def("analysis_pyramid",
        [](const InArray<float>& image, int levels, int max_size, const std::string& upsample) {
          if (image.ndim() != 3)
            throw InputError("image must be an H x W x C array, got " + std::to_string(image.ndim()) + " dimensions");
          AnalysisOptions options;
          options.sample.levels = levels;
          options.sample.max_size = max_size;
          options.upsample = parse_upsample_mode(upsample);
          const float* data = image.data();
          const auto h = image.shape(0), w = image.shape(1), c = image.shape(2);
          py::gil_scoped_release release;
          return std::make_shared<AnalysisPyramid>(build_analysis_pyramid(data, h, w, c, options));
        },
        py::arg("image"), py::arg("levels"), py::arg("max_size"), py::arg("upsample"));
}

}  // namespace surfsynth::python
