// _lisse.io: lisse.read / lisse.write's C++ formats.
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "lisse/mesh/io.hpp"
#include "lisse/mesh/mesh.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;

void warnAll(const std::vector<std::string>& warnings) {
  if (warnings.empty()) return;
  auto warn = nb::module_::import_("warnings").attr("warn");
  for (const auto& w : warnings) {
    // Warnings quote file content, which may be any bytes.
    nb::object text = nb::steal(PyUnicode_DecodeUTF8(w.data(), static_cast<Py_ssize_t>(w.size()),
                                                     "backslashreplace"));
    warn(text, nb::handle(PyExc_UserWarning), 3);
  }
}

// A path as the file system's bytes: str (encoded as os.fsencode does, so names with
// undecodable bytes survive), bytes or os.PathLike. Raises TypeError naming the argument.
std::string fsPath(nb::handle path) {
  PyObject* fs = PyOS_FSPath(path.ptr());
  if (!fs) {
    PyErr_Clear();
    throw nb::type_error(("path: expected str, bytes or os.PathLike, got " +
                          std::string(nb::type_name(path.type()).c_str())).c_str());
  }
  PyObject* bytes = fs;
  if (!PyBytes_Check(fs)) {
    bytes = PyUnicode_EncodeFSDefault(fs);
    Py_DECREF(fs);
    if (!bytes) throw nb::python_error();
  }
  std::string s(PyBytes_AS_STRING(bytes), static_cast<size_t>(PyBytes_GET_SIZE(bytes)));
  Py_DECREF(bytes);
  if (s.find('\0') != std::string::npos) throw nb::value_error("path: contains a NUL byte");
  return s;
}

}  // namespace

void bindIo(nb::module_& root) {
  nb::module_ m = root.def_submodule("io", "Mesh files by extension (lisse/mesh/io.hpp)");
  m.def(
      "read",
      [](nb::handle pathArg, nb::handle callback) {
        const std::string path = fsPath(pathArg);
        std::vector<std::string> warnings;
        Mesh mesh;
        {
          InterruptScope interruptible;
          ProgressBinding progress(callback);
          nb::gil_scoped_release release;
          mesh = Mesh::fromData(io::readMesh(path, &warnings));
          progress.finish();
        }
        warnAll(warnings);
        return mesh;
      },
      "path"_a, nb::kw_only(), "progress"_a = nb::none(),
      "Reads a mesh by extension: .obj (with OpenSubdiv's `t` crease/corner/hole/option tags\n"
      "and vt UVs), .off, .ply (ASCII or binary), .stl (ASCII or binary; welded).\n"
      "Any connectivity OpenSubdiv takes is read as it is (see Mesh.non_manifold_edges).\n"
      "Raises OSError naming the file and line for unreadable or malformed files.");
  m.def(
      "write",
      [](nb::handle pathArg, const Mesh& mesh, bool binary) {
        const std::string path = fsPath(pathArg);
        std::vector<std::string> warnings;
        {
          InterruptScope interruptible;
          nb::gil_scoped_release release;
          io::writeMesh(path, mesh.toData(), binary, &warnings);
        }
        warnAll(warnings);
      },
      "path"_a, "mesh"_a, nb::kw_only(), "binary"_a = false,
      "Writes a mesh by extension (.obj keeps sharpness, corners, holes, options and UVs as\n"
      "tags). binary=True selects binary PLY/STL. Written through a temporary file renamed at\n"
      "the end, so a failed write leaves no partial file.");
}

}  // namespace lisse::py
