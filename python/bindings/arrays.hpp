#pragma once
// numpy <-> std::vector at the binding boundary.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "lisse/core/sparse_matrix.hpp"

namespace lisse::py {

namespace nb = nanobind;

/// A new numpy array that owns the vector's buffer (moved, not copied). Returned as a Python
/// object so that no return-value policy of the caller (e.g. a property's reference_internal)
/// applies to it.
template <typename T>
nb::object owned(std::vector<T>&& values, std::initializer_list<size_t> shape) {
  auto* heap = new std::vector<T>(std::move(values));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, T>(heap->data(), shape.size(), shape.begin(), owner),
                  nb::rv_policy::take_ownership);
}

/// A read-only numpy view of storage owned by `owner` (a Python object that keeps it alive).
template <typename T>
nb::ndarray<nb::numpy, const T> view(const std::vector<T>& values,
                                     std::initializer_list<size_t> shape, nb::handle owner) {
  return nb::ndarray<nb::numpy, const T>(values.data(), shape.size(), shape.begin(), owner);
}

template <typename T>
using CArray = nb::ndarray<const T, nb::c_contig, nb::device::cpu>;

/// Copies a C-contiguous array into a vector.
template <typename T>
std::vector<T> toVector(const CArray<T>& a) {
  return std::vector<T>(a.data(), a.data() + a.size());
}

/// (indptr int64, indices int32, data float64, (rows, cols)): scipy.sparse.csr_matrix's pieces,
/// the arrays moved out of the matrix (pass a copy to keep it).
inline nb::tuple csr(core::SparseMatrix m) {
  const size_t rows = static_cast<size_t>(m.rows), cols = static_cast<size_t>(m.cols);
  const size_t nnz = m.columns.size();
  return nb::make_tuple(owned(std::move(m.rowOffsets), {rows + 1}),
                        owned(std::move(m.columns), {nnz}), owned(std::move(m.weights), {nnz}),
                        nb::make_tuple(rows, cols));
}

}  // namespace lisse::py
