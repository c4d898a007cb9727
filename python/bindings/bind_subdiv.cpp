// _lisse.subdiv: lisse.subdivide's two backends, the plan (topology once, any vertex data), our
// face-varying refinement, and OpenSubdiv's stencil table as a reference. Option words are
// resolved in lisse/subdivision.py.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include "arrays.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "subdiv_options.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/plan.hpp"
#include "lisse/subdiv/subdivide.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;
using subdiv::Options;

}  // namespace

void bindSubdiv(nb::module_& root) {
  nb::module_ m = root.def_submodule("subdiv", "Uniform subdivision (lisse/subdiv/)");
  m.def(
      "subdivide",
      [](const Mesh& cage, const std::string& scheme, int levels, const std::string& boundary,
         const std::string& creaseMethod, const std::string& triangleRule,
         const std::string& backend, int64_t maxBytes, nb::handle callback) {
        const Options o = subdivOptions(scheme, boundary, creaseMethod, triangleRule);
        InterruptScope interruptible;
        ProgressBinding progress(callback);
        nb::gil_scoped_release release;
        Mesh out = backend == "opensubdiv" ? subdiv::subdivideOpenSubdiv(cage, o, levels)
                                           : subdiv::subdivide(cage, o, levels, maxBytes);
        progress.finish();
        return out;
      },
      "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "boundary"_a, "crease_method"_a,
      "triangle_rule"_a, "backend"_a, "max_bytes"_a = 0, "progress"_a = nb::none());
  m.def(
      "estimate_bytes",
      [](const Mesh& cage, const std::string& scheme, int levels, const std::string& footprint) {
        Options o;
        o.scheme = subdiv::parseScheme(scheme);
        using F = subdiv::Footprint;
        const F f = footprint == "output"  ? F::Output
                    : footprint == "levels" ? F::AllLevels
                    : footprint == "parent" ? F::OutputAndParent
                    : footprint == "opensubdiv"
                        ? F::OpenSubdiv
                        : throw std::invalid_argument(
                              "footprint: expected 'output', 'parent', 'levels' or "
                              "'opensubdiv', got '" + footprint + "'");
        return subdiv::estimateBytes(cage, o, levels, f);
      },
      "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "footprint"_a = "parent",
      "Bytes at the peak: 'output' (subdivide), 'parent' (the last parent level beside the\n"
      "output), 'levels' (a Plan, every level kept), 'opensubdiv' (Far's levels and the output).");
  m.def(
      "opensubdiv_stencils",
      [](const Mesh& cage, const std::string& scheme, int levels, const std::string& boundary,
         const std::string& creaseMethod, const std::string& triangleRule) {
        const Options o = subdivOptions(scheme, boundary, creaseMethod, triangleRule);
        subdiv::SparseMatrix s;
        {
          nb::gil_scoped_release release;
          s = subdiv::openSubdivStencils(cage, o, levels);
        }
        return csr(std::move(s));
      },
      "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "boundary"_a, "crease_method"_a,
      "triangle_rule"_a);
  m.def(
      "refine_face_varying",
      [](const Mesh& cage, CArray<double> values, CArray<int32_t> indices,
         const std::string& scheme, int level, const std::string& boundary,
         const std::string& creaseMethod, const std::string& triangleRule, int mode) {
        return refineFaceVaryingArrays(
            [](auto&&... a) { return subdiv::refineFaceVarying(a...); }, cage, values, indices,
            subdivOptions(scheme, boundary, creaseMethod, triangleRule), level, mode);
      },
      "mesh"_a, nb::kw_only(), "values"_a.noconvert(), "indices"_a.noconvert(), "scheme"_a,
      "level"_a, "boundary"_a, "crease_method"_a, "triangle_rule"_a, "mode"_a,
      "Our face-varying refinement: (values (T', d), indices one per refined corner).");

  nb::class_<subdiv::Plan>(m, "Plan")
      .def("__init__",
           [](subdiv::Plan* self, const Mesh& cage, const std::string& scheme, int levels,
              const std::string& boundary, const std::string& creaseMethod,
              const std::string& triangleRule, int64_t maxBytes, nb::handle callback) {
             const Options o = subdivOptions(scheme, boundary, creaseMethod, triangleRule);
             InterruptScope interruptible;
             ProgressBinding progress(callback);
             nb::gil_scoped_release release;
             new (self) subdiv::Plan(cage, o, levels, maxBytes);
             progress.finish();
           },
           "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "boundary"_a, "crease_method"_a,
           "triangle_rule"_a, "max_bytes"_a = 0, "progress"_a = nb::none())
      // The plan's own mesh, not a copy (that doubled a plan's peak); the Python object keeps
      // the plan alive.
      .def_prop_ro("mesh", [](const subdiv::Plan& p) -> const Mesh& { return p.mesh(); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("n_base_vertices", &subdiv::Plan::numBaseVertices)
      .def_prop_ro("n_vertices", &subdiv::Plan::numVertices)
      .def("refine",
           [](const subdiv::Plan& p, CArray<double> values,
              std::optional<nb::ndarray<double, nb::c_contig, nb::device::cpu>> out,
              nb::handle callback) -> nb::object {
             const int64_t width = values.ndim() == 2 ? static_cast<int64_t>(values.shape(1)) : 1;
             const size_t rows = static_cast<size_t>(p.numVertices());
             if (out) {  // the caller's buffer, e.g. reused frame after frame: nothing allocated
               if (out->size() != rows * static_cast<size_t>(width))
                 throw std::invalid_argument("out: expected " + std::to_string(rows) + " x " +
                                             std::to_string(width) + " float64 values");
               {
                 InterruptScope interruptible;
                 ProgressBinding progress(callback);
                 nb::gil_scoped_release release;
                 p.refine(values.data(), width, out->data());
                 progress.finish();
               }
               return nb::none();
             }
             // Uninitialised: refine writes every entry.
             double* buffer = new double[rows * static_cast<size_t>(width)];
             nb::capsule owner(buffer, [](void* q) noexcept { delete[] static_cast<double*>(q); });
             {
               InterruptScope interruptible;
               ProgressBinding progress(callback);
               nb::gil_scoped_release release;
               p.refine(values.data(), width, buffer);
               progress.finish();
             }
             size_t shape[2] = {rows, static_cast<size_t>(width)};
             return nb::cast(nb::ndarray<nb::numpy, double>(buffer, 2, shape, owner),
                             nb::rv_policy::take_ownership);
           },
           "values"_a.noconvert(), nb::kw_only(), "out"_a = nb::none(),
           "progress"_a = nb::none())
      .def("matrix", [](const subdiv::Plan& p, nb::handle callback) {
        subdiv::SparseMatrix s;
        {
          InterruptScope interruptible;
          ProgressBinding progress(callback);
          nb::gil_scoped_release release;
          s = p.matrix();
          progress.finish();
        }
        return csr(std::move(s));
      }, nb::kw_only(), "progress"_a = nb::none())
      .def("level_matrix", [](const subdiv::Plan& p, int level) {
        subdiv::SparseMatrix s;
        {
          nb::gil_scoped_release release;
          s = p.levelMatrix(level);
        }
        return csr(std::move(s));
      }, "level"_a);
}

}  // namespace lisse::py
