// Stanford PLY: ASCII and binary (either byte order). Reads the vertex positions and the face
// index lists; every other property and element is skipped by its declared type.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "io_common.hpp"
#include "lisse/core/memory.hpp"

namespace lisse::io::detail {
namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

bool typeFromName(std::string_view s, Type& t) {
  static const struct {
    const char* name;
    Type type;
  } table[] = {{"char", Type::I8},    {"int8", Type::I8},     {"uchar", Type::U8},
               {"uint8", Type::U8},   {"short", Type::I16},   {"int16", Type::I16},
               {"ushort", Type::U16}, {"uint16", Type::U16},  {"int", Type::I32},
               {"int32", Type::I32},  {"uint", Type::U32},    {"uint32", Type::U32},
               {"float", Type::F32},  {"float32", Type::F32}, {"double", Type::F64},
               {"float64", Type::F64}};
  for (const auto& e : table)
    if (s == e.name) {
      t = e.type;
      return true;
    }
  return false;
}

int sizeOf(Type t) {
  switch (t) {
    case Type::I8: case Type::U8: return 1;
    case Type::I16: case Type::U16: return 2;
    case Type::I32: case Type::U32: case Type::F32: return 4;
    case Type::F64: return 8;
  }
  return 0;
}

bool isFloat(Type t) { return t == Type::F32 || t == Type::F64; }

/// Whether an ASCII integer fits its declared type (300 for a `char` was read as 300; the
/// binary encoding cannot hold it).
const char* typeName(Type t) {
  switch (t) {
    case Type::I8: return "char"; case Type::U8: return "uchar";
    case Type::I16: return "short"; case Type::U16: return "ushort";
    case Type::I32: return "int"; case Type::U32: return "uint";
    case Type::F32: return "float"; case Type::F64: return "double";
  }
  return "?";
}

bool fits(Type t, int64_t i) {
  switch (t) {
    case Type::I8: return i >= INT8_MIN && i <= INT8_MAX;
    case Type::U8: return i >= 0 && i <= UINT8_MAX;
    case Type::I16: return i >= INT16_MIN && i <= INT16_MAX;
    case Type::U16: return i >= 0 && i <= UINT16_MAX;
    case Type::I32: return i >= INT32_MIN && i <= INT32_MAX;
    case Type::U32: return i >= 0 && i <= static_cast<int64_t>(UINT32_MAX);
    default: return true;
  }
}

struct Property {
  std::string name;
  Type type = Type::F32;
  bool list = false;
  Type countType = Type::U8;
};

struct Element {
  std::string name;
  int64_t count = 0;
  std::vector<Property> props;
};

enum class Format { Ascii, Little, Big };

/// Reads one scalar at a time from the body, in either encoding, with a position for messages.
class Body {
 public:
  Body(std::string_view body, Format format, const std::string& name, size_t firstLine,
       size_t bodyOffset)
      : bytes_(body), format_(format), name_(name), lines_(body), firstLine_(firstLine),
        bodyOffset_(bodyOffset) {}

  void setContext(const Element* e, int64_t index) {
    element_ = e;
    index_ = index;
  }

  double value(Type t) {
    if (format_ == Format::Ascii) {
      std::string_view w = word();
      double v;
      int64_t i;
      bool ok = isFloat(t) ? parseDouble(w, v) : parseInt(w, i);
      if (!ok) failHere("bad " + std::string(isFloat(t) ? "number" : "integer") + " '" +
                        std::string(w) + "'");
      if (!isFloat(t) && !fits(t, i))
        failHere("integer '" + std::string(w) + "' out of the range of its type " + typeName(t));
      return isFloat(t) ? v : static_cast<double>(i);
    }
    int n = sizeOf(t);
    if (pos_ + n > bytes_.size()) failHere("truncated binary data");
    const auto* p = reinterpret_cast<const unsigned char*>(bytes_.data() + pos_);
    pos_ += n;
    uint64_t u = loadUnsigned(p, n, format_ == Format::Big);
    switch (t) {
      case Type::I8: return static_cast<int8_t>(u);
      case Type::U8: return static_cast<uint8_t>(u);
      case Type::I16: return static_cast<int16_t>(u);
      case Type::U16: return static_cast<uint16_t>(u);
      case Type::I32: return static_cast<int32_t>(u);
      case Type::U32: return static_cast<uint32_t>(u);
      case Type::F32: {
        uint32_t b = static_cast<uint32_t>(u);
        float f;
        std::memcpy(&f, &b, 4);
        return f;
      }
      case Type::F64: {
        double d;
        std::memcpy(&d, &u, 8);
        return d;
      }
    }
    return 0;
  }

  /// After an element: in ASCII, one element is one line, so values left on its line are an
  /// error (read on, they shifted every later value: a vertex line of 6 numbers and one
  /// missing line read as a valid mesh of other vertices).
  void endElement() {
    if (format_ == Format::Ascii && next_ < words_.size())
      failHere(std::to_string(words_.size() - next_) +
               " value(s) left over on the line (one element per line)");
    next_ = words_.size();
  }

