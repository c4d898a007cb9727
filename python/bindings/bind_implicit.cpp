// lisse._lisse implicit layer: compiled expressions (tapes) and their evaluators, curve and
// region enumeration, marching cubes. The Python package lisse.implicit wraps these.
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <stdexcept>

#include "arrays.hpp"
#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/eval.hpp"
#include "lisse/implicit/tape.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;
using namespace lisse::implicit;

size_t rowsOf(const CArray<double>& a, const Tape& t, const char* name) {
  const size_t d = static_cast<size_t>(t.dims());
  if (!(a.ndim() == 2 && a.shape(1) == d) && !(a.ndim() == 1 && d == 1))
    throw std::invalid_argument(std::string(name) + ": expected shape (N, " + std::to_string(d) +
                                ")");
  return a.shape(0);
}

nb::dict statsDict(const CurveStats& s) {
  nb::dict d;
  d["point_evaluations"] = s.pointEvals;
  d["interval_evaluations"] = s.intervalEvals;
  d["affine_evaluations"] = s.affineEvals;
  d["oracle_evaluations"] = s.oracleEvals;
  d["boundary_cells"] = s.boundaryCells;
  d["undecided_cells"] = s.undecidedCells;
  d["leaves"] = s.leaves;
  d["nodes"] = s.nodes;
  d["root_tape_length"] = s.rootTape;
  d["mean_leaf_tape_length"] = s.leaves ? double(s.leafTapeSum) / double(s.leaves) : 0.0;
  return d;
}

}  // namespace

