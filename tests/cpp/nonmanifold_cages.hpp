#pragma once
// Generated non-manifold cages shared by the C++ subdivision and limit tests: k faces around one
// edge (k = 3..6), two faces running an edge the same way, two solids sharing only a vertex, a
// closed box with an inner wall, a flap and a fan, each also with creases and corners along and
// across the non-manifold parts; quads or triangles.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/mesh/mesh_data.hpp"

namespace lisse::test {

// A mesh of any connectivity: one edge per vertex pair (OpenSubdiv's TopologyDescriptor takes
// the same face list), sharpness by vertex pair.
struct Cage {
  std::vector<double> points;
  std::vector<int32_t> sizes, verts;
  std::vector<std::pair<std::pair<int, int>, double>> creases;
  std::vector<std::pair<int, double>> corners;
  std::string name;
};

inline Mesh toMesh(const Cage& c) {
  std::vector<int32_t> offsets(1, 0), edgeVerts, faceEdges;
  std::map<std::pair<int, int>, int32_t> ids;
  for (int32_t s : c.sizes) offsets.push_back(offsets.back() + s);
  for (size_t f = 0; f < c.sizes.size(); ++f)
    for (int32_t k = offsets[f]; k < offsets[f + 1]; ++k) {
      const int32_t a = c.verts[k], b = c.verts[k + 1 < offsets[f + 1] ? k + 1 : offsets[f]];
      auto key = std::minmax(a, b);
      auto [it, fresh] = ids.emplace(key, static_cast<int32_t>(ids.size()));
      if (fresh) edgeVerts.insert(edgeVerts.end(), {a, b});
      faceEdges.push_back(it->second);
    }
  std::vector<double> es(ids.size(), 0.0), vs(c.points.size() / 3, 0.0);
  for (const auto& [pair, s] : c.creases) es.at(ids.at(std::minmax(pair.first, pair.second))) = s;
  for (const auto& [v, s] : c.corners) vs.at(v) = s;
  return Mesh::fromTrusted(c.points, c.sizes, offsets, c.verts, edgeVerts, faceEdges, es, vs, {});
}

// ---- generated cages -------------------------------------------------------------------------

// k quads (or triangles) around the edge (0, 1) on the z axis, as fins; optionally every other
// fin runs the edge the other way (unflipped, k = 2 is two faces in the same direction).
inline Cage fins(int k, bool triangles, bool flipAlternate = false) {
  Cage c;
  c.name = "fins" + std::to_string(k) + (triangles ? "t" : "q") + (flipAlternate ? "f" : "");
  c.points = {0, 0, 0, 0, 0, 1};
  for (int i = 0; i < k; ++i) {
    const double t = 2 * M_PI * (i + 0.1 * i * i) / k;
    const double x = std::cos(t), y = std::sin(t);
    const int a = static_cast<int>(c.points.size() / 3);
    c.points.insert(c.points.end(), {x, y, 0.1 * i, x, y, 1.0 - 0.05 * i});
    const bool flip = flipAlternate && i % 2 == 1;
    if (triangles) {
      c.sizes.insert(c.sizes.end(), {3, 3});
      if (flip) c.verts.insert(c.verts.end(), {1, 0, a, 1, a, a + 1});
      else c.verts.insert(c.verts.end(), {0, 1, a + 1, 0, a + 1, a});
    } else {
      c.sizes.push_back(4);
      if (flip) c.verts.insert(c.verts.end(), {1, 0, a, a + 1});
      else c.verts.insert(c.verts.end(), {0, 1, a + 1, a});
    }
  }
  return c;
}

// A box [x0, x0+1] x [0,1] x [0,1] as 6 quads (or 12 triangles) added to c; returns the first
// vertex index. shared: an existing vertex to use as the box's corner 0.
inline int addBox(Cage& c, double x0, bool triangles, int shared = -1) {
  int ids[8];
  for (int i = 0; i < 8; ++i) {
    const double p[3] = {x0 + (i & 1), double((i >> 1) & 1), double((i >> 2) & 1)};
    if (i == 0 && shared >= 0) {
      ids[i] = shared;
      continue;
    }
    ids[i] = static_cast<int>(c.points.size() / 3);
    c.points.insert(c.points.end(), {p[0] + 0.03 * i, p[1], p[2] + 0.02 * (i % 3)});
  }
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    if (triangles) {
      c.sizes.insert(c.sizes.end(), {3, 3});
      c.verts.insert(c.verts.end(), {ids[f[0]], ids[f[1]], ids[f[2]], ids[f[0]], ids[f[2]], ids[f[3]]});
    } else {
      c.sizes.push_back(4);
      c.verts.insert(c.verts.end(), {ids[f[0]], ids[f[1]], ids[f[2]], ids[f[3]]});
    }
  }
  return ids[0];
}

