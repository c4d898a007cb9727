// _lisse.implicit: compiled expressions (tapes) and their evaluators, region trees, curve and
// region enumeration, marching cubes. The Python module lisse.implicit wraps these.
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <stdexcept>

#include "arrays.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/eval.hpp"
#include "lisse/implicit/region_tree.hpp"
#include "lisse/implicit/tape.hpp"
#include "lisse/implicit/tools.hpp"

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

// An exact sum as (positive, negative) little-endian byte strings; the value is
// (int(positive) - int(negative)) * 2^ExactSum::kLowExponent.
nb::tuple exactSum(const ExactSum& s) {
  auto bytes = [](const std::vector<uint64_t>& limbs) {
    std::string b(limbs.size() * 8, '\0');
    for (size_t i = 0; i < limbs.size(); ++i)
      for (int k = 0; k < 8; ++k) b[8 * i + k] = static_cast<char>((limbs[i] >> (8 * k)) & 0xff);
    return nb::bytes(b.data(), b.size());
  };
  return nb::make_tuple(bytes(s.positive()), bytes(s.negative()));
}

void bindRegionTree(nb::module_& m) {
  nb::class_<RegionTree>(m, "RegionTree",
                         "A quadtree / octree / bintree as a DF-expression "
                         "(lisse/implicit/region_tree.hpp).")
      .def("__init__",
           [](RegionTree* t, const std::string& df, bool bintree, int dims,
              const CArray<double>& box) {
             if (box.size() != static_cast<size_t>(2 * dims))
               throw std::invalid_argument("box: expected " + std::to_string(2 * dims) +
                                           " numbers");
             new (t) RegionTree(df, bintree ? TreeKind::Bintree : TreeKind::Quadtree, dims,
                                box.data());
           },
           "df"_a, nb::kw_only(), "bintree"_a, "dims"_a, "box"_a)
      .def_static(
          "from_image",
          [](const CArray<uint8_t>& image, bool bintree, const CArray<double>& box) {
            const int dims = static_cast<int>(image.ndim());
            if (dims < 1 || dims > 3) throw std::invalid_argument("image: expected 1-3 axes");
            for (int a = 1; a < dims; ++a)
              if (image.shape(a) != image.shape(0))
                throw std::invalid_argument("image: expected 2^k cells on every axis");
            if (box.size() != static_cast<size_t>(2 * dims))
              throw std::invalid_argument("box: expected " + std::to_string(2 * dims) + " numbers");
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release r;
            return RegionTree::fromImage(image.data(), dims, static_cast<int64_t>(image.shape(0)),
                                         bintree ? TreeKind::Bintree : TreeKind::Quadtree,
                                         box.data());
          },
          "image"_a.noconvert(), nb::kw_only(), "bintree"_a, "box"_a)
      .def_prop_ro("df", &RegionTree::df)
      .def_prop_ro("dims", &RegionTree::dims)
      .def_prop_ro("arity", &RegionTree::arity)
      .def_prop_ro("depth", &RegionTree::depth)
      .def_prop_ro("leaf_count", &RegionTree::leafCount)
      .def("leaves",
           [](const RegionTree& t) {
             const size_t L = static_cast<size_t>(t.leafCount()), d = static_cast<size_t>(t.dims());
             std::string sym(L, ' ');
             std::vector<double> lo(L * d), hi(L * d);
             std::vector<int32_t> level(L);
             t.leaves(sym.data(), lo.data(), hi.data(), level.data());
             return nb::make_tuple(sym, owned(std::move(lo), {L, d}), owned(std::move(hi), {L, d}),
                                   owned(std::move(level), {L}));
           },
           "(symbols str #L, lo (L, d), hi (L, d), level (L,)) in preorder")
      .def("leaf",
           [](const RegionTree& t, int64_t i) {
             const size_t d = static_cast<size_t>(t.dims());
             char sym;
             std::vector<double> lo(d), hi(d);
             int32_t level;
             t.leaf(i, &sym, lo.data(), hi.data(), &level);
             return nb::make_tuple(std::string(1, sym), owned(std::move(lo), {d}),
                                   owned(std::move(hi), {d}), level);
           },
           "index"_a, "(symbol, lo (d,), hi (d,), level)")
      .def("locate",
           [](const RegionTree& t, const CArray<double>& p) {
             if (p.size() != static_cast<size_t>(t.dims()))
               throw std::invalid_argument("point: expected " + std::to_string(t.dims()) +
                                           " coordinates");
             return t.locate(p.data());
           },
           "point"_a.noconvert(), "leaf index or -1")
      .def("classify",
           [](const RegionTree& t, const CArray<double>& p) {
             const size_t d = static_cast<size_t>(t.dims());
             if (p.ndim() != 2 || p.shape(1) != d)
               throw std::invalid_argument("points: expected shape (N, " + std::to_string(d) + ")");
             const size_t n = p.shape(0);
             std::vector<int8_t> out(n);
             {
               InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
               nb::gil_scoped_release r;
               t.classify(p.data(), n, out.data());
             }
             return owned(std::move(out), {n});
           },
           "points"_a.noconvert(), "(N, d) -> (N,) int8: -1 in B, +1 in W, 0 elsewhere")
      .def("neighbours", &RegionTree::neighbours, "leaf"_a, nb::kw_only(), "axis"_a, "side"_a)
      .def("to_image",
           [](const RegionTree& t, int level) {
             std::vector<uint8_t> img = t.toImage(level);
             const int p = t.kind() == TreeKind::Quadtree ? level : level / t.dims();
             const size_t n = size_t(1) << p;
             if (t.dims() == 1) return owned(std::move(img), {n});
             if (t.dims() == 2) return owned(std::move(img), {n, n});
             return owned(std::move(img), {n, n, n});
           },
           "level"_a)
      .def("black_count",
           [](const RegionTree& t) {
             const unsigned __int128 c = t.blackCount();
             return nb::make_tuple(static_cast<uint64_t>(c >> 64), static_cast<uint64_t>(c),
                                   t.countExponent());
           },
           "(high 64 bits, low 64 bits, exponent): measure(B) = count / 2^exponent * measure(box)")
      .def("measure", &RegionTree::measure)
      .def("centroid",
           [](const RegionTree& t) {
             std::vector<double> c(static_cast<size_t>(t.dims()));
             t.centroid(c.data());
             const size_t d = c.size();
             return owned(std::move(c), {d});
           })
      .def("union", &RegionTree::unite, "other"_a)
      .def("intersection", &RegionTree::intersect, "other"_a);
}

}  // namespace

