#pragma once
// Shared body of the mesh-reader fuzz targets: parse the bytes, check what was read, build a Mesh
// from it (half-edges, validation), and accept only lisse's own errors. Anything else -- a
// crash, a sanitizer report, another exception type, an allocation beyond libFuzzer's
// -malloc_limit_mb, a broken invariant -- is a finding.
//
// Invariants of a successful read (every reader promises them; a violation aborts):
//  - the data passes the writers' own check (io::detail::validate): points a multiple of 3 and
//    finite, faces of at least 3 corners summing to faceVertices, every vertex / uv / crease /
//    corner / hole index in range, finite sharpness and uv values; sharpness >= 0;
//  - what lisse writes from it, lisse reads back as the same data (the `roundTrip` the target
//    gives: the format's writer then its reader; STL compares triangle soups, as it welds).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "../cpp/src/mesh/io_common.hpp"
#include "lisse/core/errors.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/mesh/mesh.hpp"

namespace lisse::fuzz {

// Well below libFuzzer's -malloc_limit_mb (2048 by default): the readers must refuse before.
inline void limitMemory() {
  static const bool once = [] {
    core::setMemoryLimit(int64_t(1) << 30);
    return true;
  }();
  (void)once;
}

[[noreturn]] inline void violated(const std::string& what) {
  std::fprintf(stderr, "invariant violated: %s\n", what.c_str());
  std::abort();
}

inline void checkRead(const MeshData& d) {
  try {
    io::detail::validate(d, "read data");
  } catch (const std::invalid_argument& e) {
    violated(std::string("a successful read gave data the writers refuse: ") + e.what());
  }
  for (double s : d.creaseSharpness)
    if (!(s >= 0)) violated("negative crease sharpness");
  for (double s : d.cornerSharpness)
    if (!(s >= 0)) violated("negative corner sharpness");
}

/// Same geometry, faces and tags (the source name aside).
inline bool sameData(const MeshData& a, const MeshData& b) {
  const MeshTags &s = a.tags, &t = b.tags;
  return a.points == b.points && a.faceSizes == b.faceSizes && a.faceVertices == b.faceVertices &&
         a.creaseVertices == b.creaseVertices && a.creaseSharpness == b.creaseSharpness &&
         a.cornerVertices == b.cornerVertices && a.cornerSharpness == b.cornerSharpness &&
         a.holeFaces == b.holeFaces && a.uvWidth == b.uvWidth && a.uvValues == b.uvValues &&
         a.uvIndices == b.uvIndices && s.boundary == t.boundary &&
         s.fvarBoundary == t.fvarBoundary && s.creaseMethod == t.creaseMethod &&
         s.triangleRule == t.triangleRule && s.unknown == t.unknown;
}

/// Reads `text`, checks the invariants, writes and reads back (roundTrip(d) returns the data
/// read from what was written; it may throw std::invalid_argument for data the format cannot
/// hold, e.g. doubles beyond binary STL's floats), then builds the Mesh.
template <typename Parse, typename RoundTrip>
int runMeshTarget(const uint8_t* data, size_t size, Parse parse, RoundTrip roundTrip) {
  limitMemory();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  MeshData d;
  try {
    d = parse(text);
  } catch (const IoError&) {
    return 0;
  } catch (const std::invalid_argument&) {  // MemoryLimitError
    return 0;
  }
  checkRead(d);
  try {
    roundTrip(d);
  } catch (const IoError& e) {
    violated(std::string("what lisse wrote, lisse did not read back: ") + e.what());
  } catch (const std::invalid_argument&) {  // the format cannot spell it (documented refusals)
  }
  try {
    Mesh m = Mesh::fromData(std::move(d));
    (void)m.numFaces();
  } catch (const std::invalid_argument&) {  // TopologyError, MemoryLimitError, bad data
  } catch (const IoError&) {  // a crease or corner tag the mesh refuses, with its file line
  }
  return 0;
}

/// The round trip of the formats that keep everything they read (OBJ, OFF, PLY).
template <typename Format, typename Parse>
void exactRoundTrip(const MeshData& d, Format format, Parse parse, const char* what) {
  std::string out;
  format(d, out);
  if (!sameData(d, parse(out)))
    violated(std::string(what) + ": the data read back differs from the data written");
}

}  // namespace lisse::fuzz