  /// After the last element: more values mean the counts are wrong (a face count of 5 for 6
  /// faces read 5 silently). Whitespace may follow, in either encoding.
  void endBody() {
    element_ = nullptr;
    if (format_ == Format::Ascii) {
      std::string_view line;
      while (lines_.next(line)) {
        splitWords(line, words_);
        if (words_.empty()) continue;
        line_ = lines_.lineNumber();
        failHere("more data after the elements the header declares (wrong counts?)");
      }
      return;
    }
    size_t end = bytes_.find_last_not_of(" \t\r\n");
    if (end != std::string_view::npos && end >= pos_)
      failHere(std::to_string(bytes_.size() - pos_) +
               " bytes after the elements the header declares (wrong counts?)");
  }

  [[noreturn]] void failHere(const std::string& what) {
    std::string ctx = element_ ? " (" + element_->name + " " + std::to_string(index_) + " of " +
                                     std::to_string(element_->count) + ")"
                               : "";
    if (format_ == Format::Ascii)
      fail(name_, firstLine_ + (line_ ? line_ - 1 : 0), what + ctx);
    fail(name_, 0, "byte offset " + std::to_string(bodyOffset_ + pos_) + ": " + what + ctx);
  }

 private:
  std::string_view word() {
    while (next_ >= words_.size()) {
      std::string_view line;
      if (!lines_.next(line)) {
        line_ = std::max<size_t>(1, lines_.physicalLines());
        failHere("unexpected end of file");
      }
      line_ = lines_.lineNumber();
      splitWords(line, words_);
      next_ = 0;
    }
    return words_[next_++];
  }

  std::string_view bytes_;
  Format format_;
  const std::string& name_;
  size_t pos_ = 0;  // binary
  LineReader lines_;  // ascii
  std::vector<std::string_view> words_;
  size_t next_ = 0, line_ = 0, firstLine_, bodyOffset_;
  const Element* element_ = nullptr;
  int64_t index_ = 0;
};

}  // namespace

