#pragma once
/// Stopping long calls: a process-wide stop request that the kernels poll between blocks of work
/// (every parallel block of subdivision and the schemes, every level). Requesting is an atomic
/// store, safe from a signal handler: the Python bindings turn SIGINT (Ctrl-C) during a call into
/// a request, and the Interrupted the kernel then throws into KeyboardInterrupt. Nothing is
/// half-written: the call unwinds and its outputs are discarded.
#include <atomic>
#include <stdexcept>

namespace lisse::core {

/// Thrown by pollInterrupt() once a stop was requested.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

namespace detail {
inline std::atomic<bool>& stopFlag() {
  static std::atomic<bool> flag{false};
  return flag;
}
}  // namespace detail

/// Asks the running calls to stop (async-signal-safe).
inline void requestInterrupt() noexcept { detail::stopFlag().store(true, std::memory_order_relaxed); }
/// Forgets a request (before a new call starts).
inline void clearInterrupt() noexcept { detail::stopFlag().store(false, std::memory_order_relaxed); }
inline bool interruptRequested() noexcept {
  return detail::stopFlag().load(std::memory_order_relaxed);
}
/// Throws Interrupted when a stop was requested; one relaxed atomic load otherwise.
inline void pollInterrupt() {
  if (interruptRequested()) throw Interrupted();
}

}  // namespace lisse::core
