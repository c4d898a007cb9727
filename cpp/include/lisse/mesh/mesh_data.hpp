#pragma once
/// MeshData: a polygon mesh and its subdivision tags exactly as a file or a caller states them
/// (creases as vertex pairs, holes as face indices). It is what readers return and writers take;
/// lisse::Mesh validates it and turns it into per-element arrays.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lisse/core/options.hpp"

namespace lisse {

struct MeshData {
  std::vector<double> points;         ///< #V by 3, row-major
  std::vector<int32_t> faceSizes;     ///< #F
  std::vector<int32_t> faceVertices;  ///< sum(faceSizes), 0-based, counter-clockwise

  std::vector<int32_t> creaseVertices;  ///< #C by 2: edge (a, b)
  std::vector<double> creaseSharpness;  ///< #C
  std::vector<int32_t> cornerVertices;  ///< #K
  std::vector<double> cornerSharpness;  ///< #K
  std::vector<int32_t> holeFaces;       ///< face indices
  MeshTags tags;

  /// Face-varying data (OBJ `vt`): uvValues #T by uvWidth; uvIndices one per face corner
  /// (sum(faceSizes)) or empty when the file has none.
  int uvWidth = 2;
  std::vector<double> uvValues;
  std::vector<int32_t> uvIndices;

  std::string source;  ///< where it came from (a file name), for error messages
  /// The file line of each crease pair and corner, when a reader knows it (else empty): a tag
  /// Mesh::fromData refuses (a pair that is no edge) is then an IoError naming file and line.
  std::vector<size_t> creaseLines, cornerLines;
};

}  // namespace lisse
