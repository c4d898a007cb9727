#pragma once
// Ctrl-C during a long call. Python handles SIGINT only between bytecodes, so a call that has
// released the GIL would run to its end. While an InterruptScope is alive (made with the GIL
// held, around the gil_scoped_release), SIGINT instead requests a stop that the kernels poll
// (lisse/core/interrupt.hpp); their core::Interrupted reaches Python as KeyboardInterrupt
// (module.cpp's translator). Python's own handler is restored afterwards. SIGINT ignored
// (SIG_IGN) is left alone.
#include <Python.h>

#include <csignal>
#include <exception>

#include "lisse/core/interrupt.hpp"

namespace lisse::py {

class InterruptScope {
 public:
  InterruptScope() {
    core::clearInterrupt();
    // Only the main thread's calls: Python delivers SIGINT there, and a worker thread's call
    // must not take Ctrl-C away from the main thread.
    if (PyThread_get_thread_ident() != mainThread()) return;
    // A program that ignores Ctrl-C (signal.signal(SIGINT, SIG_IGN)) keeps ignoring it: a
    // handler of ours would have stopped the call with KeyboardInterrupt.
    if (PyOS_getsig(SIGINT) == SIG_IGN) return;
    previous_ = PyOS_setsig(SIGINT, [](int) { core::requestInterrupt(); });
    installed_ = true;
  }
  ~InterruptScope() noexcept(false) {
    if (!installed_) return;
    PyOS_setsig(SIGINT, previous_);
    const bool late = core::interruptRequested() && std::uncaught_exceptions() == 0;
    // The request is handed over: a later call outside any scope must not see it and stop.
    core::clearInterrupt();
    // Ctrl-C came after the kernel's last poll: the call ends with KeyboardInterrupt (its
    // result discarded) as if the kernel had polled once more. (Handed to Python instead, by
    // PyErr_SetInterrupt, it was raised at whatever bytecode ran next, and one raised inside a
    // finaliser is printed and dropped.) When Interrupted is unwinding the call it is raised
    // already.
    if (late) throw core::Interrupted();
  }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  /// The thread that imported the module (the main thread); set once in module.cpp.
  static unsigned long& mainThread() {
    static unsigned long id = 0;
    return id;
  }

 private:
  PyOS_sighandler_t previous_ = nullptr;
  bool installed_ = false;
};

}  // namespace lisse::py