MeshData parsePly(std::string_view text, const std::string& name, Warnings& warn) {
  LineReader header(text);
  std::string_view line;
  std::vector<std::string_view> w;
  if (!header.next(line) || line != "ply") fail(name, 1, "not a PLY file (expected 'ply')");
  Format format = Format::Ascii;
  bool haveFormat = false, ended = false;
  std::vector<Element> elements;
  while (header.next(line)) {
    size_t ln = header.lineNumber();
    splitWords(line, w);
    if (w.empty()) continue;
    if (w[0] == "end_header") {
      ended = true;
      break;
    } else if (w[0] == "comment" || w[0] == "obj_info") {
      continue;
    } else if (w[0] == "format") {
      if (w.size() != 3) fail(name, ln, "bad format line");
      if (w[1] == "ascii") format = Format::Ascii;
      else if (w[1] == "binary_little_endian") format = Format::Little;
      else if (w[1] == "binary_big_endian") format = Format::Big;
      else fail(name, ln, "unknown PLY format '" + std::string(w[1]) + "'");
      haveFormat = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) fail(name, ln, "bad element line");
      int64_t n = integer(w[2], name, ln, "element count");
      if (n < 0 || n > INT32_MAX) fail(name, ln, "bad element count");
      // A second 'vertex' overwrote the first one's points, a second 'face' added its faces:
      // which one the file means is anyone's guess.
      if (w[1] == "vertex" || w[1] == "face")
        for (const Element& e : elements)
          if (e.name == w[1])
            fail(name, ln, "element '" + std::string(w[1]) + "' declared twice");
      elements.push_back({std::string(w[1]), n, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) fail(name, ln, "property before any element");
      Property p;
      bool ok;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        ok = typeFromName(w[2], p.countType) && typeFromName(w[3], p.type) &&
             !isFloat(p.countType);
        p.name = std::string(w[4]);
      } else {
        ok = w.size() == 3 && typeFromName(w[1], p.type);
        p.name = std::string(w[2]);
      }
      if (!ok) fail(name, ln, "bad property line '" + std::string(line) + "'");
      for (const Property& q : elements.back().props)  // else the last one silently won
        if (q.name == p.name)
          fail(name, ln, "property '" + p.name + "' repeated in element '" +
                             elements.back().name + "'");
      elements.back().props.push_back(p);
    } else {
      fail(name, ln, "unknown header line '" + std::string(line) + "'");
    }
  }
  if (!ended) fail(name, std::max<size_t>(1, header.physicalLines()),
                   "unexpected end of file in the header (no 'end_header')");
  if (!haveFormat) fail(name, header.lineNumber(), "no 'format' line in the header");

  // The counts size the arrays: check them against the bytes of the body first. Each scalar
  // takes at least its size in binary, at least one character plus a separator in ASCII (the
  // last one of the file may lack the separator, hence the +1).
  const int64_t bodyBytes = static_cast<int64_t>(text.size() - header.offset());
  int64_t least = 0;
  for (const Element& e : elements) {
    int64_t perElement = 0;
    for (const Property& p : e.props)
      perElement += format == Format::Ascii ? 2 : sizeOf(p.list ? p.countType : p.type);
    least = core::saturatingAdd(least, core::saturatingMul(e.count, perElement));
    if (least > bodyBytes + 1)
      fail(name, 0, "the header declares " + std::to_string(e.count) + " '" + e.name +
                        "' elements needing at least " + std::to_string(least) +
                        " bytes in all, but the body has " + std::to_string(bodyBytes) +
                        " bytes (truncated file or bad counts?)");
  }

  // Which properties matter: x y z of "vertex", the index list of "face".
  int64_t nv = 0;
  for (const Element& e : elements)
    if (e.name == "vertex") nv = e.count;
  MeshData d;
  Body body(text.substr(header.offset()), format, name, header.lineNumber() + 1, header.offset());
  for (const Element& e : elements) {
    const bool isVertex = e.name == "vertex", isFace = e.name == "face";
    int xyz[3] = {-1, -1, -1}, list = -1;
    for (size_t k = 0; k < e.props.size(); ++k) {
      const Property& p = e.props[k];
      if (isVertex && !p.list && p.name.size() == 1 && p.name[0] >= 'x' && p.name[0] <= 'z')
        xyz[p.name[0] - 'x'] = static_cast<int>(k);
      if (isFace && p.list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        list = static_cast<int>(k);
    }
    if (isVertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0))
      fail(name, 0, "element 'vertex' lacks one of the properties x, y, z");
    if (isFace && list < 0)
      fail(name, 0, "element 'face' lacks a 'vertex_indices' list property");
    if (!isVertex && !isFace) warn.once("element " + e.name, name + ": skipping PLY element '" +
                                                                 e.name + "'");
    if (isVertex) d.points.resize(static_cast<size_t>(e.count) * 3);
    if (e.props.empty()) continue;  // nothing to read, however large the count
    for (int64_t i = 0; i < e.count; ++i) {
      body.setContext(&e, i);
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (!p.list) {
          double v = body.value(p.type);
          for (int a = 0; a < 3; ++a)
            if (isVertex && xyz[a] == static_cast<int>(k)) {
              if (!std::isfinite(v)) body.failHere("vertex coordinate is not finite");
              d.points[static_cast<size_t>(i) * 3 + a] = v;
            }
          continue;
        }
        double count = body.value(p.countType);
        if (count < 0) body.failHere("negative list length");
        if (count > INT32_MAX)  // (an integer type's value: the cast is exact)
          body.failHere("list length " + std::to_string(static_cast<int64_t>(count)) +
                        " too large");
        const bool faceList = static_cast<int>(k) == list;
        if (faceList && count < 3)
          body.failHere("face with " + std::to_string(static_cast<int64_t>(count)) +
                        " vertices (at least 3 needed)");
        for (int64_t j = 0; j < static_cast<int64_t>(count); ++j) {
          double v = body.value(p.type);
          if (!faceList) continue;
          if (v != std::floor(v) || v < 0 || v >= static_cast<double>(nv)) {
            std::ostringstream s;  // (v as it is: a cast of 1e30 to an integer is undefined)
            s.precision(17);
            s << "vertex index " << v;
            if (v != std::floor(v)) s << " is not an integer";
            else s << " out of range (the file has " << nv << " vertices)";
            body.failHere(s.str());
          }
          d.faceVertices.push_back(static_cast<int32_t>(v));
        }
        if (faceList) d.faceSizes.push_back(static_cast<int32_t>(count));
      }
      body.endElement();
    }
  }
  body.endBody();
  return d;
}

void formatPly(const MeshData& d, bool binary, std::string& out) {
  int32_t maxSize = 0;
  for (int32_t n : d.faceSizes) maxSize = std::max(maxSize, n);
  const bool byteCounts = maxSize <= 255;
  out += "ply\nformat ";
  out += binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by lisse\nelement vertex " + std::to_string(d.points.size() / 3) +
         "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
         std::to_string(d.faceSizes.size()) + "\nproperty list " +
         (byteCounts ? "uchar" : "uint") + " int vertex_indices\nend_header\n";
  if (binary) {
    for (double x : d.points) storeLE(out, x);
    size_t c = 0;
    for (int32_t n : d.faceSizes) {
      storeLE(out, static_cast<uint64_t>(n), byteCounts ? 1 : 4);
      for (int32_t k = 0; k < n; ++k)
        storeLE(out, static_cast<uint64_t>(static_cast<uint32_t>(d.faceVertices[c++])), 4);
    }
    return;
  }
  appendAsciiPointsAndFaces(d, out);
}

}  // namespace lisse::io::detail
