// Wavefront OBJ with Pixar's subdivision tags (`t NAME nints/nfloats/nstrings args...`), as in
// OpenSubdiv's regression shapes.
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "io_common.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/mesh/io.hpp"

namespace lisse::io {
namespace {

using detail::fail;
using detail::finiteNumber;
using detail::integer;

constexpr int64_t kMaxIndex = std::numeric_limits<int32_t>::max();

// RenderMan / OpenSubdiv integer codes of the option tags. Kept here (not in options.cpp)
// because they are a property of the file format, not of the option words.
Boundary boundaryFromCode(int64_t k) {
  return k == 0 ? Boundary::None : k == 1 ? Boundary::EdgeAndCorner : Boundary::EdgeOnly;
}
int boundaryCode(Boundary b) {
  return b == Boundary::None ? 0 : b == Boundary::EdgeAndCorner ? 1 : 2;
}

class ObjParser {
 public:
  ObjParser(const std::string& name, std::vector<std::string>* warnings)
      : name_(name), warn_(warnings) {}

  MeshData parse(std::string_view text) {
    detail::LineReader reader(text, /*continuation=*/true);
    std::string_view line;
    while (reader.next(line)) {
      line_ = reader.lineNumber();
      // '#' starts a comment anywhere on a line (whole-line comments are the common case).
      size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      detail::splitWords(line, words_);
      if (words_.empty()) continue;
      std::string_view key = words_[0];
      if (key == "v") {
        vertex();
      } else if (key == "vt") {
        texCoord();
      } else if (key == "f") {
        face();
      } else if (key == "t") {
        tag();
      } else if (key == "vn" || key == "s" || key == "g" || key == "o" || key == "usemtl" ||
                 key == "mtllib") {
        // Normals are derived from the surface after subdivision; groups, smoothing groups and
        // materials carry no geometry. Nothing to keep, nothing worth a warning.
      } else {
        warn_.once("statement " + std::string(key),
                   at() + "ignoring '" + std::string(key) + "' lines (not used by lisse)");
      }
    }
    if (d_.points.empty())
      fail(name_, std::max<size_t>(1, reader.physicalLines()),
           "no vertices (empty or truncated file?)");
    checkRanges();
    d_.creaseLines = creaseLines_, d_.cornerLines = cornerLines_;  // for Mesh::fromData's errors
    return std::move(d_);
  }

 private:
  std::string at() const { return name_ + ":" + std::to_string(line_) + ": "; }

  void vertex() {
    // x y z, optionally w (homogeneous, ignored) or r g b colours (ignored).
    size_t n = words_.size() - 1;
    if (n < 3 || n > 7)
      fail(name_, line_, "'v' needs 3 coordinates, got " + std::to_string(n));
    for (size_t i = 1; i <= n; ++i) {
      double x = finiteNumber(words_[i], name_, line_, "vertex coordinate");
      if (i <= 3) d_.points.push_back(x);
    }
  }

  void texCoord() {
    // u [v [w]]: two components are kept (uvWidth 2); a missing v is 0.
    size_t n = words_.size() - 1;
    if (n < 1 || n > 3)
      fail(name_, line_, "'vt' needs 1 to 3 coordinates, got " + std::to_string(n));
    double uv[2] = {0.0, 0.0};
    for (size_t i = 1; i <= n; ++i) {
      double x = finiteNumber(words_[i], name_, line_, "texture coordinate");
      if (i <= 2) uv[i - 1] = x;
    }
    d_.uvValues.push_back(uv[0]);
    d_.uvValues.push_back(uv[1]);
  }

  // A 1-based (or negative, relative) file index -> 0-based. Positive indices are checked against
  // the final counts in checkRanges (files may reference vertices defined later).
  int32_t index(std::string_view word, int64_t countSoFar, const char* what) {
    int64_t i = integer(word, name_, line_, what);
    if (i == 0) fail(name_, line_, std::string(what) + " 0 (indices start at 1)");
    if (i < 0) i += countSoFar;
    else i -= 1;
    if (i < 0 || i >= kMaxIndex)
      fail(name_, line_, std::string(what) + " " + std::string(word) + " out of range");
    return static_cast<int32_t>(i);
  }

