// SVG path data out of the flat arrays: writing it back, and flattening into polylines.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/curves/geometry.hpp"
#include "lisse/curves/svg.hpp"

namespace lisse::curves {
namespace {

/// An arc whose radii the SVG rules scaled past the doubles (rx 1e300 with ry 1e-300, found by
/// the svg_path fuzz target) has no spelling a reader would take back: refused.
void requireFinite(double x) {
  if (!std::isfinite(x))
    throw std::invalid_argument("write_path: a segment holds a number that is not finite (" +
                                std::string(std::isnan(x) ? "nan" : "inf") +
                                "); SVG path data cannot spell it");
}

/// Integers as integers (up to 1e15), everything else as the shortest round-trip form.
void number(std::string& out, double x) {
  char buf[64];
  requireFinite(x);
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

/// " A rx ry rotation large sweep x y".
void arcCommand(std::string& out, double rx, double ry, double phi, bool large, bool sweep,
                const double* end) {
  out += " A";
  number(out, rx);
  out += ' ';
  number(out, ry);
  out += ' ';
  number(out, phi);
  out += large ? " 1" : " 0";
  out += sweep ? " 1 " : " 0 ";
  pair(out, end);
}

/// The largest side of the bounding box of the control points and starts: the scale of the
/// write's tolerance.
double extent(const SvgPath& path) {
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  auto add = [&](const double* p) {
    for (int c = 0; c < 2; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
  };
  for (size_t i = 0; i < path.segments(); ++i)
    for (int j = 0; j <= SvgPath::degree(static_cast<SvgSegment>(path.kind[i])); ++j) add(&path.points[8 * i + 2 * j]);
  for (size_t sp = 0; sp < path.subpaths(); ++sp) add(&path.starts[2 * sp]);
  const double e = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  return std::isfinite(e) ? e : 0.0;  // (no points; an inf extent leaves the exact test)
}

/// Whether the arc pieces [first, first + count) of `path` are what parsing `written` (an arc
/// command from the first piece's start) gives: control points within `tol`, weights within
/// 1e-12 (a control point within tol and a weight within 1e-12 move a piece of at most 90
/// degrees by about that much).
bool readsBack(const std::string& written, const SvgPath& path, size_t first, size_t count, double tol) {
  SvgPath again;
  try {
    again = parseSvgPath(written);
  } catch (const std::exception&) {  // (a scale-up past the doubles: not this arc)
    return false;
  }
  if (again.segments() != count) return false;
  for (size_t j = 0; j < count; ++j) {
    const size_t i = first + j;
    if (again.kind[j] != static_cast<int8_t>(SvgSegment::ArcPiece) ||
        !(std::abs(again.weight[j] - path.weight[i]) <= 1e-12))
      return false;
    for (int c = 0; c < 6; ++c)
      if (!(std::abs(again.points[8 * j + c] - path.points[8 * i + c]) <= tol)) return false;
  }
  return true;
}

/// The pieces [first, last) that are pieces 1, 2, ... of one A command (by their source and
/// arc numbers): last = first when `first` does not start one.
size_t commandRun(const SvgPath& path, size_t first, size_t end) {
  const double* s0 = &path.source[4 * first];
  const double* a0 = &path.arc[4 * first];
  size_t last = first;
  while (last < end && path.kind[last] == static_cast<int8_t>(SvgSegment::ArcPiece)) {
    const double* s = &path.source[4 * last];
    const double* a = &path.arc[4 * last];
    if (s[3] != double(last - first + 1) || s[0] != s0[0] || s[1] != s0[1] || s[2] != s0[2] ||
        a[2] != a0[2] || a[3] != a0[3])
      break;
    ++last;
  }
  return last;
}

/// A conic piece (P0, P1, P2; middle weight w in (0, 1)) as cubics within tol: halved
/// (exactly: the halves of a rational quadratic are rational quadratics of weight
/// sqrt((1 + w) / 2)) until each half's cubic, with handles 4w / (3 (1 + w)) of its control
/// polygon's legs (exact at the ends and the middle), is within tol. A piece is the affine image
/// of a circular arc of angle 2 acos(w) on the unit circle; the cubic of a unit arc of angle a is
/// within 2 sin^6(a/4) / (27 cos^2(a/4)) of it, and the affine map stretches that by at most
/// |P2 - P0| / (2 sin(a/2)) + |P1 - (P0 + P2)/2| cos(a/2) / sin^2(a/2).
void conicAsCubics(std::string& out, const double* P, double w, double tol, size_t index) {
  const double a = 2 * std::acos(w), sh = std::sin(a / 2), ch = std::cos(a / 2);
  const double chord = std::hypot(P[4] - P[0], P[5] - P[1]);
  const double bulge = std::hypot(P[2] - (P[0] + P[4]) / 2, P[3] - (P[1] + P[5]) / 2);
  const double stretch = chord / (2 * sh) + bulge * ch / (sh * sh);
  int depth = 0;
  for (double angle = a;; angle /= 2, ++depth) {
    const double s4 = std::sin(angle / 4), c4 = std::cos(angle / 4);
    if (2 * std::pow(s4, 6) / (27 * c4 * c4) * stretch <= tol / 2) break;
    // (a piece of at most 180 degrees within 1e-12 of its own size needs 64 cubics, depth 6:
    // past 1024 the bound is beyond what doubles resolve of the piece, and output is bounded)
    if (depth == 10)
      throw std::invalid_argument("write_path: arc piece " + std::to_string(index) +
                                  " cannot be written within 1e-12 of the path's size");
  }
  // Depth-first halving with an explicit stack (bounded: 2^depth leaves).
  struct Conic { double p[6]; double w; int level; };
  std::vector<Conic> stack{{{P[0], P[1], P[2], P[3], P[4], P[5]}, w, 0}};
  while (!stack.empty()) {
    const Conic c = stack.back();
    stack.pop_back();
    if (c.level == depth) {
      const double k = 4 * c.w / (3 * (1 + c.w));
      const double c1[2] = {c.p[0] + k * (c.p[2] - c.p[0]), c.p[1] + k * (c.p[3] - c.p[1])};
      const double c2[2] = {c.p[4] + k * (c.p[2] - c.p[4]), c.p[5] + k * (c.p[3] - c.p[5])};
      out += " C";
      pair(out, c1);
      out += ' ';
      pair(out, c2);
      out += ' ';
      pair(out, c.p + 4);
      continue;
    }
    const double w2 = std::sqrt((1 + c.w) / 2), d = 2 * (1 + c.w);
    const double m[2] = {(c.p[0] + 2 * c.w * c.p[2] + c.p[4]) / d, (c.p[1] + 2 * c.w * c.p[3] + c.p[5]) / d};
    const double l[2] = {(c.p[0] + c.w * c.p[2]) / (1 + c.w), (c.p[1] + c.w * c.p[3]) / (1 + c.w)};
    const double r[2] = {(c.w * c.p[2] + c.p[4]) / (1 + c.w), (c.w * c.p[3] + c.p[5]) / (1 + c.w)};
    stack.push_back({{m[0], m[1], r[0], r[1], c.p[4], c.p[5]}, w2, c.level + 1});  // right, popped second
    stack.push_back({{c.p[0], c.p[1], l[0], l[1], m[0], m[1]}, w2, c.level + 1});
  }
}

}  // namespace

std::string writeSvgPath(const SvgPath& path) {
  if (path.source.size() != 4 * path.segments())
    throw std::invalid_argument("write_path: the source array has " + std::to_string(path.source.size()) +
                                " numbers for " + std::to_string(path.segments()) + " segments (4 each)");
  const double tol = 1e-12 * extent(path);
  std::string out, probe;
  out.reserve(path.segments() * 24);
  for (size_t sp = 0; sp < path.subpaths(); ++sp) {
    if (sp) out += ' ';
    out += 'M';
    pair(out, &path.starts[2 * sp]);
    const double* pen = &path.starts[2 * sp];  // where the next segment must start
    const size_t end = static_cast<size_t>(path.offsets[sp + 1]);
    for (size_t i = static_cast<size_t>(path.offsets[sp]); i < end;) {
      const double* P = &path.points[8 * i];
      const auto k = static_cast<SvgSegment>(path.kind[i]);
      // Path data has no gaps: a segment moved off its predecessor's end would be drawn from
      // that end instead.
      if (!(std::abs(P[0] - pen[0]) <= tol && std::abs(P[1] - pen[1]) <= tol))
        throw std::invalid_argument("write_path: segment " + std::to_string(i) +
                                    " does not start where the one before it ends (SVG path "
                                    "data cannot spell a gap)");
      const int degree = SvgPath::degree(k);
      if (path.closed[sp] && path.closing[i]) {
        pen = P + 2 * degree;
        ++i;
        continue;
      }
      if (k == SvgSegment::ArcPiece) {
        const double* a = &path.arc[4 * i];
        // (every arc number, also those of the form not taken: a path holding inf is refused
        // whichever form its piece is written in)
        for (int c = 0; c < 4; ++c) requireFinite(a[c]), requireFinite(path.source[4 * i + c]);
        // A whole A command with its own numbers, when the pieces are still what it parses to.
        const size_t last = path.source[4 * i + 3] == 1 ? commandRun(path, i, end) : i;
        if (last > i) {
          const double* s = &path.source[4 * i];
          const double* e = &path.points[8 * (last - 1) + 4];
          probe.clear();
          probe += 'M';
          pair(probe, P);
          const size_t from = probe.size();
          arcCommand(probe, s[0], s[1], a[2], s[2] != 0, a[3] != 0, e);
          if (readsBack(probe, path, i, last - i, tol)) {
            out.append(probe, from, std::string::npos);
            pen = e;
            i = last;
            continue;
          }
        }
        // The piece alone, as an arc of its (scaled) radii when that reads back as it.
        probe.clear();
        probe += 'M';
        pair(probe, P);
        const size_t from = probe.size();
        arcCommand(probe, a[0], a[1], a[2], false, a[3] != 0, P + 4);
        if (readsBack(probe, path, i, 1, tol)) {
          out.append(probe, from, std::string::npos);
        } else if (path.weight[i] == 1) {  // a conic of weight 1 is the quadratic
          out += " Q";
          pair(out, P + 2);
          out += ' ';
          pair(out, P + 4);
        } else if (path.weight[i] > 0 && path.weight[i] < 1) {
          conicAsCubics(out, P, path.weight[i], tol, i);
        } else {
          throw std::invalid_argument("write_path: arc piece " + std::to_string(i) + " has weight " +
                                      std::to_string(path.weight[i]) + ", not an elliptic arc (0 < w <= 1)");
        }
        pen = P + 4;
        ++i;
        continue;
      }
      out += ' ';
      switch (k) {
        case SvgSegment::Line: out += 'L'; break;
        case SvgSegment::Quadratic: out += 'Q'; pair(out, P + 2); out += ' '; break;
        case SvgSegment::Cubic: out += 'C'; pair(out, P + 2); out += ' '; pair(out, P + 4); out += ' '; break;
        default: throw std::invalid_argument("write_path: unknown segment kind " + std::to_string(path.kind[i]));
      }
      pen = P + 2 * degree;
      pair(out, pen);
      ++i;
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
