#pragma once
// Shared pieces of the thin pybind11 layer: one bind_<topic> per file, numpy conversions here.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cstring>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/base/option_fields.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/base/progress.hpp"

namespace surfsynth::python {

namespace py = pybind11;

template <class T>
using InArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

// A C-contiguous numpy copy of `count` rows of `cols` values of type T.
template <class T, class Src>
py::array_t<T> rows_to_array(const std::vector<Src>& rows, py::ssize_t cols) {
  static_assert(sizeof(Src) % sizeof(T) == 0);
  py::array_t<T> out({static_cast<py::ssize_t>(rows.size()), cols});
  if (!rows.empty()) std::memcpy(out.mutable_data(), rows.data(), rows.size() * sizeof(Src));
  return out;
}

template <class T>
py::array_t<T> vector_to_array(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(out.mutable_data(), v.data(), v.size() * sizeof(T));
  return out;
}

// An (N, cols) array as N rows of type Row (cols values of T each), with a ValueError naming `what`.
template <class Row, class T>
std::vector<Row> rows_from(const InArray<T>& a, py::ssize_t cols, const std::string& what) {
  if (a.ndim() != 2 || a.shape(1) != cols)
    throw InputError(what + " must be an (N, " + std::to_string(cols) + ") array, got " + std::to_string(a.ndim()) +
                     " dimensions");
  std::vector<Row> out(a.shape(0));
  if (!out.empty()) std::memcpy(out.data(), a.data(), out.size() * sizeof(Row));
  return out;
}

// A mode enum as py::enum_, its values named by its name table (option_fields.hpp).
template <class Mode, size_t N>
void bind_modes(py::module_& m, const char* name, const std::array<ModeName<Mode>, N>& names, const char* doc) {
  py::enum_<Mode> e(m, name, doc);
  for (const auto& n : names) e.value(n.name, n.mode);
}

// The attributes of an options struct, one per row of its field table (option_fields.hpp): numbers and
// flags as they are, modes by name (set by name or as the enum); the table itself becomes the class's
// FIELDS, rows (name, kind, lowest, highest, choices, default, doc, open), kind one of int, float, bool,
// choice, for the package's checks and docs; check() runs the table's check.
template <class Options, class Table>
void bind_option_fields(py::class_<Options>& cls, const Table& table) {
  const Options defaults;
  py::list fields;
  for (const auto& f : table) {
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(defaults.*member)>;
          if constexpr (std::is_enum_v<T>) {
            const auto& names = mode_names(static_cast<T*>(nullptr));
            cls.def_property(
                f.name, [member](const Options& o) { return std::string(mode_name(mode_names(static_cast<T*>(nullptr)), o.*member)); },
                [member, what = f.name](Options& o, const py::object& v) {
                  o.*member = py::isinstance<T>(v) ? v.cast<T>()
                                                   : parse_mode(mode_names(static_cast<T*>(nullptr)), what, std::string(py::str(v)));
                },
                f.doc);
            py::tuple choices(names.size());
            for (size_t i = 0; i < names.size(); ++i) choices[i] = names[i].name;
            fields.append(py::make_tuple(f.name, "choice", f.lowest, f.highest, choices,
                                         std::string(mode_name(names, defaults.*member)), f.doc, f.open));
          } else {
            cls.def_readwrite(f.name, member, f.doc);
            const char* kind = std::is_same_v<T, bool> ? "bool" : std::is_integral_v<T> ? "int" : "float";
            fields.append(py::make_tuple(f.name, kind, f.lowest, f.highest, py::tuple(), defaults.*member, f.doc, f.open));
          }
        },
        f.member);
  }
  cls.attr("FIELDS") = py::tuple(fields);
  cls.def("check", [&table](const Options& o) { check_fields(table, o); },
          "Raises ValueError naming the first option out of its range.");
  cls.def("__repr__", [&table, name = std::string(py::str(cls.attr("__name__")))](const Options& o) {
    std::string s = name + "(";
    const py::object self = py::cast(o);
    for (size_t i = 0; i < table.size(); ++i) {
      if (i) s += ", ";
      s.append(table[i].name).append("=").append(py::repr(self.attr(table[i].name)));
    }
    return s + ")";
  });
}

// (F, 3, 2) float32 per-corner UVs (or sample coordinates), with a ValueError naming `what`.
std::vector<std::array<std::array<float, 2>, 3>> corner_uvs(const InArray<float>& a, const std::string& what);

// (F, 3) float32 -> FaceValues, with a ValueError naming `what` on a wrong shape.
FaceValues values_from_array(const InArray<float>& a, const std::string& what);

// Wraps a Python progress(stage, done, total) -> bool callable (None: no reporting). The core calls it
// on the calling thread, so it takes the GIL back for the call.
ProgressCallback python_progress(py::object callback);

void bind_bake(py::module_& m);
void bind_hierarchy(py::module_& m);
void bind_image_io(py::module_& m);
void bind_limits(py::module_& m);
void bind_analysis(py::module_& m);
void bind_surface(py::module_& m);
void bind_synthesis(py::module_& m);

}  // namespace surfsynth::python