  void face() {
    size_t n = words_.size() - 1;
    if (n < 3)
      fail(name_, line_, "face with " + std::to_string(n) + " vertices (at least 3 needed)");
    const int64_t nv = static_cast<int64_t>(d_.points.size() / 3);
    const int64_t nt = static_cast<int64_t>(d_.uvValues.size() / 2);
    size_t withUv = 0;
    for (size_t c = 1; c <= n; ++c) {
      // v | v/vt | v//vn | v/vt/vn
      std::string_view w = words_[c];
      size_t s1 = w.find('/');
      d_.faceVertices.push_back(index(w.substr(0, s1), nv, "vertex index"));
      if (s1 == std::string_view::npos) continue;
      std::string_view rest = w.substr(s1 + 1);
      size_t s2 = rest.find('/');
      std::string_view vt = rest.substr(0, s2);
      if (!vt.empty()) {
        d_.uvIndices.push_back(index(vt, nt, "texture index"));
        ++withUv;
      } else if (s2 == std::string_view::npos) {
        fail(name_, line_, "bad face corner '" + std::string(w) + "'");
      }
      if (s2 != std::string_view::npos) integer(rest.substr(s2 + 1), name_, line_, "normal index");
    }
    if (withUv != 0 && withUv != n)
      fail(name_, line_, "face mixes corners with and without texture coordinates");
    bool hasUv = withUv != 0;
    if (d_.faceSizes.empty()) {
      uvFaces_ = hasUv;
    } else if (hasUv != uvFaces_) {
      fail(name_, line_, std::string("face ") + (hasUv ? "has" : "has no") +
                             " texture coordinates but the face at line " +
                             std::to_string(faceLines_[0]) + (uvFaces_ ? " has" : " has none"));
    }
    d_.faceSizes.push_back(static_cast<int32_t>(n));
    faceLines_.push_back(line_);
  }

