// SVG path data parser: a byte scanner with positions, and endpoint arcs as rational quadratics.
#include <charconv>
#include <cmath>
#include <sstream>
#include <cstdio>
#include <optional>

#include <glm/glm.hpp>

#include "lisse/curves/svg.hpp"

namespace lisse::curves {
namespace {

constexpr std::string_view kCommands = "MmLlHhVvQqTtCcSsAaZz";

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f'; }
bool isDigit(char c) { return c >= '0' && c <= '9'; }

class Scanner {
 public:
  explicit Scanner(std::string_view d) : d_(d) {}
  size_t i = 0;

  void skip() {
    while (i < d_.size() && (isSpace(d_[i]) || d_[i] == ',')) ++i;
  }
  bool done() {
    skip();
    return i >= d_.size();
  }
  char at() const { return d_[i]; }
  bool peekNumber() {
    skip();
    return i < d_.size() && (d_[i] == '+' || d_[i] == '-' || d_[i] == '.' || isDigit(d_[i]));
  }
  [[noreturn]] void fail(size_t pos, const std::string& what) const {
    throw SvgSyntaxError(characterIndex(pos), what);
  }
  /// The character at byte pos, quoted and printable ("the end" past the data).
  std::string found(size_t pos) const {
    if (pos >= d_.size()) return "the end";
    const unsigned char c = d_[pos];
    if (c >= 0x20 && c < 0x7f) return c == '\'' ? "\"'\"" : "'" + std::string(1, char(c)) + "'";
    char buf[16];
    std::snprintf(buf, sizeof buf, "U+%04X", codePoint(pos));
    return buf;
  }
  double number(char cmd) {
    skip();
    const size_t b = i;
    size_t k = i;
    if (k < d_.size() && (d_[k] == '+' || d_[k] == '-')) ++k;
    const size_t digits0 = k;
    while (k < d_.size() && isDigit(d_[k])) ++k;
    bool any = k > digits0;
    if (k < d_.size() && d_[k] == '.') {
      const size_t f0 = ++k;
      while (k < d_.size() && isDigit(d_[k])) ++k;
      any = any || k > f0;
    }
    if (!any) fail(b, std::string("expected a number for '") + cmd + "', found " + found(b));
    if (k < d_.size() && (d_[k] == 'e' || d_[k] == 'E')) {
      size_t e = k + 1;
      if (e < d_.size() && (d_[e] == '+' || d_[e] == '-')) ++e;
      const size_t e0 = e;
      while (e < d_.size() && isDigit(d_[e])) ++e;
      if (e > e0) k = e;  // an exponent only with digits ("1e" is 1 then the command e)
    }
    const size_t from = d_[b] == '+' ? b + 1 : b;
    double v = 0.0;
    const auto r = std::from_chars(d_.data() + from, d_.data() + k, v);
    if (r.ec != std::errc() || !std::isfinite(v))
      fail(b, "the number " + std::string(d_.substr(b, k - b)) + " is out of the range of a double");
    i = k;
    return v;
  }
  bool flag(char cmd) {
    skip();
    if (i < d_.size() && (d_[i] == '0' || d_[i] == '1')) return d_[i++] == '1';
    fail(i, std::string("expected an arc flag 0 or 1 for '") + cmd + "', found " + found(i));
  }

