#pragma once
// Internal helpers shared by the mesh readers and writers: error messages that name the file and
// line, a logical-line reader, strict number parsing and little/big-endian byte access.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "lisse/core/errors.hpp"
#include "lisse/mesh/mesh_data.hpp"

namespace lisse::io::detail {

/// "<name>:<line>: <what>"; line 0 means "no line" (the message is "<name>: <what>").
[[noreturn]] void fail(const std::string& name, size_t line, const std::string& what);

/// Whole file as bytes. Throws IoError("cannot open '<path>': <strerror>").
std::string readFile(const std::string& path);

/// Appends `msg` to warnings unless a warning with the same key was given already.
class Warnings {
 public:
  explicit Warnings(std::vector<std::string>* out) : out_(out) {}
  void once(const std::string& key, const std::string& msg);

 private:
  std::vector<std::string>* out_;
  std::vector<std::string> keys_;
};

/// Splits text into logical lines: handles "\r\n", joins lines ending in '\' (OBJ continuation)
/// and reports the number of the first physical line of each logical one.
class LineReader {
 public:
  explicit LineReader(std::string_view text, bool continuation = false)
      : text_(text), continuation_(continuation) {}
  /// Next line without its terminator; false at the end of the text.
  bool next(std::string_view& line);
  size_t lineNumber() const { return lineNo_; }  ///< of the line last returned
  size_t physicalLines() const { return nextLine_ - 1; }
  size_t offset() const { return pos_; }  ///< byte offset just after the line last returned

 private:
  std::string_view rawLine();
  std::string_view text_;
  bool continuation_;
  size_t pos_ = 0;
  size_t nextLine_ = 1;
  size_t lineNo_ = 0;
  size_t reported_ = 0;  // bytes already counted as progress
  std::string joined_;  // storage for continued lines
};

/// Whitespace-separated words of a line (views into it).
void splitWords(std::string_view line, std::vector<std::string_view>& words);

/// Strict parsing: the whole word must be a number. No exceptions; false on failure.
bool parseDouble(std::string_view word, double& value);
bool parseInt(std::string_view word, int64_t& value);

/// Parsing that throws IoError naming the file and line; `what` describes the field.
double finiteNumber(std::string_view word, const std::string& name, size_t line,
                    const char* what);
int64_t integer(std::string_view word, const std::string& name, size_t line, const char* what);

/// Shortest text that reads back as exactly the same double.
void appendDouble(std::string& out, double value);
/// "x y z" lines, then "k i0 .. ik-1" lines: the body shared by ASCII OFF and PLY.
void appendAsciiPointsAndFaces(const MeshData& data, std::string& out);

/// Checks that data is consistent (sizes, index ranges, finite values) before writing;
/// throws std::invalid_argument "<name>: <what>" (the caller's data is wrong, not the file).
void validate(const MeshData& data, const std::string& name);

/// Byte access for binary formats, independent of the host's byte order.
inline uint64_t loadUnsigned(const unsigned char* p, int size, bool bigEndian) {
  uint64_t v = 0;
  for (int i = 0; i < size; ++i) {
    int shift = 8 * (bigEndian ? size - 1 - i : i);
    v |= static_cast<uint64_t>(p[i]) << shift;
  }
  return v;
}
inline void storeLE(std::string& out, uint64_t v, int size) {
  for (int i = 0; i < size; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
inline void storeLE(std::string& out, double d) {
  uint64_t v;
  std::memcpy(&v, &d, 8);
  storeLE(out, v, 8);
}
inline void storeLE(std::string& out, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  storeLE(out, v, 4);
}

// Format readers and writers (one file each). Writers append to `out` and may be given
// already validated data; `name` is used in messages.
MeshData parseOff(std::string_view text, const std::string& name);
MeshData parsePly(std::string_view text, const std::string& name, Warnings& warn);
MeshData parseStl(std::string_view text, const std::string& name, Warnings& warn);
void formatObjTo(const MeshData& data, std::string& out);
void formatOff(const MeshData& data, std::string& out);
void formatPly(const MeshData& data, bool binary, std::string& out);
void formatStl(const MeshData& data, bool binary, std::string& out, Warnings& warn,
               const std::string& name);

}  // namespace lisse::io::detail
