// STL, ASCII and binary. STL is a triangle soup: corners are welded (exact duplicates) on read.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "io_common.hpp"
#include "lisse/mesh/weld.hpp"

namespace lisse::io::detail {
namespace {

/// STL keywords in any case: some writers put "SOLID" / "FACET NORMAL" (read as a truncated
/// binary file before).
bool keyword(std::string_view w, const char* word) {
  size_t n = std::strlen(word);
  if (w.size() != n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(w[i])) != word[i]) return false;
  return true;
}

/// Words of a text with the line each came from.
class Words {
 public:
  Words(std::string_view text, const std::string& name) : lines_(text), name_(name) {}
  /// Next word, or empty at the end of the text.
  std::string_view next() {
    while (next_ >= words_.size()) {
      std::string_view line;
      if (!lines_.next(line)) return {};
      splitWords(line, words_);
      next_ = 0;
    }
    return words_[next_++];
  }
  void skipLine() { next_ = words_.size(); }
  size_t line() const { return std::max<size_t>(1, lines_.lineNumber()); }
  void expect(const char* word) {
    std::string_view w = next();
    if (!keyword(w, word)) {
      if (w.empty()) fail(name_, lastLine(), std::string("unexpected end of file, expected '") +
                                                 word + "'");
      fail(name_, line(), std::string("expected '") + word + "', got '" + std::string(w) + "'");
    }
  }
  size_t lastLine() const { return std::max<size_t>(1, lines_.physicalLines()); }

 private:
  LineReader lines_;
  const std::string& name_;
  std::vector<std::string_view> words_;
  size_t next_ = 0;
};

void parseAscii(std::string_view text, const std::string& name, std::vector<double>& corners,
                std::vector<int32_t>& sizes) {
  Words in(text, name);
  in.expect("solid");
  in.skipLine();  // the solid's name
  for (;;) {
    std::string_view w = in.next();
    if (w.empty()) fail(name, in.lastLine(), "unexpected end of file, expected 'endsolid'");
    if (keyword(w, "endsolid")) {
      in.skipLine();
      w = in.next();
      if (w.empty()) break;
      if (!keyword(w, "solid")) fail(name, in.line(), "expected 'solid' after 'endsolid'");
      in.skipLine();  // several solids in one file are read as one mesh
      continue;
    }
    if (!keyword(w, "facet"))
      fail(name, in.line(), "expected 'facet' or 'endsolid', got '" + std::string(w) + "'");
    in.expect("normal");
    for (int k = 0; k < 3; ++k) in.next();  // the normal is recomputed from the vertices
    in.expect("outer");
    in.expect("loop");
    int32_t n = 0;
    for (w = in.next(); keyword(w, "vertex"); w = in.next(), ++n)
      for (int k = 0; k < 3; ++k) {
        std::string_view x = in.next();
        if (x.empty()) fail(name, in.lastLine(), "unexpected end of file in a vertex");
        corners.push_back(finiteNumber(x, name, in.line(), "vertex coordinate"));
      }
    if (!keyword(w, "endloop"))
      fail(name, w.empty() ? in.lastLine() : in.line(),
           "expected 'vertex' or 'endloop', got '" + std::string(w) + "'");
    if (n < 3) fail(name, in.line(), "facet with " + std::to_string(n) + " vertices");
    in.expect("endfacet");
    sizes.push_back(n);
  }
}

void parseBinary(std::string_view bytes, const std::string& name, uint32_t n,
                 std::vector<double>& corners, std::vector<int32_t>& sizes) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  corners.reserve(static_cast<size_t>(n) * 9);
  for (uint32_t t = 0; t < n; ++t) {
    size_t at = 84 + 50 * static_cast<size_t>(t) + 12;  // skip the normal
    for (int k = 0; k < 9; ++k, at += 4) {
      uint32_t b = static_cast<uint32_t>(loadUnsigned(p + at, 4, false));
      float f;
      std::memcpy(&f, &b, 4);
      if (!std::isfinite(f))
        fail(name, 0, "byte offset " + std::to_string(at) + " (triangle " + std::to_string(t) +
                          "): vertex coordinate is not finite");
      corners.push_back(f);
    }
  }
  sizes.assign(n, 3);
}

}  // namespace

