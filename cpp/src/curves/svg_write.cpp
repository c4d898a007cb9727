// SVG path data out of the flat arrays: writing it back, and flattening into polylines.
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lisse/curves/geometry.hpp"
#include "lisse/curves/svg.hpp"

namespace lisse::curves {
namespace {

/// Integers as integers (up to 1e15), everything else as the shortest round-trip form.
void number(std::string& out, double x) {
  char buf[64];
  // An arc whose radii the SVG rules scaled past the doubles (rx 1e300 with ry 1e-300, found by
  // the svg_path fuzz target) has no spelling a reader would take back: refuse it.
  if (!std::isfinite(x))
    throw std::invalid_argument("write_path: a segment holds a number that is not finite (" +
                                std::string(std::isnan(x) ? "nan" : "inf") +
                                "); SVG path data cannot spell it");
  if (x == 0.0) {
    out += '0';
    return;
  }
  if (x == std::trunc(x) && std::abs(x) <= 1e15) {
    const auto r = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(x));
    out.append(buf, r.ptr);
    return;
  }
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

void pair(std::string& out, const double* p) {
  number(out, p[0]);
  out += ' ';
  number(out, p[1]);
}

}  // namespace

std::string writeSvgPath(const SvgPath& path) {
  std::string out;
  out.reserve(path.segments() * 24);
  for (size_t sp = 0; sp < path.subpaths(); ++sp) {
    if (sp) out += ' ';
    out += 'M';
    pair(out, &path.starts[2 * sp]);
    for (int64_t i = path.offsets[sp]; i < path.offsets[sp + 1]; ++i) {
      if (path.closed[sp] && path.closing[i]) continue;
      const double* P = &path.points[8 * i];
      const auto k = static_cast<SvgSegment>(path.kind[i]);
      const double* end = P + 2 * SvgPath::degree(k);
      out += ' ';
      switch (k) {
        case SvgSegment::Line: out += 'L'; break;
        case SvgSegment::Quadratic: out += 'Q'; pair(out, P + 2); out += ' '; break;
        case SvgSegment::Cubic: out += 'C'; pair(out, P + 2); out += ' '; pair(out, P + 4); out += ' '; break;
        case SvgSegment::ArcPiece: {
          const double* a = &path.arc[4 * i];
          out += 'A';
          number(out, a[0]);
          out += ' ';
          number(out, a[1]);
          out += ' ';
          number(out, a[2]);
          out += a[3] != 0 ? " 0 1 " : " 0 0 ";
          break;
        }
        default: throw std::invalid_argument("write_path: unknown segment kind " + std::to_string(path.kind[i]));
      }
      pair(out, end);
    }
    if (path.closed[sp]) out += " Z";
  }
  return out;
}

std::vector<double> flattenSvgPath(const SvgPath& path, double tolerance, size_t maxPoints,
                                   std::vector<int64_t>& offsets, double& used) {
  Polyline line;
  offsets.assign(1, 0);
  for (size_t sp = 0; sp < path.subpaths(); ++sp) {
    if (line.points.size() / 2 >= maxPoints)
      throw std::length_error("flatten: more than max_points = " + std::to_string(maxPoints) +
                              " points are needed; raise the tolerance or max_points");
    line.points.insert(line.points.end(), {path.starts[2 * sp], path.starts[2 * sp + 1]});
    for (int64_t i = path.offsets[sp]; i < path.offsets[sp + 1]; ++i) {
      const auto k = static_cast<SvgSegment>(path.kind[i]);
      const int n1 = SvgPath::degree(k) + 1;
      const double w[3] = {1.0, path.weight[i], 1.0};
      const Curve c = Curve::bezier(&path.points[8 * i], n1, 2,
                                    k == SvgSegment::ArcPiece ? w : nullptr);
      flattenBezier(c, tolerance, 40, maxPoints, true, line);
    }
    offsets.push_back(static_cast<int64_t>(line.points.size() / 2));
  }
  used = std::max(line.tolerance, tolerance);
  return std::move(line.points);
}

}  // namespace lisse::curves
