#pragma once
/// One memory policy for the whole library: a limit in bytes, set once, checked before every
/// allocation whose size comes from user input (refinement, tessellation, implicit grids, file
/// headers). A request estimated above the limit is refused up front with MemoryLimitError; the
/// limit is not a guarantee that smaller requests fit, only a guard against absurd ones.
///
/// The limit is, in order: the last setMemoryLimit(bytes) (> 0); else the environment variable
/// LISSE_MEMORY_LIMIT (bytes, or with a suffix K, M, G, T, or a percentage of physical memory
/// such as "50%"); else defaultMemoryLimit(). Thread-safe (an atomic).
#include <cstdint>
#include <stdexcept>
#include <string>

namespace lisse::core {

/// A request whose estimated size exceeds the memory limit. The message names what was asked,
/// the estimate and the limit. Derives from std::invalid_argument (the request is refused before
/// anything is allocated, as for any bad argument); Python sees lisse.MemoryLimitError, a
/// subclass of both MemoryError and ValueError.
class MemoryLimitError : public std::invalid_argument {
 public:
  MemoryLimitError(const std::string& message, int64_t estimate, int64_t limit)
      : std::invalid_argument(message), estimate_(estimate), limit_(limit) {}
  int64_t estimate() const { return estimate_; }
  int64_t limit() const { return limit_; }

 private:
  int64_t estimate_, limit_;
};

/// 80% of the machine's physical memory (8 GiB when it cannot be determined).
int64_t defaultMemoryLimit();
/// The limit in force (see the header comment for the order of sources).
int64_t memoryLimit();
/// Sets the limit in bytes; 0 restores the default (environment variable, else the share of
/// physical memory). Throws std::invalid_argument for a negative value.
void setMemoryLimit(int64_t bytes);
/// Parses a LISSE_MEMORY_LIMIT value ("2000000000", "512M", "4G", "50%"); throws
/// std::invalid_argument naming the variable for anything else.
int64_t parseMemoryLimit(const std::string& text);

/// "1.50 GiB", "12.0 MiB", "900 bytes".
std::string formatBytes(int64_t bytes);

/// Throws MemoryLimitError when `bytes` exceeds `limit` (0: memoryLimit()):
/// "<what> needs about <estimate>, more than the memory limit of <limit><hint>".
/// `hint` (may be empty) tells how to proceed, e.g. "; ask for fewer levels".
void checkMemory(int64_t bytes, const std::string& what, const std::string& hint = "",
                 int64_t limit = 0);

/// a * b, saturating at INT64_MAX for non-negative operands (sizes of requests that cannot
/// exist must not wrap into small ones).
int64_t saturatingMul(int64_t a, int64_t b);
int64_t saturatingAdd(int64_t a, int64_t b);

}  // namespace lisse::core
