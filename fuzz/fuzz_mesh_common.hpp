#pragma once
// Shared body of the mesh-reader fuzz targets: parse the bytes, build a Mesh from what was read
// (half-edges, validation), and accept only lisse's own errors. Anything else -- a crash, a
// sanitizer report, another exception type, an allocation beyond libFuzzer's -malloc_limit_mb
// -- is a finding.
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

template <typename Parse>
int runMeshTarget(const uint8_t* data, size_t size, Parse parse) {
  limitMemory();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    MeshData d = parse(text);
    Mesh m = Mesh::fromData(std::move(d));
    (void)m.numFaces();
  } catch (const IoError&) {
  } catch (const std::invalid_argument&) {  // TopologyError, MemoryLimitError, bad data
  }
  return 0;
}

}  // namespace lisse::fuzz
