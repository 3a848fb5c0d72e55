// Synthesis on a hierarchy from an analysis pyramid, with progress and cancellation.
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "bindings.hpp"
#include "surfsynth/image/image_grid.hpp"
#include "surfsynth/base/limits.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"
#include "surfsynth/synthesis/sampler.hpp"
#include "surfsynth/synthesis/search.hpp"
#include "surfsynth/synthesis/search_comparison.hpp"
#include "surfsynth/synthesis/synthesize.hpp"
#include "surfsynth/bake/texel_axes.hpp"

namespace surfsynth::python {

ProgressCallback python_progress(py::object callback) {
  if (callback.is_none()) return {};
  return [callback](const ProgressStage& stage, int64_t done, int64_t total) {
    py::gil_scoped_acquire acquire;
    // (name, level, levels, done, total): surfsynth.progress.native_progress makes a Stage of them
    const py::object level = stage.level < 0 ? py::object(py::none()) : py::object(py::int_(stage.level));
    const py::object levels = stage.level < 0 ? py::object(py::none()) : py::object(py::int_(stage.levels));
    py::object keep_going = callback(stage.name, level, levels, done, total);
    return keep_going.is_none() || keep_going.cast<bool>();
  };
}

namespace {

// SynthesisOptions with one attribute per row of kSynthesisFields (bind_option_fields).
void bind_synthesis_options(py::module_& m) {
  py::class_<SynthesisOptions> cls(m, "SynthesisOptions",
                                   "The options of a synthesis (synthesis_options.hpp): one attribute per field of "
                                   "SynthesisOptions.FIELDS, set by name; check() raises for a value out of range.");
  cls.def(py::init<>());
  bind_option_fields(cls, kSynthesisFields);
  cls.def_readwrite("penalty_bases", &SynthesisOptions::penalty_bases, "per level, overriding penalty_base");
  cls.def_readwrite("penalty_levels", &SynthesisOptions::penalty_levels, "levels the penalty applies to (empty: all)");
  cls.def_readwrite("debug_identity", &SynthesisOptions::debug_identity, "tests only: the lattice synthesises itself");
}

// LevelStats read-only, every field of kLevelStatsFields.
void bind_level_stats(py::module_& m) {
  py::class_<LevelStats> cls(m, "LevelStats", "What sampling one level did (synthesize.hpp), read-only.");
  for (const LevelStatsField& f : kLevelStatsFields)
    std::visit([&](auto member) { cls.def_readonly(f.name, member, f.doc); }, f.member);
  cls.def("as_dict", [](const LevelStats& s) {
    py::dict d;
    for (const LevelStatsField& f : kLevelStatsFields)
      std::visit([&](auto member) { d[f.name] = s.*member; }, f.member);
    return d;
  });
}

}  // namespace

void bind_synthesis(py::module_& m) {
  bind_modes(m, "SamplingMode", kSamplingModes, "How a face picks among the candidates (synthesis_options.hpp).");
  bind_modes(m, "SearchMode", kSearchModes, "How a face finds its match in the sample.");
  bind_modes(m, "Continuation", kContinuations, "How the coherent search continues a neighbour's copy.");
  bind_synthesis_options(m);
  bind_level_stats(m);
  m.def("lattice_hierarchy", [](int32_t size, int levels) {
    if (size < 1 || levels < 1 || levels > limits::kMaxLevels)
      throw InputError("lattice_hierarchy needs size >= 1 and levels 1.." + std::to_string(limits::kMaxLevels));
    return std::make_shared<Hierarchy>(build_lattice_hierarchy(size, levels));
  }, py::arg("size"), py::arg("levels"), "The flat triangular-grid hierarchy over a size x size square.");

  m.def("best_match_distances",
        [](std::shared_ptr<Hierarchy> surface, int k, const InArray<float>& values_in,
           std::shared_ptr<AnalysisPyramid> analysis, const InArray<int32_t>& faces_in) {
          const Hierarchy& lattice = analysis->hierarchy();
          if (k < 0 || k >= surface->level_count() || k >= lattice.level_count())
            throw InputError("level " + std::to_string(k) + " out of range");
          const Level& level = surface->levels[k];
          const FaceValues values = values_from_array(values_in, "values");
          if (values.size() != level.faces.size()) throw InputError("values must have one row per face of level k");
          const std::vector<int32_t> faces(faces_in.data(), faces_in.data() + faces_in.size());
          std::vector<float> d2(faces.size());
          std::vector<int32_t> entries(faces.size());
          int32_t candidate_count = 0;
          {
            py::gil_scoped_release release;
            const CandidateSet candidates = gather_candidates(
                k, lattice.levels[k], {&analysis->grids[0].gaussian[k], &analysis->grids[1].gaussian[k]},
                {nullptr, nullptr});
            candidate_count = candidates.count();
            const Neighbourhoods n = build_neighbourhoods(level, candidates.size, faces);  // row t: faces[t]
            const std::vector<double> ones(candidates.count(), 1.0);
            // The exact fast search gives the exhaustive scan's best (docs/design.md "Exact fast
            // search"), so the report's figure is the same at a fraction of the cost; for a few
            // thousand queries an index of unrotated candidates costs least.
            const SearchIndex index = build_search_index(candidates, {}, 1);
            // Queries in batches (leaf bounds shared); those the index does not serve (wildcards) get the
            // exhaustive scan.
            constexpr size_t kBatch = 30;
            tbb::parallel_for(tbb::blocked_range<size_t>(0, faces.size(), kBatch), [&](const tbb::blocked_range<size_t>& r) {
              SearchStats stats;
              std::vector<Query> queries(kBatch);
              std::vector<const Query*> pointers(kBatch);
              std::vector<RankedList> lists(kBatch);
              for (size_t from = r.begin(); from < r.end(); from += kBatch) {
                const int count = int(std::min(r.end() - from, kBatch));
                for (int b = 0; b < count; ++b) {
                  gather_query(n, int32_t(from + b), values, candidates.stride, queries[b]);
                  pointers[b] = &queries[b];
                  int valid = 0;
                  for (float w : queries[b].weight[0]) valid += w > 0;
                  entries[from + b] = valid;
                }
                fast_top_candidates_batch(candidates, index, pointers.data(), count, ones, 1, lists.data(), stats);
                for (int b = 0; b < count; ++b)
                  d2[from + b] = static_cast<float>(
                      lists[b].size > 0 ? lists[b].entries[0].choice.score
                                        : fast_best_candidate(candidates, index, queries[b], ones, stats).score);
              }
            });
          }
          return py::make_tuple(vector_to_array(d2), vector_to_array(entries), candidate_count);
        },
        py::arg("surface"), py::arg("k"), py::arg("values"), py::arg("analysis"), py::arg("faces"),
        "Greedy (unpenalised) best squared neighbourhood distance of the given faces, the number of "
        "values compared (wildcards excluded), and the number of candidates searched (both grids).");

  m.def("synthesize",
        [](std::shared_ptr<Hierarchy> surface, std::shared_ptr<AnalysisPyramid> analysis, SynthesisOptions options,
           py::object progress_callback, py::object texel_axes) {
          if (!texel_axes.is_none())
            options.base_texel_axes = rows_from<Vec3>(texel_axes.cast<InArray<double>>(), 3, "texel_axes");
          Progress progress(python_progress(progress_callback));
          SynthesisResult result;
          {
            py::gil_scoped_release release;
            PyramidOperators ops(surface, false);  // kernels built per level, then dropped
            result = synthesize(ops, *analysis, options, progress);
          }
          py::dict out;
          out["face_colors"] = rows_to_array<float>(result.values, 3);
          out["source"] = vector_to_array(result.source);
          out["rotation"] = vector_to_array(result.rotation);
          py::array_t<float> corners({py::ssize_t(result.source_corners.size()), py::ssize_t(3), py::ssize_t(2)});
          if (!result.source_corners.empty())
            std::memcpy(corners.mutable_data(), result.source_corners.data(),
                        result.source_corners.size() * sizeof(result.source_corners[0]));
          out["source_coords"] = corners;
          out["coherence"] = result.coherence;
          out["levels"] = result.levels;
          out["seconds_expand"] = result.seconds_expand;
          out["seconds_sampling"] = result.seconds_sampling;
          return out;
        },
        py::arg("surface"), py::arg("analysis"), py::arg("options"), py::arg("progress") = py::none(),
        py::arg("texel_axes") = py::none(),
        "Synthesis on a hierarchy with SynthesisOptions; texel_axes: per base face, the bake target's u "
        "direction (texel_axes()). Returns a dict: face_colors, source, rotation, source_coords, coherence, "
        "levels (LevelStats), seconds_expand, seconds_sampling.");

  m.def("texel_axes",
        [](std::shared_ptr<Hierarchy> surface, const InArray<double>& tv, const InArray<int32_t>& tf,
           const InArray<float>& tuv) {
          const auto positions = rows_from<Vec3>(tv, 3, "target_vertices");
          const auto faces = rows_from<Triangle>(tf, 3, "target_faces");
          const auto uvs = corner_uvs(tuv, "target_uvs");
          std::vector<Vec3> axes;
          {
            py::gil_scoped_release release;
            axes = texel_axes(surface->levels.front(), positions, faces, uvs);
          }
          return rows_to_array<double>(axes, 3);
        },
        py::arg("surface"), py::arg("target_vertices"), py::arg("target_faces"), py::arg("target_uvs"),
        "Per base face of the surface, the unit u direction of the UV target face closest to its centroid "
        "(zero where that face has no UV area): the texel axes that synthesize(texel_axes=...) aligns copies with.");

  m.def("compare_searches",
        [](std::shared_ptr<Hierarchy> surface, std::shared_ptr<AnalysisPyramid> analysis, const SynthesisOptions& options,
           int64_t queries) {
          if (queries < 1) throw InputError("queries must be at least 1, got " + std::to_string(queries));
          Progress progress(python_progress(py::none()));
          SearchComparison c;
          {
            py::gil_scoped_release release;
            PyramidOperators ops(surface, false);
            c = compare_searches(ops, *analysis, options, queries, progress);
          }
          py::dict out;
          out["queries"] = c.queries;
          out["identical"] = c.identical;
          out["wildcard_queries"] = c.wildcard_queries;
          out["seconds_exhaustive"] = c.seconds_exhaustive;
          out["seconds_fast"] = c.seconds_fast;
          return out;
        },
        py::arg("surface"), py::arg("analysis"), py::arg("options"), py::arg("queries"),
        "Benchmark: a fast-search synthesis up to the finest level, where the exhaustive scan and the fast "
        "search answer the first `queries` visits on the same states (the exhaustive pick is kept).");
}

}  // namespace surfsynth::python
