#include "core/huge_pages.hpp"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace lisse::core {
namespace {

#if defined(__GLIBCXX__) && !defined(_GLIBCXX_DEBUG)
// libstdc++'s vector derives (protected) from _Vector_base, whose _M_impl holds the start, end
// and capacity pointers; a class derived from the vector may convert a vector to that base.
template <class T>
struct VectorEnd : std::vector<T> {
  static void set(std::vector<T>& v, size_t n) {
    std::_Vector_base<T, std::allocator<T>>& base = v;
    base._M_impl._M_finish = base._M_impl._M_start + n;
  }
};
#endif

template <class T>
void resizeWithoutZeros(std::vector<T>& v, size_t n) {
  static_assert(std::is_trivially_default_constructible_v<T> && std::is_trivially_destructible_v<T>);
  if (!v.empty()) throw std::logic_error("resizeUninitialised: the vector is not empty");
  v.reserve(n);
  preferHugePages(v.data(), n * sizeof(T));
#if defined(__GLIBCXX__) && !defined(_GLIBCXX_DEBUG)
  VectorEnd<T>::set(v, n);
#else
  v.resize(n);
#endif
}

}  // namespace

void resizeUninitialised(std::vector<int32_t>& v, size_t n) { resizeWithoutZeros(v, n); }
void resizeUninitialised(std::vector<double>& v, size_t n) { resizeWithoutZeros(v, n); }

void preferHugePages(const void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(1) << 21;
  if (!p || bytes < 2 * kHuge) return;
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // a hint: errors ignored
#else
  (void)p, (void)bytes;
#endif
}

}  // namespace lisse::core
