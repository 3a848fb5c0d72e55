// surfsynth._core: the private native part of the surfsynth package. Each topic binds itself.
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "surfsynth native core (private: use the surfsynth package)";
  m.attr("__version__") = SURFSYNTH_VERSION;
  namespace ss = surfsynth::python;
  ss::py::register_exception<surfsynth::Cancelled>(m, "Cancelled");
  ss::bind_limits(m);
  ss::bind_hierarchy(m);
  ss::bind_analysis(m);
  ss::bind_synthesis(m);
  ss::bind_bake(m);
  ss::bind_image_io(m);
  ss::bind_surface(m);
}
