// lisse._lisse: the compiled core. The Python package `lisse` re-exports it with docs.
#include <nanobind/nanobind.h>

#include <nanobind/stl/string.h>

#include <cstring>
#include <new>
#include <stdexcept>

#include "interrupt.hpp"
#include "lisse/core/errors.hpp"
#include "lisse/core/memory.hpp"

namespace nb = nanobind;

namespace lisse::py {
// Raises `type` with a message decoded as UTF-8 with backslashreplace (never fails to decode).
void setError(PyObject* type, const char* what) {
  PyObject* msg = PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)),
                                       "backslashreplace");
  if (!msg) {
    PyErr_Clear();
    msg = PyUnicode_FromString("(message not decodable)");
  }
  PyErr_SetObject(type, msg);
  Py_XDECREF(msg);
}
void bindMesh(nb::module_& m);
void bindIo(nb::module_& m);
void bindSubdiv(nb::module_& m);
void bindSchemes(nb::module_& m);
void bindLimit(nb::module_& m);
void bindCurves(nb::module_& m);
void bindImplicit(nb::module_& m);
void bindSurfaces(nb::module_& m);
}  // namespace lisse::py

NB_MODULE(_lisse, m) {
  m.doc() = "lisse core (C++): one submodule per layer, _lisse.<layer>";
  static nb::exception<lisse::TopologyError> topologyError(m, "TopologyError", PyExc_ValueError);
  topologyError.doc() =
      "The connectivity cannot be held by a half-edge structure (asked of a non-manifold Mesh) "
      "or accepted by a scheme; the message names the first offending edge, vertex or face. A "
      "subclass of ValueError.";
  // A refused request is both a MemoryError (what it is about) and a ValueError (an argument
  // was too big, nothing was allocated); nb::exception takes one base, so the type is made here.
  static PyObject* memoryLimitError = [] {
    PyObject* bases = PyTuple_Pack(2, PyExc_MemoryError, PyExc_ValueError);
    PyObject* type = PyErr_NewExceptionWithDoc(
        "lisse.MemoryLimitError",
        "A request whose estimated memory exceeds lisse's memory limit "
        "(lisse.set_memory_limit, LISSE_MEMORY_LIMIT); refused before anything is allocated. "
        "A subclass of MemoryError and ValueError; .args[0] names the estimate and the limit.",
        bases, nullptr);
    Py_DECREF(bases);
    return type;
  }();
  m.attr("MemoryLimitError") = nb::handle(memoryLimitError);
  static PyObject* topologyType = topologyError.ptr();
  // One translator for every C++ exception (registered last, so tried first). Messages quote
  // file lines and expressions, which may hold any bytes: they are decoded with
  // backslashreplace, so an undecodable byte never replaces the real error (file, line, column).
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const lisse::core::Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    } catch (const lisse::core::MemoryLimitError& e) {
      lisse::py::setError(memoryLimitError, e.what());
    } catch (const lisse::TopologyError& e) {
      lisse::py::setError(topologyType, e.what());
    } catch (const lisse::IoError& e) {
      lisse::py::setError(PyExc_OSError, e.what());
    } catch (const std::bad_alloc&) {
      // A MemoryError still (not MemoryLimitError, which refuses a request before it starts:
      // this one was not foreseen), in words that say what to do; what() is "std::bad_alloc"
      lisse::py::setError(PyExc_MemoryError,
                          "std::bad_alloc: out of memory (an allocation the memory limit allowed "
                          "but the system refused); ask for less, or lower the limit "
                          "(lisse.set_memory_limit, LISSE_MEMORY_LIMIT) so that such requests are "
                          "refused before they start");
    } catch (const std::out_of_range& e) {
      lisse::py::setError(PyExc_IndexError, e.what());
    } catch (const std::overflow_error& e) {
      lisse::py::setError(PyExc_OverflowError, e.what());
    } catch (const std::logic_error& e) {  // invalid_argument, domain_error, length_error
      lisse::py::setError(PyExc_ValueError, e.what());
    } catch (const std::range_error& e) {
      lisse::py::setError(PyExc_ValueError, e.what());
    } catch (const std::exception& e) {
      lisse::py::setError(PyExc_RuntimeError, e.what());
    }
  });
  lisse::py::InterruptScope::mainThread() = PyThread_get_thread_ident();
  // One convention: every binding lives in its layer's submodule, _lisse.<layer> (core, mesh,
  // io, subdiv, schemes, limit, curves, surfaces, implicit), and takes keyword arguments beyond
  // its first one or two arrays. Only the exception types sit at the top.
  nb::module_ core = m.def_submodule("core", "Memory policy (lisse/core/memory.hpp)");
  core.def("set_memory_limit", &lisse::core::setMemoryLimit, nb::arg("bytes"));
  core.def("get_memory_limit", &lisse::core::memoryLimit);
  core.def("default_memory_limit", &lisse::core::defaultMemoryLimit);
  core.def("check_memory", [](int64_t bytes, const std::string& what, const std::string& hint,
                              int64_t limit) { lisse::core::checkMemory(bytes, what, hint, limit); },
           nb::arg("bytes"), nb::kw_only(), nb::arg("what"), nb::arg("hint") = "",
           nb::arg("limit") = 0);
  lisse::py::bindMesh(m);
  lisse::py::bindIo(m);
#ifdef LISSE_BIND_SUBDIV
  lisse::py::bindSubdiv(m);
#endif
#ifdef LISSE_BIND_SCHEMES
  lisse::py::bindSchemes(m);
#endif
#ifdef LISSE_BIND_LIMIT
  lisse::py::bindLimit(m);
#endif
#ifdef LISSE_BIND_CURVES
  lisse::py::bindCurves(m);
#endif
#ifdef LISSE_BIND_SURFACES
  lisse::py::bindSurfaces(m);
#endif
#ifdef LISSE_BIND_IMPLICIT
  lisse::py::bindImplicit(m);
#endif
}