  void tag() {
    if (words_.size() < 3) fail(name_, line_, "tag needs a name and counts nints/nfloats/nstrings");
    std::string name(words_[1]);
    std::string_view counts = words_[2];
    int64_t nc[3];
    for (int k = 0; k < 3; ++k) {
      size_t slash = counts.find('/');
      if ((k < 2) == (slash == std::string_view::npos))
        fail(name_, line_, "tag '" + name + "': bad counts '" + std::string(words_[2]) + "'");
      nc[k] = integer(counts.substr(0, slash), name_, line_, "tag count");
      if (nc[k] < 0) fail(name_, line_, "tag '" + name + "': negative count");
      counts = k < 2 ? counts.substr(slash + 1) : counts;
    }
    // Each count is compared with the words present before they are added: counts near
    // INT64_MAX would wrap the sum into the number of words and index far past them.
    const int64_t have = static_cast<int64_t>(words_.size()) - 3;
    if (nc[0] > have || nc[1] > have || nc[2] > have || nc[0] + nc[1] + nc[2] != have)
      fail(name_, line_, "tag '" + name + "' declares " + std::string(words_[2]) +
                             " arguments but has " + std::to_string(have));
    ints_.clear();
    floats_.clear();
    for (int64_t i = 0; i < nc[0]; ++i)
      ints_.push_back(integer(words_[3 + i], name_, line_, "tag integer"));
    for (int64_t i = 0; i < nc[1]; ++i)
      floats_.push_back(finiteNumber(words_[3 + nc[0] + i], name_, line_, "tag float"));
    const size_t s0 = static_cast<size_t>(3 + nc[0] + nc[1]);
    const size_t ni = ints_.size(), nf = floats_.size(), ns = words_.size() - s0;

    auto expect = [&](bool ok, const char* shape) {
      if (!ok) fail(name_, line_, "tag '" + name + "' expects " + shape + ", got " +
                                      std::string(words_[2]));
    };
    auto nonNegative = [&](int64_t i, const char* what) {
      if (i < 0 || i >= kMaxIndex)
        fail(name_, line_, "tag '" + name + "': " + what + " " + std::to_string(i) +
                               " out of range");
      return static_cast<int32_t>(i);
    };
    auto sharpness = [&](double v) {  // here, with its line (later, the mesh named no line)
      if (v < 0) {
        std::ostringstream s;
        s.precision(17);
        s << "tag '" << name << "': sharpness " << v << " must be >= 0";
        fail(name_, line_, s.str());
      }
      return v;
    };
    if (name == "crease") {
      // OpenSubdiv's regression reader (far_utils.h) takes the ints as disjoint pairs
      // (a0 a1) (a2 a3) ..., with one sharpness for all or one per pair.
      expect(ni >= 2 && ni % 2 == 0 && (nf == 1 || nf == ni / 2) && ns == 0,
             "an even number of vertex ints and 1 or one-per-pair floats");
      for (size_t p = 0; p < ni / 2; ++p) {
        d_.creaseVertices.push_back(nonNegative(ints_[2 * p], "vertex"));
        d_.creaseVertices.push_back(nonNegative(ints_[2 * p + 1], "vertex"));
        d_.creaseSharpness.push_back(sharpness(floats_[nf == 1 ? 0 : p]));
        creaseLines_.push_back(line_);
      }
    } else if (name == "corner") {
      expect(ni >= 1 && (nf == 1 || nf == ni) && ns == 0,
             "vertex ints and 1 or one-per-vertex floats");
      for (size_t i = 0; i < ni; ++i) {
        d_.cornerVertices.push_back(nonNegative(ints_[i], "vertex"));
        d_.cornerSharpness.push_back(sharpness(floats_[nf == 1 ? 0 : i]));
        cornerLines_.push_back(line_);
      }
    } else if (name == "hole") {
      expect(ni >= 1 && nf == 0 && ns == 0, "face ints only");
      for (int64_t f : ints_) {
        d_.holeFaces.push_back(nonNegative(f, "face"));
        holeLines_.push_back(line_);
      }
    } else if (name == "interpolateboundary") {
      expect(ni == 1 && nf == 0 && ns == 0, "1/0/0");
      if (ints_[0] < 0 || ints_[0] > 2)
        fail(name_, line_, "interpolateboundary " + std::to_string(ints_[0]) +
                               " (accepted: 0 none, 1 edge-and-corner, 2 edge-only)");
      d_.tags.boundary = boundaryFromCode(ints_[0]);
    } else if (name == "facevaryinginterpolateboundary") {
      expect(ni == 1 && nf == 0 && ns == 0, "1/0/0");
      if (ints_[0] < 0 || ints_[0] > 5)
        fail(name_, line_, "facevaryinginterpolateboundary " + std::to_string(ints_[0]) +
                               " (accepted: 0 to 5)");
      d_.tags.fvarBoundary = static_cast<FVarLinear>(ints_[0]);  // enum order = RenderMan codes
    } else if (name == "creasemethod") {
      expect(ni == 0 && nf == 0 && ns == 1, "0/0/1");
      std::string_view w = words_[s0];
      if (w == "normal") d_.tags.creaseMethod = CreaseMethod::Uniform;
      else if (w == "chaikin") d_.tags.creaseMethod = CreaseMethod::Chaikin;
      else fail(name_, line_, "creasemethod '" + std::string(w) +
                                  "' (accepted: normal, chaikin)");
    } else if (name == "smoothtriangles") {
      expect(ni == 0 && nf == 0 && ns == 1, "0/0/1");
      std::string_view w = words_[s0];
      if (w == "catmark") d_.tags.triangleRule = TriangleRule::CatmullClark;
      else if (w == "smooth") d_.tags.triangleRule = TriangleRule::Smooth;
      else fail(name_, line_, "smoothtriangles '" + std::string(w) +
                                  "' (accepted: catmark, smooth)");
    } else {
      // Hierarchical edits and anything else: kept verbatim so writing the mesh preserves them.
      d_.tags.unknown.emplace_back(words_.front().data(),
                                   words_.back().data() + words_.back().size() -
                                       words_.front().data());
      warn_.once("tag " + name, at() + "tag '" + name + "' is not used by lisse; kept verbatim");
    }
  }

  // Index ranges that need the final counts, reported with the line that stated them.
  void checkRanges() {
    const int64_t nv = static_cast<int64_t>(d_.points.size() / 3);
    const int64_t nt = static_cast<int64_t>(d_.uvValues.size() / 2);
    const int64_t nf = static_cast<int64_t>(d_.faceSizes.size());
    size_t c = 0;
    for (size_t f = 0; f < d_.faceSizes.size(); ++f) {
      for (int32_t k = 0; k < d_.faceSizes[f]; ++k, ++c) {
        if (d_.faceVertices[c] >= nv)
          fail(name_, faceLines_[f], "vertex index " + std::to_string(d_.faceVertices[c] + 1) +
                                         " out of range (the file has " + std::to_string(nv) +
                                         " vertices)");
        if (!d_.uvIndices.empty() && d_.uvIndices[c] >= nt)
          fail(name_, faceLines_[f], "texture index " + std::to_string(d_.uvIndices[c] + 1) +
                                         " out of range (the file has " + std::to_string(nt) +
                                         " texture coordinates)");
      }
    }
    for (size_t i = 0; i < d_.creaseVertices.size(); ++i)
      if (d_.creaseVertices[i] >= nv)
        fail(name_, creaseLines_[i / 2], "crease vertex " + std::to_string(d_.creaseVertices[i]) +
                                             " out of range (" + std::to_string(nv) +
                                             " vertices, 0-based)");
    for (size_t i = 0; i < d_.cornerVertices.size(); ++i)
      if (d_.cornerVertices[i] >= nv)
        fail(name_, cornerLines_[i], "corner vertex " + std::to_string(d_.cornerVertices[i]) +
                                         " out of range (" + std::to_string(nv) +
                                         " vertices, 0-based)");
    for (size_t i = 0; i < d_.holeFaces.size(); ++i)
      if (d_.holeFaces[i] >= nf)
        fail(name_, holeLines_[i], "hole face " + std::to_string(d_.holeFaces[i]) +
                                       " out of range (" + std::to_string(nf) +
                                       " faces, 0-based)");
  }

