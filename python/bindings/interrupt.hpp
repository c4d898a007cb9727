#pragma once
// Ctrl-C during a long call. Python handles SIGINT only between bytecodes, so a call that has
// released the GIL would run to its end. While an InterruptScope is alive (made with the GIL
// held, around the gil_scoped_release), SIGINT instead requests a stop that the kernels poll
// (lisse/core/interrupt.hpp); their core::Interrupted reaches Python as KeyboardInterrupt
// (module.cpp's translator). Python's own handler is restored afterwards.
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
    previous_ = PyOS_setsig(SIGINT, [](int) { core::requestInterrupt(); });
    installed_ = true;
  }
  ~InterruptScope() {
    if (!installed_) return;
    PyOS_setsig(SIGINT, previous_);
    // Ctrl-C came after the kernel's last poll (the call completed, nothing was discarded):
    // hand it to Python as if it had arrived now, so it raises KeyboardInterrupt at the next
    // bytecode instead of being lost. When Interrupted is unwinding the call it is raised already.
    if (core::interruptRequested() && std::uncaught_exceptions() == 0) PyErr_SetInterrupt();
    // The request is handed over: a later call outside any scope must not see it and stop.
    core::clearInterrupt();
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
