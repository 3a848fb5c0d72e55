// Baking the synthesized surface into an image on a UV map.
#include <optional>

#include "bindings.hpp"
#include "surfsynth/bake/bake.hpp"

namespace surfsynth::python {

std::vector<std::array<std::array<float, 2>, 3>> corner_uvs(const InArray<float>& a, const std::string& what) {
  if (a.ndim() != 3 || a.shape(1) != 3 || a.shape(2) != 2)
    throw InputError(what + " must be an (F, 3, 2) array of corner coordinates");
  std::vector<std::array<std::array<float, 2>, 3>> out(a.shape(0));
  if (!out.empty()) std::memcpy(out.data(), a.data(), out.size() * sizeof(out[0]));
  return out;
}

namespace {

// An optional (F, 3, K) float32 array of per-corner values (None: absent).
template <size_t K>
std::optional<std::vector<std::array<std::array<float, K>, 3>>> corner_values(const py::object& value,
                                                                                const std::string& what) {
  if (value.is_none()) return std::nullopt;
  const auto a = py::cast<InArray<float>>(value);
  if (a.ndim() != 3 || a.shape(1) != 3 || a.shape(2) != py::ssize_t(K))
    throw InputError(what + " must be an (F, 3, " + std::to_string(K) + ") array of per-corner values");
  std::vector<std::array<std::array<float, K>, 3>> out(a.shape(0));
  if (!out.empty()) std::memcpy(out.data(), a.data(), out.size() * sizeof(out[0]));
  return out;
}

py::tuple bake_result(const BakeResult& r) {
  py::array_t<float> image({py::ssize_t(r.size), py::ssize_t(r.size), py::ssize_t(r.channels)});
  std::memcpy(image.mutable_data(), r.image.data(), r.image.size() * sizeof(float));
  py::array_t<bool> filled({py::ssize_t(r.size), py::ssize_t(r.size)});
  for (size_t i = 0; i < r.filled.size(); ++i) filled.mutable_data()[i] = r.filled[i] != 0;
  py::dict stats;
  stats["texels_inside"] = r.texels_inside;
  stats["texels_margin"] = r.texels_margin;
  stats["texels_blended"] = r.texels_blended;
  stats["seconds_raster"] = r.seconds_raster;
  stats["seconds_closest"] = r.seconds_closest;
  stats["seconds_dilate"] = r.seconds_dilate;
  stats["tangents_given"] = r.tangents_given;
  return py::make_tuple(image, filled, stats);
}

// Runs bake(options, progress) without the GIL and returns (image, filled, stats).
template <class Bake>
py::tuple run_bake(int size, int margin, int threads, py::object progress_callback, BakeOptions options, Bake&& bake) {
  options.size = size;
  options.margin = margin;
  options.threads = threads;
  Progress progress(python_progress(progress_callback));
  BakeResult r;
  {
    py::gil_scoped_release release;
    r = bake(options, progress);
  }
  return bake_result(r);
}

}  // namespace

void bind_bake(py::module_& m) {
  m.def("bake",
        [](const InArray<double>& sv, const InArray<int32_t>& sf, const InArray<float>& sc, const InArray<double>& tv,
           const InArray<int32_t>& tf, const InArray<float>& tuv, int size, int margin, int threads,
           py::object progress_callback) {
          const auto source_positions = rows_from<Vec3>(sv, 3, "source_vertices");
          const auto source_faces = rows_from<Triangle>(sf, 3, "source_faces");
          const FaceValues source_colours = values_from_array(sc, "source_colors");
          const auto target_positions = rows_from<Vec3>(tv, 3, "target_vertices");
          const auto target_faces = rows_from<Triangle>(tf, 3, "target_faces");
          const auto uvs = corner_uvs(tuv, "target_uvs");
          return run_bake(size, margin, threads, progress_callback, BakeOptions{},
                          [&](const BakeOptions& options, Progress& progress) {
                            return bake(source_positions, source_faces, source_colours, target_positions,
                                        target_faces, uvs, options, progress);
                          });
        },
        py::arg("source_vertices"), py::arg("source_faces"), py::arg("source_colors"), py::arg("target_vertices"),
        py::arg("target_faces"), py::arg("target_uvs"), py::arg("size"), py::arg("margin"), py::arg("threads"),
        py::arg("progress"));

  m.def("bake_sample",
        [](const InArray<double>& sv, const InArray<int32_t>& sf, const InArray<float>& coords_in,
           const InArray<float>& sample, const InArray<double>& tv, const InArray<int32_t>& tf,
           const InArray<float>& tuv, int size, int margin, double seam_band, const std::string& filter,
           const std::string& map, int threads, py::object progress_callback, int normal_channel,
           const py::object& target_tangents, const py::object& target_normals) {
          const auto source_positions = rows_from<Vec3>(sv, 3, "source_vertices");
          const auto source_faces = rows_from<Triangle>(sf, 3, "source_faces");
          const CornerCoordinates coords = corner_uvs(coords_in, "source_coords");
          const auto target_positions = rows_from<Vec3>(tv, 3, "target_vertices");
          const auto target_faces = rows_from<Triangle>(tf, 3, "target_faces");
          const auto uvs = corner_uvs(tuv, "target_uvs");
          const auto tangents = corner_values<4>(target_tangents, "target_tangents");
          const auto normals = corner_values<3>(target_normals, "target_normals");
          if (sample.ndim() != 3) throw InputError("sample must be an H x W x C array");
          ChannelImage image{int32_t(sample.shape(1)), int32_t(sample.shape(0)), int32_t(sample.shape(2)), sample.data()};
          BakeOptions sampled;
          sampled.seam_band = seam_band;
          sampled.filter = parse_bake_filter(filter);
          if (map != "affine" && map != "similarity")
            throw InputError("map must be 'affine' or 'similarity', got '" + map + "'");
          sampled.map = map == "affine" ? BakeOptions::Map::Affine : BakeOptions::Map::Similarity;
          sampled.normal_channel = normal_channel;
          const BakeTarget target{&target_positions, &target_faces, &uvs, tangents ? &*tangents : nullptr,
                                  normals ? &*normals : nullptr};
          return run_bake(size, margin, threads, progress_callback, sampled,
                          [&](const BakeOptions& options, Progress& progress) {
                            return bake_sample(source_positions, source_faces, coords, image, target, options,
                                               progress);
                          });
        },
        py::arg("source_vertices"), py::arg("source_faces"), py::arg("source_coords"), py::arg("sample"),
        py::arg("target_vertices"), py::arg("target_faces"), py::arg("target_uvs"), py::arg("size"),
        py::arg("margin"), py::arg("seam_band"), py::arg("filter"), py::arg("map"), py::arg("threads"), py::arg("progress"),
        py::arg("normal_channel") = -1, py::arg("target_tangents") = py::none(), py::arg("target_normals") = py::none());
}

}  // namespace surfsynth::python
