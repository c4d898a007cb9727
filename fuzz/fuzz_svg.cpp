// libFuzzer target: SVG path data (lisse::curves::parseSvgPath), with the coverage of the C++
// parser that the atheris target (fuzz_svg_path.py, through Python) cannot see. Only
// SvgSyntaxError and the documented std::domain_error (a large arc around a centre beyond the
// doubles) are accepted. A parsed path must also keep the header's promises (a violation aborts):
//  - consistent arrays: kinds 1..4, 8 coordinates and 4 arc numbers a segment, offsets rising
//    from 0 to the segment count, at most four segments per input byte;
//  - finite control points, each segment starting where the one before ends (a subpath at its
//    start), a closed subpath ending at its start; arc pieces of weight cos(sweep / 2) in
//    [cos(pi / 4), 1];
//  - each arc piece with the source of its A command (piece number 1, 2, ...), no other;
//  - writeSvgPath's output (unless it refuses a segment it cannot spell) parses to the same
//    segments bit for bit, arc pieces and their source included: the writer emits each A
//    command whole with its own numbers. (Before it did, each piece was written as an arc of its
//    own, whose centre the reader recomputed from rounded numbers: of 600 random arcs of radii
//    ratio 1e4, 126 read back as other pieces; 1e8, 472; this target skipped such arcs.)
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
      p.closing.size() != n || p.source.size() != 4 * n || p.offsets.size() != m + 1 || p.starts.size() != 2 * m)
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
      // an arc piece names its A command (piece 1, 2, ... of it); no other segment does
      const double* o = &p.source[4 * i];
      if (k == static_cast<int>(SvgSegment::ArcPiece)
              ? !(o[3] >= 1 && o[3] == std::floor(o[3]) && (o[2] == 0 || o[2] == 1))
              : (o[0] != 0 || o[1] != 0 || o[2] != 0 || o[3] != 0))
        violated("an arc piece without its command's source, or a source on another segment", text);
      at = P + 2 * SvgPath::degree(static_cast<SvgSegment>(k));
    }
    if (p.closed[s] && (at[0] != p.starts[2 * s] || at[1] != p.starts[2 * s + 1]))
      violated("a closed subpath does not end at its start", text);
  }
}

// The same segments, bit for bit.
bool sameSegments(const SvgPath& a, const SvgPath& b) {
  return a.kind == b.kind && a.points == b.points && a.weight == b.weight && a.arc == b.arc &&
         a.closing == b.closing && a.source == b.source && a.offsets == b.offsets &&
         a.starts == b.starts && a.closed == b.closed;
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
