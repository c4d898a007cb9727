// Transparent huge pages for large arrays filled right after they are made (private to the
// library: the limit tessellation and the parametric-surface tessellators use it).
#pragma once

#include <cstddef>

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

/// v.assign(n, value), its memory first offered huge pages.
template <class Vector>
void assignLarge(Vector& v, size_t n, const typename Vector::value_type& value) {
  v.clear();
  v.reserve(n);
  preferHugePages(v.data(), n * sizeof(typename Vector::value_type));
  v.assign(n, value);
}

}  // namespace lisse::core
