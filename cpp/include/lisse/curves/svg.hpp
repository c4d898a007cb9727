#pragma once
/// SVG path data (the `d` attribute, SVG 1.1 section 8.3) <-> Bézier segments, in flat arrays.
///
/// Commands M L H V Q T C S A Z, absolute and relative, implicit repetition, compact numbers
/// ("1.5.5", "1e-3") and compact arc flags. Lines are degree 1, Q/T degree 2, C/S degree 3;
/// elliptical arcs (implementation notes F.6.5) become pieces of at most 90 degrees, each an
/// exact rational quadratic with middle weight cos(sweep / 2).
/// Input is bytes (UTF-8 expected, anything accepted): malformed data throws SvgSyntaxError with
/// the character position (UTF-8 sequences count as one character) and a printable description
/// of what was found. Numbers that overflow a double are refused. The output has at most four
/// segments per input byte.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lisse::curves {

enum class SvgSegment : int8_t { Line = 1, Quadratic = 2, Cubic = 3, ArcPiece = 4 };

struct SvgPath {
  // One entry per segment.
  std::vector<int8_t> kind;       ///< SvgSegment
  std::vector<double> points;     ///< segments by 4 by 2: the degree + 1 control points, then 0
  std::vector<double> weight;     ///< the middle weight of arc pieces, 1 for the others
  std::vector<double> arc;        ///< segments by 4: rx, ry, x-axis rotation (degrees), sweep
  std::vector<uint8_t> closing;   ///< 1 for the line a Z adds back to the subpath start
  /// segments by 4: the A command an arc piece came from, as written (rx, ry before the F.6.6
  /// scale-up, the large-arc flag) and the piece's number in it (1, 2, ...); all 0 for a segment
  /// of no A command. The writer emits a run of pieces 1, 2, ... of one command as that command
  /// with its own numbers (re-deriving an arc from each piece's rounded control points is
  /// ill-conditioned for eccentric arcs), but only when it reproduces the pieces: a piece that
  /// was edited since is written on its own.
  std::vector<double> source;
  // One entry per subpath.
  std::vector<int64_t> offsets = {0};  ///< subpaths + 1: segments of subpath i are [o[i], o[i+1])
  std::vector<double> starts;          ///< subpaths by 2
  std::vector<uint8_t> closed;         ///< subpaths

  size_t segments() const { return kind.size(); }
  size_t subpaths() const { return closed.size(); }
  static int degree(SvgSegment k) { return k == SvgSegment::ArcPiece ? 2 : static_cast<int>(k); }
};

class SvgSyntaxError : public std::invalid_argument {
 public:
  SvgSyntaxError(size_t position, const std::string& what);
  size_t position;  ///< in characters
};

SvgPath parseSvgPath(std::string_view d);

/// Absolute commands M L Q C A Z with shortest round-trip numbers. Every arc command or piece
/// written is checked by parsing it back: a run of pieces with their `source` reads back as the
/// same pieces bit for bit; a piece with no (or stale) source is written as an arc when that
/// reads back within 1e-12 of the path's size, else (an eccentric piece whose centre the reader
/// cannot recover from rounded numbers) as cubics within that distance. Lines, quadratics and
/// cubics are written exactly. Throws std::invalid_argument for a segment SVG cannot express
/// (a number that is not finite, a rational piece that is no elliptic arc, a segment that does
/// not start where the one before ends).
std::string writeSvgPath(const SvgPath& path);

/// One polyline per subpath (starting at its start; closed subpaths end at the start point),
/// each within `tolerance` of the segments; at most maxPoints points in all. Returns the points
/// (M by 2) and polyline offsets (subpaths + 1); `used` receives the tolerance applied.
std::vector<double> flattenSvgPath(const SvgPath& path, double tolerance, size_t maxPoints,
                                   std::vector<int64_t>& offsets, double& used);

}  // namespace lisse::curves
