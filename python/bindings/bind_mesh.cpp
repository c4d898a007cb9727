// _lisse.mesh: lisse.Mesh -- construction from numpy (the argument forms are normalised by
// lisse._validate.mesh_arrays), zero-copy read-only views of its arrays, topology queries --
// and the soup welder.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <typeinfo>

#include "arrays.hpp"
#include "interrupt.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/core/options.hpp"
#include "lisse/mesh/crease_angle.hpp"
#include "lisse/mesh/crease_chains.hpp"
#include "lisse/mesh/manifold.hpp"
#include "lisse/mesh/split_non_manifold.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/mesh/weld.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;

size_t n(int64_t v) { return static_cast<size_t>(v); }

// (F, k) when every face has k corners, else flat (sum(face_sizes),): the shape users expect
// for triangle and quad meshes, without padding ragged ones.
template <typename T>
nb::object perCorner(const Mesh& m, std::vector<T>&& values) {
  const auto& sizes = m.faceSizes();
  const bool uniform =
      !sizes.empty() && std::all_of(sizes.begin(), sizes.end(), [&](int32_t k) { return k == sizes[0]; });
  if (uniform) return owned(std::move(values), {sizes.size(), n(sizes[0])});
  const size_t count = values.size();
  return owned(std::move(values), {count});
}

// A tag setter's value: None or a str (any other type met nanobind's raw "incompatible
// function arguments"); the parse functions name an unknown word and list the accepted ones.
std::optional<std::string> tagWord(nb::handle value, const char* name) {
  if (value.is_none()) return std::nullopt;
  if (!nb::isinstance<nb::str>(value))
    throw nb::type_error((std::string(name) + ": expected a word (str) or None, got " +
                          nb::type_name(value.type()).c_str()).c_str());
  try {
    return nb::cast<std::string>(value);
  } catch (const std::bad_cast&) {  // a lone surrogate ("\udcff") has no UTF-8: std::bad_cast
    PyErr_Clear();
    throw std::invalid_argument(std::string(name) + ": unknown value (text that is not UTF-8)");
  }
}

template <typename Enum>
std::optional<std::string> word(const std::optional<Enum>& v) {
  if (!v) return std::nullopt;
  return toString(*v);
}

// toVector in blocks, polling Ctrl-C: copying the arrays of tens of millions of faces takes
// most of a second.
template <class T>
std::vector<T> copyPolling(const CArray<T>& a) {
  constexpr size_t block = size_t(1) << 22;
  std::vector<T> out;
  out.reserve(a.size());
  for (size_t i = 0; i < a.size(); i += block) {
    core::pollInterrupt();
    out.insert(out.end(), a.data() + i, a.data() + std::min(a.size(), i + block));
  }
  return out;
}

Mesh construct(nb::handle points, nb::handle faces, nb::handle faceSizes, nb::handle faceVertices) {
  nb::tuple arrays = nb::borrow<nb::tuple>(nb::module_::import_("lisse._validate")
                         .attr("mesh_arrays")(points, faces, faceSizes, faceVertices));
  auto p = nb::cast<CArray<double>>(arrays[0]);
  auto s = nb::cast<CArray<int32_t>>(arrays[1]);
  auto v = nb::cast<CArray<int32_t>>(arrays[2]);
  InterruptScope interruptible;  // numbering the edges of millions of faces takes seconds
  nb::gil_scoped_release release;
  return Mesh(copyPolling(p), copyPolling(s), copyPolling(v));
}

// Pickle state: the arrays of the public constructor plus what a Mesh carries beyond them,
// including its edge numbering (kernel outputs keep the kernel's), so a restored mesh is equal
// array for array. Restoring validates like the constructor does.
nb::tuple stateOf(const Mesh& m) {
  const MeshTags& t = m.tags();
  const auto& fv = m.faceVarying();
  nb::object uv = nb::none(), uvIndices = nb::none();
  if (fv) {
    uv = owned(std::vector<double>(fv->values), {fv->values.size() / fv->width, n(fv->width)});
    uvIndices = owned(std::vector<int32_t>(fv->indices), {fv->indices.size()});
  }
  return nb::make_tuple(
      owned(std::vector<double>(m.points()), {n(m.numVertices()), 3}),
      owned(std::vector<int32_t>(m.faceSizes()), {n(m.numFaces())}),
      owned(std::vector<int32_t>(m.faceVertices()), {n(m.numCorners())}),
      owned(std::vector<int32_t>(m.edgeVertices()), {n(m.numEdges()), 2}),
      owned(std::vector<int32_t>(m.faceEdges()), {n(m.numCorners())}),
      owned(std::vector<double>(m.edgeSharpness()), {n(m.numEdges())}),
      owned(std::vector<double>(m.vertexSharpness()), {n(m.numVertices())}),
      owned(std::vector<uint8_t>(m.holes()), {n(m.numFaces())}),
      nb::make_tuple(word(t.boundary), word(t.fvarBoundary), word(t.creaseMethod),
                     word(t.triangleRule), t.unknown, t.scheme),
      uv, uvIndices);
}