void bindImplicit(nb::module_& m) {
  nb::class_<Tape>(m, "ImplicitTape",
                   "A compiled expression (straight-line program). Made by implicit_compile.")
      .def_prop_ro("dims", &Tape::dims)
      .def_prop_ro("variables", &Tape::variables)
      .def_prop_ro("source", &Tape::source)
      .def_prop_ro("size", &Tape::size, "number of clauses")
      .def_prop_ro("num_choices", &Tape::numChoices, "min/max clauses")
      .def("__str__", &Tape::toString)
      .def("evaluate",
           [](const Tape& t, const CArray<double>& p) {
             size_t n = rowsOf(p, t, "points");
             std::vector<double> out(n);
             {
               nb::gil_scoped_release r;
               evalPoints(t, p.data(), n, out.data());
             }
             return owned(std::move(out), {n});
           },
           "points"_a.noconvert(), "(N, d) float64 -> (N,)")
      .def("gradient",
           [](const Tape& t, const CArray<double>& p) {
             size_t n = rowsOf(p, t, "points");
             size_t d = static_cast<size_t>(t.dims());
             std::vector<double> v(n), g(n * d);
             {
               nb::gil_scoped_release r;
               evalGradients(t, p.data(), n, v.data(), g.data());
             }
             return nb::make_tuple(owned(std::move(v), {n}), owned(std::move(g), {n, d}));
           },
           "points"_a.noconvert(), "(N, d) -> ((N,) values, (N, d) gradients)")
      .def("interval",
           [](const Tape& t, const CArray<double>& lo, const CArray<double>& hi, bool rounded) {
             size_t n = rowsOf(lo, t, "lo");
             if (rowsOf(hi, t, "hi") != n) throw std::invalid_argument("hi: shape differs from lo");
             std::vector<double> a(n), b(n);
             std::vector<uint8_t> f(n);
             {
               nb::gil_scoped_release r;
               evalIntervals(t, lo.data(), hi.data(), n, a.data(), b.data(), f.data(), nullptr,
                             rounded);
             }
             return nb::make_tuple(owned(std::move(a), {n}), owned(std::move(b), {n}),
                                   owned(std::move(f), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), "rounded"_a = true,
           "box corners (N, d) each -> (lo (N,), hi (N,), flags (N,) uint8; 1 = undefined "
           "somewhere)")
      .def("affine",
           [](const Tape& t, const CArray<double>& lo, const CArray<double>& hi, bool rounded) {
             size_t n = rowsOf(lo, t, "lo");
             if (rowsOf(hi, t, "hi") != n) throw std::invalid_argument("hi: shape differs from lo");
             std::vector<double> a(n), b(n);
             {
               nb::gil_scoped_release r;
               evalAffine(t, lo.data(), hi.data(), n, a.data(), b.data(), rounded);
             }
             return nb::make_tuple(owned(std::move(a), {n}), owned(std::move(b), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), "rounded"_a = true)
      .def("enclose",
           [](const Tape& t, const CArray<double>& lo, const CArray<double>& hi,
              const std::string& oracle, bool rounded) {
             size_t n = rowsOf(lo, t, "lo");
             if (rowsOf(hi, t, "hi") != n) throw std::invalid_argument("hi: shape differs from lo");
             const Oracle o = oracleFromName(oracle);
             std::vector<double> a(n), b(n);
             {
               nb::gil_scoped_release r;
               enclose(t, lo.data(), hi.data(), n, o, a.data(), b.data(), nullptr, rounded);
             }
             return nb::make_tuple(owned(std::move(a), {n}), owned(std::move(b), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), "oracle"_a, "rounded"_a = true,
           "box corners (N, d) each -> (lo (N,), hi (N,)) by the named oracle")
      .def("derivatives",
           [](const Tape& t, const CArray<double>& lo, const CArray<double>& hi, int order,
              bool rounded) {
             size_t n = rowsOf(lo, t, "lo");
             if (rowsOf(hi, t, "hi") != n) throw std::invalid_argument("hi: shape differs from lo");
             const size_t d = static_cast<size_t>(t.dims());
             std::vector<double> v(2 * n), g(2 * n * d), h(order == 2 ? 2 * n * d * d : 0);
             std::vector<uint8_t> f(n);
             {
               nb::gil_scoped_release r;
               evalIntervalDerivatives(t, lo.data(), hi.data(), n, order, v.data(), g.data(),
                                       h.empty() ? nullptr : h.data(), f.data(), nullptr,
                                       rounded);
             }
             return nb::make_tuple(owned(std::move(v), {n, 2}), owned(std::move(g), {n, d, 2}),
                                   owned(std::move(h), {order == 2 ? n : 0, d, d, 2}),
                                   owned(std::move(f), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), "order"_a, "rounded"_a = true,
           "box corners -> (value (N, 2), gradient (N, d, 2), Hessian (N, d, d, 2) or empty, "
           "flags (N,)) interval enclosures")
      .def("shorten",
           [](const Tape& t, const CArray<double>& lo, const CArray<double>& hi) -> TapePtr {
             if (rowsOf(lo, t, "lo") != 1 || rowsOf(hi, t, "hi") != 1)
               throw std::invalid_argument("lo, hi: expected one box (1, d)");
             double a, b;
             std::vector<uint8_t> ch(t.size(), 0);
             evalIntervals(t, lo.data(), hi.data(), 1, &a, &b, nullptr, ch.data());
             TapePtr s = t.shorten(ch.data());
             if (!s) s = std::make_shared<Tape>(t);
             return s;
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(),
           "The tape specialised to a box: min/max branches the interval decides are removed.");

  m.def("implicit_compile", &compile, "expression"_a, "variables"_a,
        "Parses an infix expression into a tape (ValueError with the column on bad input).");

  m.def(
      "implicit_curve",
      [](const Tape& t, const CArray<double>& box, const std::string& method, int depth,
         int coarse, const std::string& locate, double tolerance, bool region,
         const std::string& oracle) {
        if (box.size() != 4) throw std::invalid_argument("box: expected (x0, x1, y0, y1)");
        CurveOptions o;
        static const char* names[] = {"uniform", "semi-adaptive", "pruned", "interval",
                                      "affine", "hybrid", "optimistic"};
        int k = -1;
        for (int i = 0; i < 7; ++i)
          if (method == names[i]) k = i;
        if (k < 0) throw std::invalid_argument("method: unknown '" + method + "'");
        o.method = static_cast<CurveMethod>(k);
        o.depth = depth;
        o.coarse = coarse;
        o.locate = locate == "midpoint" ? Locate::Midpoint
                   : locate == "bisection" ? Locate::Bisection
                                           : Locate::Linear;
        o.tolerance = tolerance;
        o.region = region;
        o.oracle = oracleFromName(oracle);
        CurveResult r;
        {
          nb::gil_scoped_release rel;
          r = enumerateCurve(t, box.data(), o);
        }
        nb::dict d;
        size_t V = r.vertices.size() / 2, K = r.cellClass.size(), A = r.ambiguous.size() / 4;
        size_t C = r.closed.size(), CV = r.chainVertices.size();
        d["vertices"] = owned(std::move(r.vertices), {V, 2});
        d["chain_offsets"] = owned(std::move(r.chainOffsets), {C + 1});
        d["chain_vertices"] = owned(std::move(r.chainVertices), {CV});
        d["closed"] = owned(std::move(r.closed), {C});
        d["df"] = r.df;
        d["cells"] = owned(std::move(r.cells), {K, 4});
        d["cell_class"] = owned(std::move(r.cellClass), {K});
        d["cell_level"] = owned(std::move(r.cellLevel), {K});
        d["ambiguous"] = owned(std::move(r.ambiguous), {A, 4});
        d["stats"] = statsDict(r.stats);
        return d;
      },
      "tape"_a, "box"_a, "method"_a, "depth"_a, "coarse"_a, "locate"_a, "tolerance"_a,
      "region"_a, "oracle"_a = "interval");

  m.def(
      "implicit_surface",
      [](const Tape& t, const CArray<double>& box, const CArray<int32_t>& res, bool interval,
         const std::string& oracle, bool shorten) {
        if (box.size() != 6) throw std::invalid_argument("box: expected (x0, x1, y0, y1, z0, z1)");
        if (res.size() != 3) throw std::invalid_argument("resolution: expected 3 values");
        int rr[3] = {res.data()[0], res.data()[1], res.data()[2]};
        SurfaceOptions o;
        o.interval = interval;
        o.oracle = oracleFromName(oracle);
        o.shorten = shorten;
        SurfaceResult r;
        Mesh mesh;
        {
          nb::gil_scoped_release rel;
          r = marchingCubes(t, box.data(), rr, o);
        }
        nb::dict d;
        d["point_evaluations"] = r.pointEvals;
        d["interval_evaluations"] = r.intervalEvals;
        d["cells_meshed"] = r.cellsMeshed;
        d["root_tape_length"] = r.rootTape;
        // per octree level: boxes tested and mean clauses per box; the leaf blocks' corners
        nb::list boxes, clauses;
        for (size_t l = 0; l < r.levelBoxes.size(); ++l) {
          boxes.append(r.levelBoxes[l]);
          clauses.append(r.levelBoxes[l] ? double(r.levelClauses[l]) / double(r.levelBoxes[l])
                                         : 0.0);
        }
        d["level_boxes"] = boxes;
        d["level_clauses_per_box"] = clauses;
        d["leaf_points"] = r.leafPoints;
        d["leaf_clauses_per_point"] =
            r.leafPoints ? double(r.leafPointClauses) / double(r.leafPoints) : 0.0;
        {
          nb::gil_scoped_release rel;
          mesh = surfaceMesh(std::move(r));
        }
        return nb::make_tuple(std::move(mesh), d);
      },
      "tape"_a, "box"_a, "resolution"_a, "interval"_a, "oracle"_a = "interval",
      "shorten"_a = true);
}

}  // namespace lisse::py