 private:
  std::string_view d_;
  size_t characterIndex(size_t pos) const {
    size_t n = 0;
    for (size_t k = 0; k < pos && k < d_.size(); ++k) n += (static_cast<unsigned char>(d_[k]) & 0xC0) != 0x80;
    return n;
  }
  unsigned codePoint(size_t pos) const {
    const unsigned char c = d_[pos];
    int extra = c >= 0xF0 ? 3 : c >= 0xE0 ? 2 : c >= 0xC0 ? 1 : 0;
    unsigned cp = extra == 3 ? c & 0x07 : extra == 2 ? c & 0x0F : extra == 1 ? c & 0x1F : c;
    for (int k = 1; k <= extra; ++k) {
      if (pos + k >= d_.size() || (static_cast<unsigned char>(d_[pos + k]) & 0xC0) != 0x80) return c;
      cp = (cp << 6) | (static_cast<unsigned char>(d_[pos + k]) & 0x3F);
    }
    return cp;
  }
};

struct Builder {
  SvgPath path;
  void segment(SvgSegment k, std::initializer_list<glm::dvec2> pts, double w = 1.0,
               glm::dvec4 arc = glm::dvec4(0.0), bool closing = false,
               glm::dvec4 source = glm::dvec4(0.0)) {
    path.kind.push_back(static_cast<int8_t>(k));
    size_t n = 0;
    for (glm::dvec2 p : pts) path.points.insert(path.points.end(), {p.x, p.y}), ++n;
    for (; n < 4; ++n) path.points.insert(path.points.end(), {0.0, 0.0});
    path.weight.push_back(w);
    path.arc.insert(path.arc.end(), {arc.x, arc.y, arc.z, arc.w});
    path.closing.push_back(closing);
    path.source.insert(path.source.end(), {source.x, source.y, source.z, source.w});
  }
  void openSubpath(glm::dvec2 start) {
    path.starts.insert(path.starts.end(), {start.x, start.y});
    path.closed.push_back(0);
  }
  void endSubpath(bool closed) {
    path.closed.back() = closed;
    path.offsets.push_back(static_cast<int64_t>(path.kind.size()));
  }
};

/// An arc SVG allows but doubles cannot draw: refused (std::domain_error; ValueError in Python).
[[noreturn]] void beyondDoubles(const char* arc, const char* what, double rx, double ry,
                                glm::dvec2 p0, glm::dvec2 p1) {
  std::ostringstream m;
  m.precision(17);
  m << "SVG arc: " << arc << " of radii " << rx << ", " << ry << " from (" << p0.x << ", " << p0.y
    << ") to (" << p1.x << ", " << p1.y << ") " << what << " beyond the range of doubles";
  throw std::domain_error(m.str());
}

/// Endpoint arc (SVG implementation notes F.6.5) as exact rational quadratic pieces.
void arc(Builder& out, glm::dvec2 p0, double rx, double ry, double phiDeg, bool large, bool sweep,
         glm::dvec2 p1) {
  if (p0 == p1) return;
  rx = std::abs(rx);
  ry = std::abs(ry);
  const double rx0 = rx, ry0 = ry;  // as given, for messages and the pieces' source
  if (rx == 0 || ry == 0) {
    out.segment(SvgSegment::Line, {p0, p1});
    return;
  }
  const double pi = std::acos(-1.0);
  double deg = std::fmod(phiDeg, 360.0);
  if (deg < 0) deg += 360.0;
  const double phi = deg * pi / 180;
  // Quarter turns exactly: cos(pi / 2) is 6e-17 in doubles, and with radii 5e299 and 0.5 that
  // tilt moved the minor axis 3e283 (an arc written piece by piece read back as other arcs).
  const bool quarter = deg == 0 || deg == 90 || deg == 180 || deg == 270;
  const double c = quarter ? (deg == 0 ? 1.0 : deg == 180 ? -1.0 : 0.0) : std::cos(phi);
  const double s = quarter ? (deg == 90 ? 1.0 : deg == 270 ? -1.0 : 0.0) : std::sin(phi);
  const glm::dvec2 h = p0 / 2.0 - p1 / 2.0;  // halves first: -1e308 to 1e308 is a chord of 2e308
  const double x1 = c * h.x + s * h.y, y1 = -s * h.x + c * h.y;
  // In ratios to the radii (F.6.5's rx^2 ry^2 products overflowed for radii near 1e300, giving
  // the chord's midpoint as the centre, and for radii near 1e-300 the scale-up was inf):
  // lam = (x1/rx)^2 + (y1/ry)^2 and coef^2 = (rx^2 ry^2 - rx^2 y1^2 - ry^2 x1^2) / (rx^2 y1^2 +
  // ry^2 x1^2) = (1 - lam) / lam.
  const double root = std::hypot(x1 / rx, y1 / ry);  // sqrt(lam)
  double coef = 0.0;
  if (root >= 1) {  // radii too small: scaled up, the centre is the chord's midpoint exactly
    if (std::isfinite(root)) {
      rx *= root;
      ry *= root;
    } else {  // a ratio overflowed (radii 1e-320): rx root = hypot(x1, y1 rx / ry), likewise ry
      const double ax = y1 == 0 ? 0.0 : y1 * (rx / ry), ay = x1 == 0 ? 0.0 : x1 * (ry / rx);
      rx = std::hypot(x1, ax);
      ry = std::hypot(ay, y1);
    }
    // A radius scaled past the doubles (rx 1e300 with ry 1e-300 across the chord: 5e599) is a
    // half ellipse reaching that far; drawn, its control points were -inf (fuzz finding).
    if (!std::isfinite(rx) || !std::isfinite(ry))
      beyondDoubles("an arc", "scaled up to reach its end point (F.6.6) reaches", rx0, ry0, p0, p1);
  } else {
    if (!(root > 0) && !large) {  // the chord vanishes next to the radii: the arc is the chord
      out.segment(SvgSegment::Line, {p0, p1});
      return;
    }
    coef = std::sqrt(std::max(0.0, (1 - root) * (1 + root)) ) / root;
  }
  if (large == sweep) coef = -coef;
  // (coef == 0: the scaled-up case, centre exactly the midpoint, also when the radii overflowed)
  const double cxp = coef == 0 ? 0.0 : coef * (y1 / ry) * rx;
  const double cyp = coef == 0 ? 0.0 : -coef * (x1 / rx) * ry;
  // A centre beyond doubles: a short arc is its chord; a large one goes around that centre,
  // beyond doubles too, and is refused.
  if (!std::isfinite(cxp) || !std::isfinite(cyp)) {
    if (large) beyondDoubles("a large arc", "goes around a centre", rx, ry, p0, p1);
    out.segment(SvgSegment::Line, {p0, p1});
    return;
  }
  const glm::dvec2 mid = p0 / 2.0 + p1 / 2.0;
  const glm::dvec2 center(c * cxp - s * cyp + mid.x, s * cxp + c * cyp + mid.y);
  const double t1 = std::atan2((y1 - cyp) / ry, (x1 - cxp) / rx);
  const double t2 = std::atan2((-y1 - cyp) / ry, (-x1 - cxp) / rx);
  double dt = t2 - t1;
  if (sweep && dt < 0)
    dt += 2 * pi;
  else if (!sweep && dt > 0)
    dt -= 2 * pi;
  // A large arc on radii so big next to the chord that t1 and t2 round to one angle: all but
  // an unresolvable sliver of the full turn (it was dropped, leaving the chord).
  if (large && std::abs(dt) < pi / 2) dt = sweep ? 2 * pi : -2 * pi;
  const int k = std::max(1, static_cast<int>(std::ceil(std::abs(dt) / (pi / 2) - 1e-12)));
  const double step = dt / k;
  const glm::dmat2 M(c * rx, s * rx, -s * ry, c * ry);  // columns: the ellipse's axes
  auto on = [&](double a, double r) { return center + M * (glm::dvec2(std::cos(a), std::sin(a)) * r); };
  glm::dvec2 q0 = p0;
  for (int i = 0; i < k; ++i) {
    const double a = t1 + i * step;
    // The tangents' intersection, from the piece's start rather than from the centre
    // (centre + M (cos, sin)(a + step/2) / cos(step/2), the same point): for radii near 1e300
    // the centre is 1e300 away and the difference lost every digit of a short arc.
    const glm::dvec2 q1 = q0 + M * glm::dvec2(-std::sin(a), std::cos(a)) * std::tan(step / 2);
    // A piece starts where the last ended (q0 recomputed at t1 + i step was an ulp off the
    // last piece's end at t1 + (i - 1) step + step: a fuzz finding).
    const glm::dvec2 q2 = i == k - 1 ? p1 : on(t1 + (i + 1) * step, 1.0);
    if (!std::isfinite(q1.x) || !std::isfinite(q1.y) || !std::isfinite(q2.x) || !std::isfinite(q2.y))
      beyondDoubles("an arc", "has control points", rx, ry, p0, p1);
    out.segment(SvgSegment::ArcPiece, {q0, q1, q2}, std::cos(step / 2),
                glm::dvec4(rx, ry, phiDeg, sweep ? 1.0 : 0.0), false,
                glm::dvec4(rx0, ry0, large ? 1.0 : 0.0, i + 1.0));
    q0 = q2;
  }
}

}  // namespace

SvgSyntaxError::SvgSyntaxError(size_t pos, const std::string& what)
    : std::invalid_argument("malformed SVG path data at position " + std::to_string(pos) + ": " + what),
      position(pos) {}

SvgPath parseSvgPath(std::string_view d) {
  Scanner sc(d);
  Builder out;
  bool open = false;    // a subpath is being built
  bool closed = false;  // the last subpath ended with Z
  glm::dvec2 cur(0.0), start(0.0), prevCtrl(0.0);
  char prevCmd = 0, cmd = 0;
  while (!sc.done()) {
    const char ch = sc.at();
    if (kCommands.find(ch) != std::string_view::npos) {
      cmd = ch;
      ++sc.i;
    } else if (cmd == 0) {
      sc.fail(sc.i, "path data must start with a command (M or m), found " + sc.found(sc.i));
    } else if (cmd == 'Z' || cmd == 'z') {
      sc.fail(sc.i, "unexpected " + sc.found(sc.i) + " after 'Z'");
    } else if (!sc.peekNumber()) {
      sc.fail(sc.i, "unknown command " + sc.found(sc.i));
    }  // else: implicit repetition of cmd
    if (!open && cmd != 'M' && cmd != 'm') {
      // After Z any other command starts the next subpath at the closed one's start (SVG 1.1,
      // 8.3.3: "the next subpath starts at the same initial point as the current subpath").
      if (!closed) sc.fail(sc.i - 1, "path data must start with a move (M or m)");
      if (cmd == 'Z' || cmd == 'z') continue;  // Z after Z: nothing to close
      out.openSubpath(start);
      open = true;
    }
    const char C = static_cast<char>(std::toupper(static_cast<unsigned char>(cmd)));
    const bool rel = cmd >= 'a';
    if (C == 'Z') {
      if (cur != start) out.segment(SvgSegment::Line, {cur, start}, 1.0, glm::dvec4(0.0), true);
      out.endSubpath(true);
      open = false;
      closed = true;
      cur = start;
      prevCmd = 'Z';
      continue;
    }
    const glm::dvec2 base = rel ? cur : glm::dvec2(0.0);
    // Each point finite where it is made: relative coordinates (and reflected controls) add
    // up, and "m 1e308 0 l 1e308 0" was a path through inf, refused later with no position.
    const size_t at = sc.i;
    auto finite = [&](glm::dvec2 p) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        sc.fail(at, std::string("a point of '") + cmd + "' lies beyond the range of a double "
                    "(relative coordinates or reflected control points add up past 1.8e308)");
      return p;
    };
    auto pt = [&]() {
      const double x = sc.number(cmd);
      const double y = sc.number(cmd);
      return finite(base + glm::dvec2(x, y));
    };
    if (C == 'M') {
      const glm::dvec2 p = pt();
      if (open) out.endSubpath(false);
      out.openSubpath(p);
      open = true;
      cur = start = p;
      cmd = rel ? 'l' : 'L';  // following pairs are line-tos
      prevCmd = 'M';
      continue;
    }
    switch (C) {
      case 'L': {
        const glm::dvec2 p = pt();
        out.segment(SvgSegment::Line, {cur, p});
        cur = p;
        break;
      }
      case 'H': case 'V': {
        const double v = sc.number(cmd);
        const glm::dvec2 p = finite(C == 'H' ? glm::dvec2(v + (rel ? cur.x : 0.0), cur.y)
                                             : glm::dvec2(cur.x, v + (rel ? cur.y : 0.0)));
        out.segment(SvgSegment::Line, {cur, p});
        cur = p;
        break;
      }
      case 'Q': case 'T': {
        const glm::dvec2 q1 = C == 'Q' ? pt() : (prevCmd == 'Q' || prevCmd == 'T') ? finite(2.0 * cur - prevCtrl) : cur;
        const glm::dvec2 p = pt();
        out.segment(SvgSegment::Quadratic, {cur, q1, p});
        cur = p;
        prevCtrl = q1;
        break;
      }
      case 'C': case 'S': {
        const glm::dvec2 c1 = C == 'C' ? pt() : (prevCmd == 'C' || prevCmd == 'S') ? finite(2.0 * cur - prevCtrl) : cur;
        const glm::dvec2 c2 = pt();
        const glm::dvec2 p = pt();
        out.segment(SvgSegment::Cubic, {cur, c1, c2, p});
        cur = p;
        prevCtrl = c2;
        break;
      }
      case 'A': {
        const double rx = sc.number(cmd), ry = sc.number(cmd), phi = sc.number(cmd);
        const bool large = sc.flag(cmd), sweep = sc.flag(cmd);
        const glm::dvec2 p = pt();
        arc(out, cur, rx, ry, phi, large, sweep, p);
        cur = p;
        break;
      }
    }
    prevCmd = C;
  }
  if (open) out.endSubpath(false);
  return std::move(out.path);
}

}  // namespace lisse::curves
