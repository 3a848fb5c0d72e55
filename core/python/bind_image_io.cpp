// Reading image files: the PNG scanline filters (zlib and the chunks are read in Python).
#include <string_view>

#include "bindings.hpp"
#include "surfsynth/image/png_scanlines.hpp"

namespace surfsynth::python {

void bind_image_io(py::module_& m) {
  m.def("unfilter_png_scanlines",
        [](const py::bytes& filtered, size_t rows, size_t row_bytes, int bytes_per_pixel) {
          const std::string_view data(filtered);
          std::vector<uint8_t> out;
          {
            py::gil_scoped_release release;
            out = unfilter_png_scanlines(reinterpret_cast<const uint8_t*>(data.data()), data.size(), rows, row_bytes,
                                         bytes_per_pixel);
          }
          return py::bytes(reinterpret_cast<const char*>(out.data()), out.size());
        },
        py::arg("filtered"), py::arg("rows"), py::arg("row_bytes"), py::arg("bytes_per_pixel"));
}

}  // namespace surfsynth::python
