// Transparent huge pages for large arrays filled right after they are made (private to the
// library: the limit tessellation and the parametric-surface tessellators use it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lisse::core {

/// Asks the kernel (Linux; elsewhere a no-op) to back the whole 2 MB pages of [p, p + bytes)
/// with transparent huge pages, for large stores filled and read at random right after: a 4 KB
/// page costs a fault and a TLB entry each (a 30 MB store has 7,500; beyond the TLB, so nearly
/// every random read also walked the page table, and the faults were a quarter of a large
/// tessellation's time). Only a hint: the memory and its contents are unchanged, and regions
/// under 4 MB are left alone.
void preferHugePages(const void* p, size_t bytes);

/// v.resize(n), its memory first offered huge pages.
template <class Vector>
void resizeLarge(Vector& v, size_t n) {
  v.reserve(n);
  preferHugePages(v.data(), n * sizeof(typename Vector::value_type));
  v.resize(n);
}

/// Sets the size of an empty v to n without value-initialising its elements (their values are
/// indeterminate until written): for output arrays that the caller then fills completely, where
/// std::vector's resize would first write zeros over all of it - a pass over fresh memory that
/// was a tenth of a large tessellation's time. With libstdc++ the vector's end is set directly
/// (as folly's resizeWithoutInitialization does); elsewhere it is v.resize(n). Huge pages are
/// offered as by resizeLarge.
void resizeUninitialised(std::vector<int32_t>& v, size_t n);
void resizeUninitialised(std::vector<double>& v, size_t n);

/// v.assign(n, value), its memory first offered huge pages.
template <class Vector>
void assignLarge(Vector& v, size_t n, const typename Vector::value_type& value) {
  v.clear();
  v.reserve(n);
  preferHugePages(v.data(), n * sizeof(typename Vector::value_type));
  v.assign(n, value);
}

}  // namespace lisse::core
