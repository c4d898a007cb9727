#pragma once
/// The library's one sparse-matrix type: the subdivision matrices of subdiv::Plan and of
/// schemes::Result, and OpenSubdiv's stencil tables, all in this CSR form.
#include <cstdint>
#include <vector>

namespace lisse::core {

/// A sparse matrix in CSR form: rows x cols; rowOffsets has rows + 1 entries (the first 0, the
/// last nonZeros()), row r's entries are columns / weights [rowOffsets[r], rowOffsets[r + 1]).
/// Column indices are int32 (vertex indices), offsets int64 (a matrix may hold more than 2^31
/// entries).
struct SparseMatrix {
  int64_t rows = 0, cols = 0;
  std::vector<int64_t> rowOffsets{0};
  std::vector<int32_t> columns;
  std::vector<double> weights;
  int64_t nonZeros() const { return static_cast<int64_t>(columns.size()); }
};

}  // namespace lisse::core
