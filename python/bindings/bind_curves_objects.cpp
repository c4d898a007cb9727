// lisse._lisse.curves, part 3 (bind_curves.cpp calls bindCurveObjects): the Python objects built
// from flat kernel arrays — the Bézier pieces of to_bezier and the Subpath / Bezier objects of a
// parsed SVG path — so that python/lisse has no loop per piece or segment. The classes are passed
// in (lisse.curves.Bezier, lisse.svg.Subpath); objects are made without their constructors'
// validation (the arrays come from the C++ core), exactly as Bezier._trusted does, and their
// arrays are views of the flat arrays.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "lisse/curves/svg.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;

/// cls.__new__(cls) with control_points and weights set (Bezier._trusted).
nb::object trustedBezier(nb::handle cls, nb::handle points, nb::handle weights) {
  nb::object b = cls.attr("__new__")(cls);
  nb::setattr(b, "control_points", points);
  nb::setattr(b, "weights", weights);
  return b;
}

size_t length(nb::handle array) { return nb::len(array); }

/// bool(value) and float(value) as Python computes them (a raised error stays raised).
bool truthy(nb::handle value) {
  const int t = PyObject_IsTrue(value.ptr());
  if (t < 0) throw nb::python_error();
  return t == 1;
}
double number(nb::handle value) {
  const double v = PyFloat_AsDouble(value.ptr());
  if (v == -1.0 && PyErr_Occurred()) throw nb::python_error();
  return v;
}

}  // namespace