MeshData parseStl(std::string_view text, const std::string& name, Warnings& warn) {
  if (text.empty()) fail(name, 1, "empty file");
  // Binary STL is recognised by its size (84 + 50 n): some binary files also start with "solid".
  bool binary = false;
  uint32_t n = 0;
  if (text.size() >= 84) {
    n = static_cast<uint32_t>(
        loadUnsigned(reinterpret_cast<const unsigned char*>(text.data()) + 80, 4, false));
    binary = text.size() == 84 + 50 * static_cast<uint64_t>(n);
  }
  // ASCII: "solid" first, after white space and a UTF-8 byte-order mark (which the other text
  // formats drop before parsing; here only once the size has ruled binary out).
  std::string_view ascii = text;
  if (!binary && ascii.substr(0, 3) == "\xEF\xBB\xBF") ascii.remove_prefix(3);
  size_t start = ascii.find_first_not_of(" \t\r\n");
  const bool solid = start != std::string_view::npos && keyword(ascii.substr(start, 5), "solid");
  const size_t nul = text.find('\0');
  bool looksAscii = solid && nul == std::string_view::npos;
  if (!binary && !looksAscii) {
    // "solid" and a NUL byte: a binary file whose header begins with "solid", or a damaged
    // ASCII one (reported as a truncated binary STL of 2019914866 triangles before)
    const std::string notAscii = solid ? "begins with 'solid' but holds a NUL byte at byte offset " +
                                          std::to_string(nul) + ", so it is not ASCII STL; " : "";
    if (text.size() < 84)
      fail(name, 0, notAscii + "truncated binary STL: " + std::to_string(text.size()) +
                        " bytes, the header alone needs 84");
    fail(name, 0, notAscii + "truncated binary STL: the header at byte offset 80 says " +
                      std::to_string(n) + " triangles (" +
                      std::to_string(84 + 50 * static_cast<uint64_t>(n)) +
                      " bytes) but the file has " + std::to_string(text.size()) + " bytes");
  }
  std::vector<double> corners;
  std::vector<int32_t> sizes;
  if (binary) parseBinary(text, name, n, corners, sizes);
  else parseAscii(ascii, name, corners, sizes);

  WeldResult welded = weldCorners(corners, 0.0);
  MeshData d;
  d.points = std::move(welded.points);
  // Facets collapsed by welding (zero-area slivers, common in STL) carry no surface: drop them
  // rather than let the mesh reject a face that repeats a vertex.
  size_t c = 0, dropped = 0;
  for (int32_t s : sizes) {
    const int32_t* f = welded.faceVertices.data() + c;
    c += static_cast<size_t>(s);
    bool repeats = false;
    for (int32_t i = 0; i < s && !repeats; ++i)
      for (int32_t j = i + 1; j < s; ++j) repeats = repeats || f[i] == f[j];
    if (repeats) {
      ++dropped;
      continue;
    }
    d.faceSizes.push_back(s);
    d.faceVertices.insert(d.faceVertices.end(), f, f + s);
  }
  if (dropped)
    warn.once("degenerate", name + ": dropped " + std::to_string(dropped) +
                                " degenerate facets (repeated vertex)");
  return d;
}

void formatStl(const MeshData& d, bool binary, std::string& out, Warnings& warn,
               const std::string& name) {
  // Fan-triangulate: STL holds triangles only.
  std::vector<int32_t> tris;
  size_t c = 0, polygons = 0;
  for (int32_t s : d.faceSizes) {
    if (s > 3) ++polygons;
    for (int32_t k = 1; k + 1 < s; ++k) {
      tris.push_back(d.faceVertices[c]);
      tris.push_back(d.faceVertices[c + k]);
      tris.push_back(d.faceVertices[c + k + 1]);
    }
    c += static_cast<size_t>(s);
  }
  if (polygons)
    warn.once("triangulated", name + ": STL holds triangles only; " + std::to_string(polygons) +
                                  " faces with more than 3 vertices were fan-triangulated");
  const double* P = d.points.data();
  auto normal = [&](size_t t, double nrm[3]) {
    const double *a = P + 3 * tris[t], *b = P + 3 * tris[t + 1], *e = P + 3 * tris[t + 2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
    nrm[0] = u[1] * v[2] - u[2] * v[1];
    nrm[1] = u[2] * v[0] - u[0] * v[2];
    nrm[2] = u[0] * v[1] - u[1] * v[0];
    double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    for (int k = 0; k < 3; ++k) nrm[k] = len > 0 ? nrm[k] / len : 0.0;
  };
  double nrm[3];
  if (binary) {
    // The header must not start with "solid", or readers that sniff the text take it as ASCII.
    for (double x : d.points)
      if (!std::isfinite(static_cast<float>(x)))
        throw std::invalid_argument(name + ": coordinate " + std::to_string(x) +
                                    " does not fit binary STL's 32-bit floats");
    std::string header = "binary STL written by lisse";
    header.resize(80, '\0');
    out += header;
    storeLE(out, static_cast<uint64_t>(tris.size() / 3), 4);
    for (size_t t = 0; t < tris.size(); t += 3) {
      normal(t, nrm);
      for (int k = 0; k < 3; ++k) storeLE(out, static_cast<float>(nrm[k]));
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) storeLE(out, static_cast<float>(P[3 * tris[t + j] + k]));
      out += std::string(2, '\0');  // attribute byte count
    }
    return;
  }
  out += "solid lisse\n";
  for (size_t t = 0; t < tris.size(); t += 3) {
    normal(t, nrm);
    out += "facet normal";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      appendDouble(out, nrm[k]);
    }
    out += "\n  outer loop\n";
    for (int j = 0; j < 3; ++j) {
      out += "    vertex";
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        appendDouble(out, P[3 * tris[t + j] + k]);
      }
      out += '\n';
    }
    out += "  endloop\nendfacet\n";
  }
  out += "endsolid lisse\n";
}

}  // namespace lisse::io::detail