  const std::string& name_;
  detail::Warnings warn_;
  MeshData d_;
  size_t line_ = 0;
  std::vector<std::string_view> words_;
  std::vector<int64_t> ints_;
  std::vector<double> floats_;
  bool uvFaces_ = false;
  std::vector<size_t> faceLines_, creaseLines_, cornerLines_, holeLines_;
};

}  // namespace

MeshData parseObj(const std::string& text, const std::string& name,
                  std::vector<std::string>* warnings) {
  MeshData d = ObjParser(name, warnings).parse(text);
  d.source = name;
  return d;
}

namespace detail {

void formatObjTo(const MeshData& d, std::string& out) {
  out += "# written by lisse\n";
  for (size_t i = 0; i < d.points.size(); i += 3) {
    if ((i & 0x3ffff) == 0) core::pollInterrupt();  // Ctrl-C while formatting (nothing written yet)
    out += "v";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      appendDouble(out, d.points[i + k]);
    }
    out += '\n';
  }
  const size_t w = static_cast<size_t>(d.uvWidth);
  for (size_t i = 0; i < d.uvValues.size(); i += w) {
    out += "vt";
    for (size_t k = 0; k < w; ++k) {
      out += ' ';
      appendDouble(out, d.uvValues[i + k]);
    }
    out += '\n';
  }
  size_t c = 0;
  for (int32_t n : d.faceSizes) {
    if ((c & 0xffff) < static_cast<size_t>(n)) core::pollInterrupt();  // about every 64K corners
    out += 'f';
    for (int32_t k = 0; k < n; ++k, ++c) {
      out += ' ';
      out += std::to_string(d.faceVertices[c] + 1);
      if (!d.uvIndices.empty()) {
        out += '/';
        out += std::to_string(d.uvIndices[c] + 1);
      }
    }
    out += '\n';
  }
  for (size_t i = 0; i < d.creaseSharpness.size(); ++i) {
    out += "t crease 2/1/0 " + std::to_string(d.creaseVertices[2 * i]) + ' ' +
           std::to_string(d.creaseVertices[2 * i + 1]) + ' ';
    appendDouble(out, d.creaseSharpness[i]);
    out += '\n';
  }
  for (size_t i = 0; i < d.cornerSharpness.size(); ++i) {
    out += "t corner 1/1/0 " + std::to_string(d.cornerVertices[i]) + ' ';
    appendDouble(out, d.cornerSharpness[i]);
    out += '\n';
  }
  for (int32_t f : d.holeFaces) out += "t hole 1/0/0 " + std::to_string(f) + '\n';
  const MeshTags& t = d.tags;
  if (t.boundary)
    out += "t interpolateboundary 1/0/0 " + std::to_string(boundaryCode(*t.boundary)) + '\n';
  if (t.fvarBoundary)
    out += "t facevaryinginterpolateboundary 1/0/0 " +
           std::to_string(static_cast<int>(*t.fvarBoundary)) + '\n';
  if (t.creaseMethod)
    out += std::string("t creasemethod 0/0/1 ") +
           (*t.creaseMethod == CreaseMethod::Chaikin ? "chaikin" : "normal") + '\n';
  if (t.triangleRule)
    out += std::string("t smoothtriangles 0/0/1 ") +
           (*t.triangleRule == TriangleRule::Smooth ? "smooth" : "catmark") + '\n';
  for (const std::string& line : t.unknown) {
    out += line;
    // A tag whose last word ends in '\' would, read back, continue onto the next line and
    // swallow it (fuzz finding: a vertex lost); a space ends the line (not part of the tag).
    if (!line.empty() && line.back() == '\\') out += ' ';
    out += '\n';
  }
}

}  // namespace detail

std::string formatObj(const MeshData& data) {
  detail::validate(data, data.source.empty() ? "formatObj" : data.source);
  std::string out;
  detail::formatObjTo(data, out);
  return out;
}

}  // namespace lisse::io
