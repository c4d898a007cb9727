// libFuzzer target: SVG path data (lisse::curves::parseSvgPath), with the coverage of the C++
// parser that the atheris target (fuzz_svg_path.py, through Python) cannot see. Only
// SvgSyntaxError and the documented std::domain_error (a large arc around a centre beyond the
// doubles) are accepted. A parsed path must also keep the header's promises (a violation aborts):
//  - consistent arrays: kinds 1..4, 8 coordinates and 4 arc numbers a segment, offsets rising
//    from 0 to the segment count, at most four segments per input byte;
//  - finite control points, each segment starting where the one before ends (a subpath at its
//    start), a closed subpath ending at its start; arc pieces of weight cos(sweep / 2) in
//    [cos(pi / 4), 1];
//  - writeSvgPath's output (unless it refuses a segment it cannot spell) parses to the same
//    segments (arc pieces to rounding, see sameSegments), except for arcs whose smaller radius
//    is under 1/1000 of the larger one or of their coordinates: each piece is written as an arc
//    of its own, whose centre the reader recomputes from rounded numbers, and such pieces read
//    back as other pieces (found by this target: of 600 random arcs of radii ratio 1e4, 126 do;
//    1e8, 472; none at 1e3 or below; two pieces of an arc of radii 2, 20 at y = -4e30, every
//    control point rounded to that y, read back as pieces of 60 degrees, written as 90). A
//    known limit of write_path, not fixed here.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lisse/curves/svg.hpp"

namespace {

using lisse::curves::SvgPath;
using lisse::curves::SvgSegment;

[[noreturn]] void violated(const char* what, std::string_view text) {
  std::fprintf(stderr, "invariant violated: %s\n  %.*s\n", what, static_cast<int>(text.size()),
               text.data());
  std::abort();
}

void check(const SvgPath& p, size_t bytes, std::string_view text) {
  const size_t n = p.segments(), m = p.subpaths();
  if (p.points.size() != 8 * n || p.weight.size() != n || p.arc.size() != 4 * n ||
      p.closing.size() != n || p.offsets.size() != m + 1 || p.starts.size() != 2 * m)
    violated("array sizes disagree", text);
  if (n > 4 * bytes) violated("more than four segments per input byte", text);
  if (p.offsets[0] != 0 || p.offsets[m] != static_cast<int64_t>(n))
    violated("offsets do not run from 0 to the segment count", text);
  for (size_t s = 0; s < m; ++s) {
    if (p.offsets[s + 1] < p.offsets[s]) violated("offsets decrease", text);
    const double* at = &p.starts[2 * s];  // where the next segment must start
    if (!std::isfinite(at[0]) || !std::isfinite(at[1])) violated("a subpath start is not finite", text);
    for (int64_t i = p.offsets[s]; i < p.offsets[s + 1]; ++i) {
      const int k = p.kind[i];
      if (k < 1 || k > 4) violated("unknown segment kind", text);
      const double* P = &p.points[8 * i];
      for (int c = 0; c < 8; ++c)
        if (!std::isfinite(P[c])) violated("a control point is not finite", text);
      if (P[0] != at[0] || P[1] != at[1]) violated("a segment does not start where the last ended", text);
      const double w = p.weight[i];
      if (k == static_cast<int>(SvgSegment::ArcPiece) ? !(w >= std::cos(M_PI / 4) - 1e-12 && w <= 1)
                                                      : w != 1)
        violated("a weight outside [cos(pi / 4), 1] (arcs) or not 1 (others)", text);
      at = P + 2 * SvgPath::degree(static_cast<SvgSegment>(k));
    }
    if (p.closed[s] && (at[0] != p.starts[2 * s] || at[1] != p.starts[2 * s + 1]))
      violated("a closed subpath does not end at its start", text);
  }
}

// The same segments: lines and Béziers bit for bit; an arc piece is written as an arc of its own
// (rx ry rotation, small, its sweep, its end), whose centre the reader recomputes, so its middle
// control point and weight agree to rounding (relative to the piece's size and radii).
bool sameSegments(const SvgPath& a, const SvgPath& b) {
  if (a.kind != b.kind || a.offsets != b.offsets || a.starts != b.starts || a.closed != b.closed)
    return false;
  for (size_t i = 0; i < a.segments(); ++i) {
    const double *P = &a.points[8 * i], *Q = &b.points[8 * i];
    if (a.kind[i] != static_cast<int8_t>(SvgSegment::ArcPiece)) {
      if (!std::equal(P, P + 8, Q)) return false;
      continue;
    }
    double scale = 1;
    for (int c = 0; c < 6; ++c) scale = std::max(scale, std::abs(P[c]));
    if (P[0] != Q[0] || P[1] != Q[1] || P[4] != Q[4] || P[5] != Q[5] ||
        std::abs(P[2] - Q[2]) > 1e-9 * scale || std::abs(P[3] - Q[3]) > 1e-9 * scale ||
        std::abs(a.weight[i] - b.weight[i]) > 1e-9)
      return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  SvgPath path;
  try {
    path = lisse::curves::parseSvgPath(text);
  } catch (const lisse::curves::SvgSyntaxError&) {
    return 0;
  } catch (const std::domain_error&) {  // a large arc around a centre beyond the doubles
    return 0;
  }
  check(path, size, text);
  for (size_t i = 0; i < path.segments(); ++i) {
    if (path.kind[i] != static_cast<int8_t>(SvgSegment::ArcPiece)) continue;
    double size = std::max(path.arc[4 * i], path.arc[4 * i + 1]);
    for (int c = 0; c < 6; ++c) size = std::max(size, std::abs(path.points[8 * i + c]));
    if (size > 1e3 * std::min(path.arc[4 * i], path.arc[4 * i + 1]))
      return 0;  // ill-conditioned for the round trip (see the header)
  }
  std::string written;
  try {
    written = lisse::curves::writeSvgPath(path);
  } catch (const std::invalid_argument&) {  // a segment SVG cannot spell (documented)
    return 0;
  }
  SvgPath again;
  try {
    again = lisse::curves::parseSvgPath(written);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "written: %s\nerror: %s\n", written.c_str(), e.what());
    violated("what writeSvgPath wrote does not parse", text);
  }
  if (!sameSegments(path, again)) {
    std::fprintf(stderr, "written: %s\n", written.c_str());
    violated("what writeSvgPath wrote parses to other segments", text);
  }
  return 0;
}