void bindCurveObjects(nb::module_& m) {
  m.def("bezier_list",
        [](nb::handle cls, nb::object points, nb::object weights) {
          const size_t n = length(points);
          const bool rational = !weights.is_none();
          if (rational && length(weights) != n)
            throw std::invalid_argument("weights: expected one row per piece");
          nb::list out;
          for (size_t i = 0; i < n; ++i) {
            nb::int_ k(i);
            out.append(trustedBezier(cls, points[k], rational ? nb::object(weights[k]) : nb::none()));
          }
          return out;
        },
        "cls"_a, "points"_a, "weights"_a.none(),
        "Bezier objects of pieces (P, r, d) with weights (P, r) | None; each holds views of row i.");

  m.def("svg_subpaths",
        [](nb::handle bezier, nb::handle subpath, nb::dict arrays) {
          const auto kind = nb::cast<CArray<int8_t>>(arrays["kind"]);
          const auto weight = nb::cast<CArray<double>>(arrays["weight"]);
          const auto arc = nb::cast<CArray<double>>(arrays["arc"]);
          const auto closing = nb::cast<CArray<uint8_t>>(arrays["closing"]);
          const auto source = nb::cast<CArray<double>>(arrays["source"]);
          const auto offsets = nb::cast<CArray<int64_t>>(arrays["offsets"]);
          const auto closed = nb::cast<CArray<uint8_t>>(arrays["closed"]);
          nb::object points = arrays["points"], starts = arrays["starts"];
          const size_t S = kind.size(), P = closed.size();
          if (offsets.size() != P + 1 || offsets.data()[0] != 0 || offsets.data()[P] != int64_t(S) ||
              weight.size() != S || arc.size() != 4 * S || closing.size() != S || source.size() != 4 * S || length(points) != S ||
              length(starts) != P)
            throw std::invalid_argument("path: inconsistent flat arrays");
          nb::module_ np = nb::module_::import_("numpy");
          nb::object array = np.attr("array");
          nb::list out;
          for (size_t j = 0; j < P; ++j) {
            const int64_t lo = offsets.data()[j], hi = offsets.data()[j + 1];
            if (lo > hi) throw std::invalid_argument("path: bad subpath offsets");
            nb::list segments;
            for (int64_t i = lo; i < hi; ++i) {
              const int8_t k = kind.data()[i];
              if (k < 1 || k > 4) throw std::invalid_argument("path: bad segment kind");
              const auto sk = static_cast<curves::SvgSegment>(k);
              const int n = curves::SvgPath::degree(sk) + 1;
              nb::object P_i = points[nb::make_tuple(i, nb::slice(0, n))];
              if (sk == curves::SvgSegment::ArcPiece) {
                const double* a = arc.data() + 4 * i;
                nb::object w = array(nb::make_tuple(1.0, weight.data()[i], 1.0));
                nb::object seg = trustedBezier(bezier, P_i, w);
                nb::setattr(seg, "svg_arc", nb::make_tuple(a[0], a[1], a[2], a[3] != 0.0));
                // the A command it came from: write_path emits the command whole (its pieces
                // rewritten one by one are other arcs when eccentric)
                const double* o = source.data() + 4 * i;
                if (o[3] != 0)
                  nb::setattr(seg, "svg_source", nb::make_tuple(o[0], o[1], o[2] != 0.0, int64_t(o[3])));
                segments.append(seg);
              } else {
                nb::object seg = trustedBezier(bezier, P_i, nb::none());
                if (closing.data()[i]) nb::setattr(seg, "svg_close", nb::bool_(true));
                segments.append(seg);
              }
            }
            nb::object sp = subpath(starts[nb::int_(j)]);
            nb::setattr(sp, "segments", segments);
            nb::setattr(sp, "closed", nb::bool_(closed.data()[j] != 0));
            out.append(sp);
          }
          return out;
        },
        "bezier"_a, "subpath"_a, "arrays"_a,
        "Subpath objects (of Bezier segments) of a parsed path's flat arrays (svg_parse's dict).");

  // The inverse of svg_subpaths, for a path built or edited as objects: the flat arrays
  // (svg_parse's fields, in its order) of a list of Subpath objects of Bezier segments.
  m.def("svg_pack",
        [](nb::handle subpaths, nb::handle bezier) {
          nb::module_ np = nb::module_::import_("numpy");
          nb::object contiguous = np.attr("ascontiguousarray"), f64 = np.attr("float64");
          auto doubles = [&](nb::handle value) {  // np.ascontiguousarray(value, float), as C++
            return nb::cast<CArray<double>>(contiguous(value, f64));
          };
          auto typeName = [](nb::handle x) { return std::string(nb::type_name(x.type()).c_str()); };
          std::vector<int8_t> kind;
          std::vector<double> points, weight, arc, source, starts;
          std::vector<uint8_t> closing, closed;
          std::vector<int64_t> offsets{0};
          for (nb::handle sp : subpaths) {
            // (AttributeError named no argument; a BSpline segment was written as the cubic of
            // its control points, another curve than the one in the path)
            for (const char* field : {"start", "closed", "segments"})
              if (!nb::hasattr(sp, field))
                throw std::invalid_argument("path: subpath " + std::to_string(closed.size()) +
                                            " is a " + typeName(sp) + ", not a lisse.svg.Subpath");
            const CArray<double> start = doubles(sp.attr("start"));
            if (start.size() != 2)
              throw std::invalid_argument("path: subpath " + std::to_string(closed.size()) +
                                          " does not start at a 2-D point");
            starts.insert(starts.end(), start.data(), start.data() + 2);
            const bool isClosed = truthy(sp.attr("closed"));
            closed.push_back(isClosed);
            for (nb::handle s : sp.attr("segments")) {
              if (kind.size() % 4096 == 0 && PyErr_CheckSignals() != 0) throw nb::python_error();
              if (!PyObject_TypeCheck(s.ptr(), reinterpret_cast<PyTypeObject*>(bezier.ptr())))
                throw std::invalid_argument("path: segment " + std::to_string(kind.size()) +
                                            " is a " + typeName(s) +
                                            ", not a lisse.curves.Bezier (B-splines: to_bezier())");
              const CArray<double> P = doubles(s.attr("control_points"));
              if (P.ndim() != 2 || P.shape(1) != 2)
                throw std::invalid_argument("path: segment " + std::to_string(kind.size()) +
                                            " is not a 2-D curve");
              // a Bezier's degree and is_rational, read off its arrays
              const int64_t degree = static_cast<int64_t>(P.shape(0)) - 1;
              nb::object weights = s.attr("weights");
              double w1 = 1.0, a[4] = {0, 0, 0, 0}, o[4] = {0, 0, 0, 0};
              int8_t k;
              if (!weights.is_none()) {
                nb::object svgArc = nb::getattr(s, "svg_arc", nb::none());
                const CArray<double> w = doubles(weights);
                if (svgArc.is_none() || degree != 2 || w.size() != 3 || w.data()[0] != 1 ||
                    w.data()[2] != 1)
                  throw std::invalid_argument(
                      "write_path: rational segments other than arc pieces cannot be written as SVG");
                for (int c = 0; c < 4; ++c) a[c] = number(svgArc[nb::int_(c)]);
                // (rx, ry, large, piece): the writer checks it still parses to these pieces
                nb::object svgSource = nb::getattr(s, "svg_source", nb::none());
                if (!svgSource.is_none())
                  for (int c = 0; c < 4; ++c) o[c] = number(svgSource[nb::int_(c)]);
                k = 4, w1 = w.data()[1];
              } else if (degree >= 1 && degree <= 3) {
                k = static_cast<int8_t>(degree);
              } else {
                throw std::invalid_argument("write_path: SVG has no degree-" +
                                            std::to_string(degree) + " segments");
              }
              kind.push_back(k);
              weight.push_back(w1);
              arc.insert(arc.end(), a, a + 4);
              source.insert(source.end(), o, o + 4);
              const size_t row = points.size();
              points.resize(row + 8, 0.0);
              std::copy(P.data(), P.data() + P.size(), points.begin() + static_cast<ptrdiff_t>(row));
              closing.push_back(isClosed && truthy(nb::getattr(s, "svg_close", nb::bool_(false))));
            }
            offsets.push_back(static_cast<int64_t>(kind.size()));
          }
          const size_t S = kind.size(), Pn = closed.size();
          return nb::make_tuple(owned(std::move(kind), {S}), owned(std::move(points), {S, 4, 2}),
                                owned(std::move(weight), {S}), owned(std::move(arc), {S, 4}),
                                owned(std::move(closing), {S}), owned(std::move(source), {S, 4}),
                                owned(std::move(offsets), {Pn + 1}),
                                owned(std::move(starts), {Pn, 2}), owned(std::move(closed), {Pn}));
        },
        "subpaths"_a, "bezier"_a,
        "The flat arrays (svg_parse's fields, in its order) of a list of Subpath objects of\n"
        "`bezier` segments (ValueError naming a subpath or segment of another kind).");

  m.def("svg_segments",
        [](nb::handle subpaths) {
          nb::list out;
          for (nb::handle sp : subpaths)
            for (nb::handle s : sp.attr("segments")) out.append(s);
          return out;
        },
        "subpaths"_a, "All segments of a list of Subpath objects, in order.");
}

}  // namespace lisse::py