Mesh fromStateChecked(const nb::tuple& state);

// A state whose items are not of the pickled types (a hand-made or corrupted pickle) was
// RuntimeError "std::bad_cast"; now ValueError in lisse's words.
Mesh fromState(const nb::tuple& state) {
  try {
    return fromStateChecked(state);
  } catch (const std::bad_cast&) {
    PyErr_Clear();
    throw std::invalid_argument("Mesh state: an item is not of the type Mesh.__getstate__ gives "
                                "(arrays of points, sizes, indices, sharpness, holes; a tuple "
                                "of tag words)");
  }
}

Mesh fromStateChecked(const nb::tuple& state) {
  if (state.size() != 11) throw std::invalid_argument("Mesh state: expected 11 items");
  Mesh m = construct(state[0], nb::none(), state[1], state[2]);
  auto edges = nb::cast<CArray<int32_t>>(state[3]);
  auto faceEdges = nb::cast<CArray<int32_t>>(state[4]);
  if (!std::equal(edges.data(), edges.data() + edges.size(), m.edgeVertices().begin(),
                  m.edgeVertices().end()) ||
      !std::equal(faceEdges.data(), faceEdges.data() + faceEdges.size(), m.faceEdges().begin(),
                  m.faceEdges().end()))
    m.adoptEdgeNumbering(toVector(edges), toVector(faceEdges));
  m.setAllEdgeSharpness(toVector(nb::cast<CArray<double>>(state[5])));
  m.setAllVertexSharpness(toVector(nb::cast<CArray<double>>(state[6])));
  m.setAllHoles(toVector(nb::cast<CArray<uint8_t>>(state[7])));
  nb::tuple tags = nb::borrow<nb::tuple>(state[8]);
  auto opt = [&](size_t i) { return nb::cast<std::optional<std::string>>(tags[i]); };
  if (auto w = opt(0)) m.tags().boundary = parseBoundary(*w);
  if (auto w = opt(1)) m.tags().fvarBoundary = parseFVarLinear(*w);
  if (auto w = opt(2)) m.tags().creaseMethod = parseCreaseMethod(*w);
  if (auto w = opt(3)) m.tags().triangleRule = parseTriangleRule(*w);
  m.tags().unknown = nb::cast<std::vector<std::string>>(tags[4]);
  if (auto w = opt(5)) m.tags().scheme = parseSchemeTag(*w);
  if (!state[9].is_none()) {
    auto values = nb::cast<CArray<double>>(state[9]);
    FaceVarying fv;
    fv.width = static_cast<int>(values.shape(1));
    fv.values = toVector(values);
    fv.indices = toVector(nb::cast<CArray<int32_t>>(state[10]));
    m.setFaceVarying(std::move(fv));
  }
  return m;
}

}  // namespace