// Two boxes sharing only one vertex (the far corner 7 of the first is the second's corner 0).
inline Cage twoSolidsAtAVertex(bool triangles) {
  Cage c;
  c.name = std::string("vertexsolids") + (triangles ? "t" : "q");
  addBox(c, 0, triangles);
  addBox(c, 1, triangles, 7);  // vertex 7 of box 1 = (1, 1, 1): becomes the second's corner 0
  return c;
}

// A closed 2x1x1 box with an inner wall at x = 1: the wall's four edges have three faces.
inline Cage innerWall(bool triangles) {
  Cage c;
  c.name = std::string("innerwall") + (triangles ? "t" : "q");
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i)
        c.points.insert(c.points.end(), {double(i) + 0.05 * j, double(j) + 0.03 * k * i, double(k)});
  auto v = [](int i, int j, int k) { return i + 3 * j + 6 * k; };
  std::vector<std::vector<int>> quads;
  for (int i = 0; i < 2; ++i) {
    quads.push_back({v(i, 0, 0), v(i, 1, 0), v(i + 1, 1, 0), v(i + 1, 0, 0)});  // bottom
    quads.push_back({v(i, 0, 1), v(i + 1, 0, 1), v(i + 1, 1, 1), v(i, 1, 1)});  // top
    quads.push_back({v(i, 0, 0), v(i + 1, 0, 0), v(i + 1, 0, 1), v(i, 0, 1)});  // front
    quads.push_back({v(i, 1, 0), v(i, 1, 1), v(i + 1, 1, 1), v(i + 1, 1, 0)});  // back
  }
  quads.push_back({v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)});  // left
  quads.push_back({v(2, 0, 0), v(2, 1, 0), v(2, 1, 1), v(2, 0, 1)});  // right
  quads.push_back({v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)});  // the wall
  for (const auto& q : quads) {
    if (triangles) {
      c.sizes.insert(c.sizes.end(), {3, 3});
      c.verts.insert(c.verts.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    } else {
      c.sizes.push_back(4);
      c.verts.insert(c.verts.end(), q.begin(), q.end());
    }
  }
  return c;
}

// An open 2x2 grid with a flap (one face standing on its middle edge) and a fan of three
// triangles around its centre vertex sharing only that vertex with the grid.
inline Cage flapAndFan(bool triangles) {
  Cage c;
  c.name = std::string("flapfan") + (triangles ? "t" : "q");
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) c.points.insert(c.points.end(), {double(i), double(j), 0.05 * i * j});
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int a = 3 * j + i;
      if (triangles) {
        c.sizes.insert(c.sizes.end(), {3, 3});
        c.verts.insert(c.verts.end(), {a, a + 1, a + 4, a, a + 4, a + 3});
      } else {
        c.sizes.push_back(4);
        c.verts.insert(c.verts.end(), {a, a + 1, a + 4, a + 3});
      }
    }
  // The flap on edge (1, 4).
  c.points.insert(c.points.end(), {1.1, 0, 1, 1.2, 1, 1.1});  // 9, 10
  if (triangles) {
    c.sizes.insert(c.sizes.end(), {3, 3});
    c.verts.insert(c.verts.end(), {1, 4, 10, 1, 10, 9});
  } else {
    c.sizes.push_back(4);
    c.verts.insert(c.verts.end(), {1, 4, 10, 9});
  }
  // The fan at vertex 8 (the grid's far corner), above the grid.
  c.points.insert(c.points.end(), {2.5, 2.2, 1, 2.1, 2.6, 1.2, 1.7, 2.4, 0.9, 2.3, 1.8, 0.8});
  for (int i = 0; i < 3; ++i) {
    c.sizes.push_back(3);
    c.verts.insert(c.verts.end(), {8, 11 + i, 12 + i});
  }
  return c;
}

