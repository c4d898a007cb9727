// The memory limit: one atomic, the environment variable, and the share of physical memory.
#include "lisse/core/memory.hpp"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace lisse::core {
namespace {

constexpr int64_t kMax = std::numeric_limits<int64_t>::max();
std::atomic<int64_t> explicitLimit{0};

int64_t physicalMemory() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || size <= 0) return 0;
  return saturatingMul(pages, size);
}

}  // namespace

int64_t saturatingMul(int64_t a, int64_t b) {
  if (a <= 0 || b <= 0) return 0;
  return a > kMax / b ? kMax : a * b;
}

int64_t saturatingAdd(int64_t a, int64_t b) { return a > kMax - b ? kMax : a + b; }

int64_t defaultMemoryLimit() {
  const int64_t phys = physicalMemory();
  return phys > 0 ? phys / 10 * 8 : int64_t(8) << 30;
}

int64_t parseMemoryLimit(const std::string& text) {
  auto bad = [&]() -> int64_t {
    throw std::invalid_argument("LISSE_MEMORY_LIMIT: expected bytes (e.g. 2000000000, 512M, 4G) "
                                "or a share of physical memory (e.g. 50%), got '" + text + "'");
  };
  size_t i = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
  if (i == 0 || i > 18) return bad();
  const int64_t n = std::stoll(text.substr(0, i));
  std::string suffix = text.substr(i);
  for (char& c : suffix) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (suffix == "%") {
    if (n < 1 || n > 100) return bad();
    const int64_t phys = physicalMemory();
    return phys > 0 ? phys / 100 * n : defaultMemoryLimit();
  }
  int shift = 0;
  if (suffix == "" || suffix == "B") shift = 0;
  else if (suffix == "K" || suffix == "KB" || suffix == "KIB") shift = 10;
  else if (suffix == "M" || suffix == "MB" || suffix == "MIB") shift = 20;
  else if (suffix == "G" || suffix == "GB" || suffix == "GIB") shift = 30;
  else if (suffix == "T" || suffix == "TB" || suffix == "TIB") shift = 40;
  else return bad();
  if (n == 0) return bad();
  return saturatingMul(n, int64_t(1) << shift);
}

int64_t memoryLimit() {
  const int64_t set = explicitLimit.load(std::memory_order_relaxed);
  if (set > 0) return set;
  const char* env = std::getenv("LISSE_MEMORY_LIMIT");
  if (env && *env) return parseMemoryLimit(env);
  return defaultMemoryLimit();
}

void setMemoryLimit(int64_t bytes) {
  if (bytes < 0)
    throw std::invalid_argument("memory limit: expected bytes > 0 (or 0 for the default), got " +
                                std::to_string(bytes));
  explicitLimit.store(bytes, std::memory_order_relaxed);
}

std::string formatBytes(int64_t bytes) {
  char buf[48];
  if (bytes >= (int64_t(1) << 30))
    std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(bytes) / (1 << 30));
  else if (bytes >= (int64_t(1) << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  else
    std::snprintf(buf, sizeof buf, "%lld bytes", static_cast<long long>(bytes));
  return buf;
}

void checkMemory(int64_t bytes, const std::string& what, const std::string& hint, int64_t limit) {
  if (limit <= 0) limit = memoryLimit();
  if (bytes <= limit) return;
  throw MemoryLimitError(what + " needs about " + formatBytes(bytes) +
                             ", more than the memory limit of " + formatBytes(limit) + hint,
                         bytes, limit);
}

}  // namespace lisse::core
