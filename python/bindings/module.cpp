// lisse._lisse: the compiled core. The Python package `lisse` re-exports it with docs.
#include <nanobind/nanobind.h>

#include "lisse/core/errors.hpp"

namespace nb = nanobind;

namespace lisse::py {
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
  m.doc() = "lisse core (C++): meshes, files, subdivision";
  static nb::exception<lisse::TopologyError> topologyError(m, "TopologyError", PyExc_ValueError);
  topologyError.doc() =
      "The connectivity cannot be held by a half-edge mesh or accepted by a scheme; the message "
      "names the first offending edge, vertex or face. A subclass of ValueError.";
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const lisse::IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });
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