// Creases along a non-manifold edge, across it (edges at its vertices) and corners on it.
inline Cage withCreases(Cage c, const std::vector<std::pair<std::pair<int, int>, double>>& creases,
                 const std::vector<std::pair<int, double>>& corners, const std::string& tag) {
  c.creases = creases;
  c.corners = corners;
  c.name += tag;
  return c;
}

inline std::vector<Cage> cages(bool triangles) {
  std::vector<Cage> out;
  for (int k = 3; k <= 6; ++k) out.push_back(fins(k, triangles));
  out.push_back(fins(2, triangles));  // two faces running (0, 1) the same way
  out.push_back(fins(4, triangles, true));
  out.push_back(twoSolidsAtAVertex(triangles));
  out.push_back(innerWall(triangles));
  out.push_back(flapAndFan(triangles));
  // Creases: along the fin edge (0, 1) and across it (the first fin's edges at 0 and 1).
  out.push_back(withCreases(fins(3, triangles), {{{0, 1}, 2.5}, {{0, 2}, 1.5}, {{1, 3}, 0.5}},
                            {{0, 1.7}}, "+creases"));
  // The inner wall with its middle bottom edge semi-sharp and a crease crossing the wall.
  out.push_back(withCreases(innerWall(triangles),
                            {{{1, 4}, 3.0}, {{0, 1}, 1.5}, {{1, 2}, 1.25}, {{7, 10}, 0.75}},
                            {{4, 2.0}, {7, 0.5}}, "+creases"));
  out.push_back(withCreases(twoSolidsAtAVertex(triangles), {{{3, 7}, 2.0}, {{5, 7}, 1.5}},
                            {{7, 3.0}}, "+creases"));
  out.push_back(withCreases(flapAndFan(triangles), {{{1, 4}, 1.5}, {{4, 7}, 2.0}, {{8, 11}, 1.0}},
                            {{4, 0.5}}, "+creases"));
  return out;
}

// A file's mesh of any connectivity (creases, corners, holes, tags, UVs), through toMesh.
inline Mesh meshFromData(const MeshData& d) {
  Cage c;
  c.points = d.points;
  c.sizes = d.faceSizes;
  c.verts = d.faceVertices;
  for (size_t k = 0; k < d.creaseSharpness.size(); ++k)
    c.creases.push_back({{d.creaseVertices[2 * k], d.creaseVertices[2 * k + 1]}, d.creaseSharpness[k]});
  for (size_t k = 0; k < d.cornerSharpness.size(); ++k)
    c.corners.push_back({d.cornerVertices[k], d.cornerSharpness[k]});
  Mesh m = toMesh(c);
  std::vector<uint8_t> holes(m.numFaces(), 0);
  for (int32_t f : d.holeFaces) holes.at(f) = 1;
  m.setAllHoles(holes);
  m.tags() = d.tags;
  if (!d.uvIndices.empty()) {
    FaceVarying uv;
    uv.width = d.uvWidth;
    uv.values = d.uvValues;
    uv.indices = d.uvIndices;
    m.setFaceVarying(uv);
  }
  return m;
}

// The corpus shapes a half-edge mesh cannot hold (tests/python/conftest.py NOT_HALF_EDGE).
inline const std::vector<std::string>& nonManifoldCorpus() {
  static const std::vector<std::string> names = {
      "catmark_fan", "catmark_nonman_edges", "catmark_nonman_edge100", "catmark_nonman_quadpole8",
      "catmark_nonman_quadpole64", "catmark_nonman_quadpole360", "catmark_val2_nonman",
      "loop_nonman_edges", "loop_nonman_edge100", "loop_val2_interior"};
  return names;
}

}  // namespace lisse::test
