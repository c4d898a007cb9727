// Object File Format (Geomview OFF): header, counts, vertex lines, face lines "k i0 .. ik-1".
#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io_common.hpp"

namespace lisse::io::detail {

MeshData parseOff(std::string_view text, const std::string& name) {
  LineReader reader(text);
  std::vector<std::string_view> words;
  // Next line with content ('#' comments stripped); false at the end of the file.
  auto nextWords = [&]() {
    std::string_view line;
    while (reader.next(line)) {
      size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      splitWords(line, words);
      if (!words.empty()) return true;
    }
    return false;
  };
  auto lastLine = [&]() { return std::max<size_t>(1, reader.physicalLines()); };

  if (!nextWords()) fail(name, lastLine(), "empty file (expected an 'OFF' header)");
  std::string_view header = words[0];
  // OFF, and its variants with per-vertex texture coordinates / colours / normals
  // ([ST][C][N]OFF): the extra per-vertex numbers are ignored. Not 4OFF (homogeneous x y z w:
  // read as x y z, every point off by its w) nor nOFF (a dimension before the counts, read as
  // the vertex count); and nothing else ending in OFF ("GARBAGEOFF" was read as OFF).
  {
    std::string_view h = header;
    for (std::string_view prefix : {"ST", "C", "N"})
      if (h.substr(0, prefix.size()) == prefix) h.remove_prefix(prefix.size());
    if (h == "4OFF" || h == "nOFF" || h == "4nOFF")
      fail(name, reader.lineNumber(), "'" + std::string(header) +
                                          "': homogeneous (4OFF) and n-dimensional (nOFF) "
                                          "vertices are not supported");
    if (h != "OFF")
      fail(name, reader.lineNumber(),
           "expected an 'OFF' header ([ST][C][N]OFF), got '" + std::string(header) + "'");
  }
  if (words.size() > 1 && words[1] == "BINARY")
    fail(name, reader.lineNumber(), "binary OFF is not supported");
  size_t first = 1;  // the counts may follow the header on the same line
  if (words.size() == 1) {
    if (!nextWords()) fail(name, lastLine(), "unexpected end of file: expected the counts line");
    first = 0;
  }
  if (words.size() - first < 2)
    fail(name, reader.lineNumber(), "expected the counts 'vertices faces [edges]'");
  int64_t nv = integer(words[first], name, reader.lineNumber(), "vertex count");
  int64_t nf = integer(words[first + 1], name, reader.lineNumber(), "face count");
  if (nv < 0 || nf < 0 || nv > INT32_MAX || nf > INT32_MAX)
    fail(name, reader.lineNumber(), "bad counts");
  // The counts are only a hint for reserving, capped by what the bytes left can hold (a vertex
  // line takes at least 6 bytes, "0 0 0\n", a face line at least 8): a header claiming
  // billions of vertices in a small file allocates nothing, and reading stops at the end of the
  // file with the usual message.
  const int64_t left = static_cast<int64_t>(text.size() - reader.offset());
  const int64_t vertexHint = std::min(nv, left / 6 + 1), faceHint = std::min(nf, left / 8 + 1);

  MeshData d;
  d.points.reserve(static_cast<size_t>(vertexHint) * 3);
  for (int64_t v = 0; v < nv; ++v) {
    if (!nextWords())
      fail(name, lastLine(), "unexpected end of file: expected " + std::to_string(nv) +
                                 " vertices, found " + std::to_string(v));
    if (words.size() < 3) fail(name, reader.lineNumber(), "vertex needs 3 coordinates");
    for (int k = 0; k < 3; ++k)
      d.points.push_back(finiteNumber(words[k], name, reader.lineNumber(), "vertex coordinate"));
  }
  d.faceSizes.reserve(static_cast<size_t>(faceHint));
  for (int64_t f = 0; f < nf; ++f) {
    if (!nextWords())
      fail(name, lastLine(), "unexpected end of file: expected " + std::to_string(nf) +
                                 " faces, found " + std::to_string(f));
    size_t line = reader.lineNumber();
    int64_t k = integer(words[0], name, line, "face size");
    if (k < 3) fail(name, line, "face with " + std::to_string(k) + " vertices (at least 3 needed)");
    // Numbers after the k indices are an optional colour, ignored.
    if (static_cast<int64_t>(words.size()) - 1 < k)
      fail(name, line, "face declares " + std::to_string(k) + " vertices but lists " +
                           std::to_string(words.size() - 1));
    for (int64_t i = 1; i <= k; ++i) {
      int64_t v = integer(words[i], name, line, "vertex index");
      if (v < 0 || v >= nv)
        fail(name, line, "vertex index " + std::to_string(v) + " out of range (the file has " +
                             std::to_string(nv) + " vertices)");
      d.faceVertices.push_back(static_cast<int32_t>(v));
    }
    d.faceSizes.push_back(static_cast<int32_t>(k));
  }
  // More after the declared faces means the counts are wrong (a face count of 5 for 6 faces read
  // 5 silently): refused, not guessed.
  if (nextWords())
    fail(name, reader.lineNumber(), "more data after the " + std::to_string(nv) +
                                        " vertices and " + std::to_string(nf) +
                                        " faces the header declares (wrong counts?)");
  return d;
}

void formatOff(const MeshData& d, std::string& out) {
  out += "OFF\n" + std::to_string(d.points.size() / 3) + ' ' +
         std::to_string(d.faceSizes.size()) + " 0\n";
  appendAsciiPointsAndFaces(d, out);
}

}  // namespace lisse::io::detail