void bindImplicit(nb::module_& root) {
  nb::module_ m = root.def_submodule("implicit", "Implicit functions (lisse/implicit/)");
  bindRegionTree(m);
  nb::class_<Tape>(m, "Tape", "A compiled expression (straight-line program). Made by compile.")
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
               InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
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
               InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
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
               InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
               nb::gil_scoped_release r;
               evalIntervals(t, lo.data(), hi.data(), n, a.data(), b.data(), f.data(), nullptr,
                             rounded);
             }
             return nb::make_tuple(owned(std::move(a), {n}), owned(std::move(b), {n}),
                                   owned(std::move(f), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), nb::kw_only(), "rounded"_a = true,
           "box corners (N, d) each -> (lo (N,), hi (N,), flags (N,) uint8; 1 = undefined "
           "somewhere, 2 = nowhere defined (NaN throughout, always with 1))")
      .def("affine",
           [](const Tape& t, const CArray<double>& lo, const CArray<double>& hi, bool rounded) {
             size_t n = rowsOf(lo, t, "lo");
             if (rowsOf(hi, t, "hi") != n) throw std::invalid_argument("hi: shape differs from lo");
             std::vector<double> a(n), b(n);
             {
               InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
               nb::gil_scoped_release r;
               evalAffine(t, lo.data(), hi.data(), n, a.data(), b.data(), rounded);
             }
             return nb::make_tuple(owned(std::move(a), {n}), owned(std::move(b), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), nb::kw_only(), "rounded"_a = true)
      .def("enclose",
           [](const Tape& t, const CArray<double>& lo, const CArray<double>& hi,
              const std::string& oracle, bool rounded) {
             size_t n = rowsOf(lo, t, "lo");
             if (rowsOf(hi, t, "hi") != n) throw std::invalid_argument("hi: shape differs from lo");
             const Oracle o = oracleFromName(oracle);
             std::vector<double> a(n), b(n);
             {
               InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
               nb::gil_scoped_release r;
               enclose(t, lo.data(), hi.data(), n, o, a.data(), b.data(), nullptr, rounded);
             }
             return nb::make_tuple(owned(std::move(a), {n}), owned(std::move(b), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), nb::kw_only(), "oracle"_a, "rounded"_a = true,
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
               InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
               nb::gil_scoped_release r;
               evalIntervalDerivatives(t, lo.data(), hi.data(), n, order, v.data(), g.data(),
                                       h.empty() ? nullptr : h.data(), f.data(), nullptr,
                                       rounded);
             }
             return nb::make_tuple(owned(std::move(v), {n, 2}), owned(std::move(g), {n, d, 2}),
                                   owned(std::move(h), {order == 2 ? n : 0, d, d, 2}),
                                   owned(std::move(f), {n}));
           },
           "lo"_a.noconvert(), "hi"_a.noconvert(), nb::kw_only(), "order"_a, "rounded"_a = true,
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

  m.def(
      "point_in_polygon",
      [](const CArray<double>& polygon, const CArray<double>& points) {
        if (polygon.ndim() != 2 || polygon.shape(1) != 2 || polygon.shape(0) < 3)
          throw std::invalid_argument("polygon: expected (n >= 3, 2)");
        if (points.ndim() != 2 || points.shape(1) != 2)
          throw std::invalid_argument("points: expected (m, 2)");
        const size_t m = points.shape(0);
        std::vector<uint8_t> in(m);
        {
          InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
          nb::gil_scoped_release r;
          pointInPolygon(polygon.data(), polygon.shape(0), points.data(), m, in.data());
        }
        return owned(std::move(in), {m});
      },
      "polygon"_a.noconvert(), "points"_a.noconvert());
  m.def(
      "sampled_ranges",
      [](const Tape& t, const CArray<double>& c, const CArray<double>& h, int samples) {
        if (c.size() != static_cast<size_t>(t.dims()))
          throw std::invalid_argument("point: expected " + std::to_string(t.dims()) + " numbers");
        std::vector<double> out(h.size());
        {
          InterruptScope interruptible;
          nb::gil_scoped_release r;
          sampledRanges(t, c.data(), h.data(), h.size(), samples, out.data());
        }
        const size_t S = out.size();
        return owned(std::move(out), {S});
      },
      "tape"_a, nb::kw_only(), "centre"_a.noconvert(), "half_widths"_a.noconvert(),
      "samples"_a);

  m.def("compile", &compile, "expression"_a, nb::kw_only(), "variables"_a,
        "Parses an infix expression into a tape (ValueError with the column on bad input).");

  m.def(
      "curve",
      [](const Tape& t, const CArray<double>& box, const std::string& method, int depth,
         int coarse, const std::string& locate, double tolerance, bool region,
         const std::string& oracle, nb::handle callback) {
        if (box.size() != 4) throw std::invalid_argument("box: expected (x0, x1, y0, y1)");
        CurveOptions o;
        static const char* names[] = {"uniform", "semi-adaptive", "pruned", "interval",
                                      "affine", "hybrid", "optimistic", "four-eight"};
        int k = -1;
        for (int i = 0; i < 8; ++i)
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
          InterruptScope interruptible;
          ProgressBinding progress(callback);
          {
            nb::gil_scoped_release rel;
            r = enumerateCurve(t, box.data(), o);
            progress.finish();
          }
        }
        nb::dict d;
        size_t V = r.vertices.size() / 2, K = r.cellClass.size(), A = r.ambiguous.size() / 4;
        size_t C = r.closed.size(), CV = r.chainVertices.size();
        d["vertices"] = owned(std::move(r.vertices), {V, 2});
        d["chain_offsets"] = owned(std::move(r.chainOffsets), {C + 1});
        d["chain_vertices"] = owned(std::move(r.chainVertices), {CV});
        d["closed"] = owned(std::move(r.closed), {C});
        if (o.method == CurveMethod::FourEight && !region) d["df"] = nb::none();
        else d["df"] = r.df;
        const size_t T = r.triangles.size() / 6;
        if (o.method == CurveMethod::FourEight && !region)
          d["triangles"] = owned(std::move(r.triangles), {T, 3, 2});
        if (region) {
          d["inside_area"] = exactSum(r.insideArea);
          d["boundary_area"] = exactSum(r.boundaryArea);
          d["area_exponent"] = ExactSum::kLowExponent;
        }
        d["cells"] = owned(std::move(r.cells), {K, 4});
        d["cell_class"] = owned(std::move(r.cellClass), {K});
        d["cell_level"] = owned(std::move(r.cellLevel), {K});
        d["ambiguous"] = owned(std::move(r.ambiguous), {A, 4});
        d["stats"] = statsDict(r.stats);
        return d;
      },
      "tape"_a, nb::kw_only(), "box"_a, "method"_a, "depth"_a, "coarse"_a, "locate"_a,
      "tolerance"_a, "region"_a, "oracle"_a = "interval", "progress"_a = nb::none());

  m.def(
      "surface",
      [](const Tape& t, const CArray<double>& box, const CArray<int32_t>& res, bool interval,
         const std::string& oracle, bool shorten, nb::handle callback) {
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
          InterruptScope interruptible;
          ProgressBinding progress(callback);
          {
            nb::gil_scoped_release rel;
            r = marchingCubes(t, box.data(), rr, o);
            progress.finish();
          }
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
          InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
          nb::gil_scoped_release rel;
          mesh = surfaceMesh(std::move(r));
        }
        return nb::make_tuple(std::move(mesh), d);
      },
      "tape"_a, nb::kw_only(), "box"_a, "resolution"_a, "interval"_a, "oracle"_a = "interval",
      "shorten"_a = true, "progress"_a = nb::none());
}

}  // namespace lisse::py