void bindMesh(nb::module_& root) {
  nb::module_ m = root.def_submodule("mesh", "The Mesh and the soup welder (lisse/mesh/)");
  m.def(
      "weld",
      [](CArray<double> corners, double tolerance) {
        WeldResult r;
        {
          InterruptScope interruptible;  // Ctrl-C: welding millions of corners takes seconds
          nb::gil_scoped_release release;
          std::vector<double> c = copyPolling(corners);
          r = weldCorners(c, tolerance);
        }
        const size_t nv = r.points.size() / 3, nc = r.faceVertices.size();
        return nb::make_tuple(owned(std::move(r.points), {nv, 3}),
                              owned(std::move(r.faceVertices), {nc}));
      },
      "corners"_a, nb::kw_only(), "tolerance"_a,
      "Corners (C, 3) welded within tolerance -> (points (V, 3), face_vertices (C,)).");
  nb::class_<Mesh> cls(m, "Mesh",
      "A polygon mesh on half-edges, with crease sharpness per edge, corner sharpness per vertex,\n"
      "hole flags per face, subdivision options from a file's tags and optional UVs.\n\n"
      "Mesh(points, faces) with points (V, 3) float and faces an (F, k) int array or a ragged\n"
      "sequence of index sequences; or Mesh(points, face_sizes=(F,), face_vertices=(sum,)).\n\n"
      ">>> m = lisse.Mesh([[0,0,0],[1,0,0],[1,1,0],[0,1,0]], [[0,1,2,3]])\n"
      ">>> m.n_faces, m.n_edges, m.is_closed\n(1, 4, False)");
  cls.def("__init__",
          [](Mesh* self, nb::handle points, nb::handle faces, nb::handle faceSizes,
             nb::handle faceVertices) {
            new (self) Mesh(construct(points, faces, faceSizes, faceVertices));
          },
          "points"_a.none(), "faces"_a = nb::none(), nb::kw_only(), "face_sizes"_a = nb::none(),
          "face_vertices"_a = nb::none(),
          "Validates everything: finite points, indices in range, faces of >= 3 vertices.\n"
          "Any connectivity OpenSubdiv accepts is held (edges in three or more faces,\n"
          "inconsistent orientation, several fans at a vertex, faces repeating a vertex), with\n"
          "its edges numbered as OpenSubdiv numbers them; the half-edge views raise\n"
          "lisse.TopologyError naming the offending face, edge or vertex when asked for.");
  cls.def("copy", [](const Mesh& self) { return Mesh(self); }, "A deep copy.");
  cls.def("__copy__", [](const Mesh& self) { return Mesh(self); });
  cls.def("__deepcopy__", [](const Mesh& self, nb::handle) { return Mesh(self); }, "memo"_a);
  cls.def("__getstate__", &stateOf);
  cls.def("__setstate__", [](Mesh* self, const nb::tuple& state) { new (self) Mesh(fromState(state)); });

  cls.def_prop_ro("n_vertices", &Mesh::numVertices);
  cls.def_prop_ro("n_faces", &Mesh::numFaces);
  cls.def_prop_ro("n_edges", &Mesh::numEdges);
  cls.def_prop_ro("n_halfedges", [](const Mesh& self) { return 2 * self.numEdges(); });

  cls.def_prop_rw(
      "points",
      [](nb::handle_t<Mesh> h) {
        const Mesh& self = nb::cast<const Mesh&>(h);
        return view(self.points(), {n(self.numVertices()), 3}, h);
      },
      [](Mesh& self, nb::handle value) {
        auto a = nb::cast<CArray<double>>(
            nb::module_::import_("lisse._validate").attr("points_array")(value, self.numVertices()));
        self.setPoints(toVector(a));
      },
      nb::for_setter(nb::arg("value").none()),  // (None: lisse's words, not nanobind's)
      "(V, 3) float64, read-only view; assign a new (V, 3) array to move the points.");
  cls.def_prop_ro("face_sizes", [](nb::handle_t<Mesh> h) {
    const Mesh& self = nb::cast<const Mesh&>(h);
    return view(self.faceSizes(), {n(self.numFaces())}, h);
  }, "(F,) int32: corners per face.");
  cls.def_prop_ro("face_offsets", [](nb::handle_t<Mesh> h) {
    const Mesh& self = nb::cast<const Mesh&>(h);
    return view(self.faceOffsets(), {n(self.numFaces()) + 1}, h);
  }, "(F+1,) int32: face f's corners are face_vertices[face_offsets[f]:face_offsets[f+1]].");
  cls.def_prop_ro("face_vertices", [](nb::handle_t<Mesh> h) {
    const Mesh& self = nb::cast<const Mesh&>(h);
    return view(self.faceVertices(), {n(self.numCorners())}, h);
  }, "(sum(face_sizes),) int32: the faces' vertices, face after face (CSR).");
  cls.def_prop_ro("faces", [](const Mesh& self) {
    return perCorner(self, std::vector<int32_t>(self.faceVertices()));
  }, "(F, k) int32 when all faces have k corners, else the flat face_vertices.");
  cls.def_prop_ro("edges", [](nb::handle_t<Mesh> h) {
    const Mesh& self = nb::cast<const Mesh&>(h);
    return view(self.edgeVertices(), {n(self.numEdges()), 2}, h);
  }, "(E, 2) int32: the edges' end vertices, aligned with edge_sharpness.");
  cls.def_prop_ro("face_edges", [](const Mesh& self) {
    return perCorner(self, std::vector<int32_t>(self.faceEdges()));
  }, "Per corner: the edge from that corner to the next (shaped as `faces`).");

  cls.def_prop_rw(
      "edge_sharpness",
      [](nb::handle_t<Mesh> h) {
        const Mesh& self = nb::cast<const Mesh&>(h);
        return view(self.edgeSharpness(), {n(self.numEdges())}, h);
      },
      [](Mesh& self, nb::handle value) {
        self.setAllEdgeSharpness(nb::cast<std::vector<double>>(
            nb::module_::import_("lisse._validate").attr("float_vector")(value, self.numEdges(), "edge_sharpness")));
      },
      nb::for_setter(nb::arg("value").none()),  // (None: lisse's words, not nanobind's)
      "(E,) float64 crease sharpness per edge (0 smooth, >= 10 infinitely sharp).");
  cls.def(
      "set_edge_sharpness",
      [](Mesh& self, nb::handle edges, nb::handle values) {
        nb::tuple t = nb::borrow<nb::tuple>(nb::module_::import_("lisse._validate").attr("edge_values")(edges, values));
        auto e = nb::cast<CArray<int32_t>>(t[0]);
        auto v = nb::cast<CArray<double>>(t[1]);
        for (size_t i = 0; i < v.shape(0); ++i)
          self.setEdgeSharpness(e.data()[2 * i], e.data()[2 * i + 1], v.data()[i]);
      },
      "edges"_a.none(), "values"_a.none(),
      "Sets the sharpness of edges given by vertex pairs (K, 2); values (K,) or one number.\n"
      "A pair that is not an edge raises ValueError naming it.");
  cls.def_prop_rw(
      "vertex_sharpness",
      [](nb::handle_t<Mesh> h) {
        const Mesh& self = nb::cast<const Mesh&>(h);
        return view(self.vertexSharpness(), {n(self.numVertices())}, h);
      },
      [](Mesh& self, nb::handle value) {
        self.setAllVertexSharpness(nb::cast<std::vector<double>>(
            nb::module_::import_("lisse._validate").attr("float_vector")(value, self.numVertices(), "vertex_sharpness")));
      },
      nb::for_setter(nb::arg("value").none()),  // (None: lisse's words, not nanobind's)
      "(V,) float64 corner sharpness per vertex.");
  cls.def(
      "set_vertex_sharpness",
      [](Mesh& self, nb::handle vertices, nb::handle values) {
        nb::tuple t = nb::borrow<nb::tuple>(nb::module_::import_("lisse._validate").attr("index_values")(vertices, values, "vertices"));
        auto idx = nb::cast<CArray<int32_t>>(t[0]);
        auto v = nb::cast<CArray<double>>(t[1]);
        for (size_t i = 0; i < v.shape(0); ++i) self.setVertexSharpness(idx.data()[i], v.data()[i]);
      },
      "vertices"_a.none(), "values"_a.none(), "Sets corner sharpness: vertices (K,), values (K,) or one number.");
  cls.def_prop_rw(
      "holes",
      [](const Mesh& self) {  // a copy, viewed as bool (the values are 0 or 1)
        return owned(std::vector<uint8_t>(self.holes()), {n(self.numFaces())}).attr("view")("bool");
      },
      [](Mesh& self, nb::handle value) {
        self.setAllHoles(nb::cast<std::vector<uint8_t>>(
            nb::module_::import_("lisse._validate").attr("bool_vector")(value, self.numFaces(), "holes")));
      },
      nb::for_setter(nb::arg("value").none()),  // (None: lisse's words, not nanobind's)
      "(F,) bool: faces that are holes (refined, but not part of the surface).");

  // Options from the file's tags (None when the file does not say).
  cls.def_prop_rw(
      "boundary", [](const Mesh& self) { return word(self.tags().boundary); },
      [](Mesh& self, nb::handle value) {
        const auto w = tagWord(value, "boundary");
        self.tags().boundary = w ? std::optional(parseBoundary(*w)) : std::nullopt;
      },
      nb::for_setter(nb::arg("value").none()),
      "Boundary rule from the file's tags ('none', 'edge-only', 'edge-and-corner') or None.");
  cls.def_prop_rw(
      "crease_method", [](const Mesh& self) { return word(self.tags().creaseMethod); },
      [](Mesh& self, nb::handle value) {
        const auto w = tagWord(value, "crease_method");
        self.tags().creaseMethod = w ? std::optional(parseCreaseMethod(*w)) : std::nullopt;
      },
      nb::for_setter(nb::arg("value").none()),
      "Crease method from the file's tags ('uniform', 'chaikin') or None.");
  cls.def_prop_rw(
      "triangle_rule", [](const Mesh& self) { return word(self.tags().triangleRule); },
      [](Mesh& self, nb::handle value) {
        const auto w = tagWord(value, "triangle_rule");
        self.tags().triangleRule = w ? std::optional(parseTriangleRule(*w)) : std::nullopt;
      },
      nb::for_setter(nb::arg("value").none()),
      "Triangle rule from the file's tags ('catmull-clark', 'smooth') or None.");
  cls.def_prop_rw(
      "fvar_interpolation", [](const Mesh& self) { return word(self.tags().fvarBoundary); },
      [](Mesh& self, nb::handle value) {
        const auto w = tagWord(value, "fvar_interpolation");
        self.tags().fvarBoundary = w ? std::optional(parseFVarLinear(*w)) : std::nullopt;
      },
      nb::for_setter(nb::arg("value").none()),
      "Face-varying interpolation from the file's tags or None.");
  cls.def_prop_rw(
      "scheme", [](const Mesh& self) { return self.tags().scheme; },
      [](Mesh& self, nb::handle value) {
        const auto w = tagWord(value, "scheme");
        self.tags().scheme = w ? std::optional(parseSchemeTag(*w)) : std::nullopt;
      },
      nb::for_setter(nb::arg("value").none()),
      "Subdivision scheme the file states (USD's subdivisionScheme: 'catmull-clark', 'loop',\n"
      "'bilinear', or 'none' for plain polygons) or None (OBJ and the other formats).");
  cls.def_prop_ro("unknown_tags", [](const Mesh& self) {
        nb::list out;  // file bytes: any byte that is not UTF-8 shows as \xNN
        for (const std::string& line : self.tags().unknown)
          out.append(nb::steal(PyUnicode_DecodeUTF8(
              line.data(), static_cast<Py_ssize_t>(line.size()), "backslashreplace")));
        return out;
      },
      "Tag lines the reader did not interpret, kept verbatim for writing.");

  // Face-varying data (UVs).
  cls.def_prop_ro("uv", [](const Mesh& self) -> nb::object {
    const auto& fv = self.faceVarying();
    if (!fv) return nb::none();
    return owned(std::vector<double>(fv->values), {fv->values.size() / fv->width, n(fv->width)});
  }, "(T, d) float64 face-varying values (OBJ vt), or None.");
  cls.def_prop_ro("uv_indices", [](const Mesh& self) -> nb::object {
    const auto& fv = self.faceVarying();
    if (!fv) return nb::none();
    return perCorner(self, std::vector<int32_t>(fv->indices));
  }, "Per corner: index into uv (shaped as `faces`), or None.");
  cls.def(
      "set_uv",
      [](Mesh& self, nb::handle values, nb::handle indices) {
        if (values.is_none()) return self.setFaceVarying(std::nullopt);
        nb::tuple t = nb::borrow<nb::tuple>(nb::module_::import_("lisse._validate").attr("uv_arrays")(values, indices));
        auto v = nb::cast<CArray<double>>(t[0]);
        auto i = nb::cast<CArray<int32_t>>(t[1]);
        FaceVarying fv;
        fv.width = static_cast<int>(v.shape(1));
        fv.values = toVector(v);
        fv.indices = toVector(i);
        self.setFaceVarying(std::move(fv));
      },
      "values"_a.none(), "indices"_a = nb::none(),
      "Sets face-varying data: values (T, d), indices one per corner (flat or (F, k)).\n"
      "set_uv(None) removes it.");

  // Half-edges (OpenMesh's numbering: half-edge 2e runs along edges[e], 2e+1 is its twin). On a
  // mesh a half-edge structure cannot hold, each raises TopologyError naming the element.
  auto he = [](nb::handle_t<Mesh> h, auto member, size_t count) {
    const Mesh& self = nb::cast<const Mesh&>(h);
    return view(self.halfEdges().*member, {count}, h);
  };
  cls.def_prop_ro("halfedge_next", [he](nb::handle_t<Mesh> h) {
    return he(h, &HalfEdges::next, 2 * n(nb::cast<const Mesh&>(h).numEdges()));
  }, "(H,) int32: the next half-edge around its face (or boundary loop).");
  cls.def_prop_ro("halfedge_twin", [](const Mesh& self) {
    std::vector<int32_t> twin(2 * n(self.numEdges()));
    for (size_t h = 0; h < twin.size(); ++h) twin[h] = static_cast<int32_t>(h ^ 1);
    return owned(std::move(twin), {2 * n(self.numEdges())});
  }, "(H,) int32: the opposite half-edge (h ^ 1).");
  cls.def_prop_ro("halfedge_origin", [he](nb::handle_t<Mesh> h) {
    return he(h, &HalfEdges::origin, 2 * n(nb::cast<const Mesh&>(h).numEdges()));
  }, "(H,) int32: the vertex a half-edge leaves.");
  cls.def_prop_ro("halfedge_face", [he](nb::handle_t<Mesh> h) {
    return he(h, &HalfEdges::face, 2 * n(nb::cast<const Mesh&>(h).numEdges()));
  }, "(H,) int32: the face of a half-edge, -1 on the boundary.");
  cls.def_prop_ro("vertex_halfedge", [he](nb::handle_t<Mesh> h) {
    return he(h, &HalfEdges::vertexHalfedge, n(nb::cast<const Mesh&>(h).numVertices()));
  }, "(V,) int32: one outgoing half-edge (a boundary one on the boundary), -1 if isolated.");
  cls.def_prop_ro("face_halfedge", [he](nb::handle_t<Mesh> h) {
    return he(h, &HalfEdges::faceHalfedge, n(nb::cast<const Mesh&>(h).numFaces()));
  }, "(F,) int32: the half-edge entering the face's first vertex.");

  cls.def_prop_ro("boundary_loops", [](const Mesh& self) {
    nb::list loops;
    for (auto& loop : self.boundaryLoops()) {
      const size_t k = loop.size();
      loops.append(owned(std::move(loop), {k}));
    }
    return loops;
  }, "List of (k,) int32 arrays: each boundary loop's vertices in order (needs half-edges).");
  cls.def_prop_ro("face_adjacency", [](const Mesh& self) { return perCorner(self, self.faceAdjacency()); },
                  "Per corner: the face across that corner's edge (to the next corner), or -1;\n"
                  "(F, k) when all faces have k corners (the classic triangle adjacency table).");
  cls.def_prop_ro("valence", [](const Mesh& self) {
    return owned(self.valences(), {n(self.numVertices())});
  }, "(V,) int32: number of edges at each vertex.");
  cls.def_prop_ro("euler_characteristic", &Mesh::eulerCharacteristic,
                  "V - E + F, counting only vertices used by faces.");
  cls.def_prop_ro("genus", &Mesh::genus,
                  "(2 * components - chi - boundary loops) / 2 (boundary loops count as discs);\n"
                  "needs half-edges (TopologyError naming the element on other meshes).");
  cls.def_prop_ro("n_components", &Mesh::numConnectedComponents);
  cls.def_prop_ro("is_closed", &Mesh::isClosed, "No edge in exactly one face (any connectivity).");
  cls.def_prop_ro("is_manifold", &Mesh::isManifold,
                  "No non-manifold edge and no non-manifold vertex (see non_manifold_edges and\n"
                  "non_manifold_vertices): every edge in one face or in two faces running along\n"
                  "it in opposite directions, and every vertex with a single fan of faces.");
  cls.def("non_manifold_edges", [](const Mesh& self) {
    std::vector<int32_t> e = nonManifoldEdges(self);
    const size_t k = e.size();
    return owned(std::move(e), {k});
  }, "(k,) int32, increasing: the edges OpenSubdiv tags non-manifold: in more than two faces;\n"
     "in two faces running along it in the same direction; degenerate (a face repeating a\n"
     "vertex consecutively); or one of the several edges OpenSubdiv makes on a vertex pair a\n"
     "face runs along twice.");
  cls.def("split_non_manifold", [](const Mesh& self) {
    SplitNonManifold r;
    {
      nb::gil_scoped_release release;
      r = splitNonManifold(self);
    }
    const size_t k = r.vertexMap.size();
    return nb::make_tuple(std::move(r.mesh), owned(std::move(r.vertexMap), {k}));
  }, "A manifold copy for those who need half-edges: (mesh, vertex_map). Vertices are\n"
     "duplicated (one per fan of faces, and where needed one per corner) so that every edge has\n"
     "one face or two running along it in opposite directions and every vertex one fan; faces\n"
     "and their corner order are kept (out.faces == vertex_map[out.faces] are this mesh's faces\n"
     "mapped back). vertex_map (V_out,) int32 gives each output vertex's original; sharpness,\n"
     "corners, holes, tags and UVs are carried over. A manifold mesh comes back unchanged.");
  cls.def("non_manifold_vertices", [](const Mesh& self) {
    std::vector<int32_t> v = nonManifoldVertices(self);
    const size_t k = v.size();
    return owned(std::move(v), {k});
  }, "(k,) int32, increasing: the vertices OpenSubdiv tags non-manifold: ends of non-manifold\n"
     "edges; visited twice by one face; or whose faces form more than one fan (joined across\n"
     "manifold edges: two solids sharing a vertex, a bow tie). Vertices in no face are not listed.");
  cls.def_prop_ro("is_triangle_mesh", &Mesh::isTriangleMesh);
  cls.def_prop_ro("is_quad_mesh", &Mesh::isQuadMesh);
  cls.def_prop_ro("has_sharpness", &Mesh::hasSharpness);
  cls.def(
      "crease_by_angle",
      [](Mesh& self, double degrees, double sharpness, bool keepExisting, nb::handle corners) {
        // corners: True -> the edges' sharpness, False -> none, a number -> that sharpness.
        double cornerSharpness = 0.0;
        if (nb::isinstance<nb::bool_>(corners)) cornerSharpness = nb::cast<bool>(corners) ? sharpness : 0.0;
        else if (PyNumber_Check(corners.ptr())) cornerSharpness = nb::cast<double>(nb::float_(corners));
        else throw std::invalid_argument("corners: expected True, False or a sharpness");
        CreaseByAngleResult r;
        {
          nb::gil_scoped_release release;
          r = creaseByAngle(self, degrees, sharpness, keepExisting, cornerSharpness);
        }
        return nb::make_tuple(r.edges, r.corners);
      },
      "degrees"_a, "sharpness"_a = 10.0, nb::kw_only(), "keep_existing"_a = true,
      "corners"_a = true,
      "Creases from the geometry: sets `sharpness` on every interior edge whose dihedral angle\n"
      "(between its faces' Newell normals; 0 = flat) exceeds `degrees`. Boundary edges are\n"
      "untouched, and so are non-manifold edges (no dihedral angle). keep_existing=True keeps\n"
      "sharpness already set (a selected edge gets the\n"
      "larger value); False clears edge and corner sharpness first. corners: True gives the\n"
      "vertices where >= 3 selected edges meet or a chain of them ends the same sharpness,\n"
      "a number gives them that sharpness, False none. Returns (edges, corners) counts.\n\n"
      ">>> lisse.shapes.cube().crease_by_angle(30)\n(12, 8)");
  cls.def("crease_chains", [](const Mesh& self) {
    CreaseChains c = creaseChains(self);
    const size_t ni = c.indices.size(), nl = c.lengths.size();
    return nb::make_tuple(owned(std::move(c.indices), {ni}), owned(std::move(c.lengths), {nl}),
                          owned(std::move(c.sharpness), {nl}));
  }, "The sharp edges as crease chains (USD's form): (indices, lengths, sharpness), chain i\n"
     "being lengths[i] vertices of equal sharpness[i]; every sharp edge exactly once.");
  cls.def("find_edge", &Mesh::findEdge, "a"_a, "b"_a,
          "The edge joining a and b, or -1 (the lowest-numbered where OpenSubdiv made several).");
  cls.def("__repr__", [](const Mesh& self) {
    return "lisse.Mesh(" + std::to_string(self.numVertices()) + " vertices, " +
           std::to_string(self.numFaces()) + " faces, " + std::to_string(self.numEdges()) +
           " edges)";
  });
}

}  // namespace lisse::py
