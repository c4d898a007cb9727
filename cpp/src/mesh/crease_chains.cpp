#include "lisse/mesh/crease_chains.hpp"

namespace lisse {

CreaseChains creaseChains(const Mesh& mesh) {
  const auto& sharp = mesh.edgeSharpness();
  const auto& ev = mesh.edgeVertices();
  const int32_t nv = mesh.numVertices(), ne = mesh.numEdges();

  // The sharp edges at each vertex (CSR).
  std::vector<int32_t> start(nv + 1, 0);
  for (int32_t e = 0; e < ne; ++e)
    if (sharp[e] > 0) ++start[ev[2 * e] + 1], ++start[ev[2 * e + 1] + 1];
  for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int32_t> at(start.back()), fill(start.begin(), start.end() - 1);
  for (int32_t e = 0; e < ne; ++e)
    if (sharp[e] > 0) at[fill[ev[2 * e]]++] = e, at[fill[ev[2 * e + 1]]++] = e;

  // A chain runs on through v only where exactly two sharp edges of equal sharpness meet.
  const auto passes = [&](int32_t v) {
    return start[v + 1] - start[v] == 2 && sharp[at[start[v]]] == sharp[at[start[v] + 1]];
  };
  const auto other = [&](int32_t e, int32_t v) { return ev[2 * e] == v ? ev[2 * e + 1] : ev[2 * e]; };

  CreaseChains out;
  std::vector<uint8_t> used(ne, 0);
  // Walks from vertex v along edge e until the chain stops (or comes back to its start).
  const auto walk = [&](int32_t v, int32_t e) {
    const double s = sharp[e];
    int32_t count = 1;
    out.indices.push_back(v);
    while (true) {
      used[e] = 1;
      v = other(e, v);
      out.indices.push_back(v);
      ++count;
      if (!passes(v)) break;
      const int32_t next = at[start[v]] == e ? at[start[v] + 1] : at[start[v]];
      if (used[next]) break;  // a closed loop: back at its first vertex
      e = next;
    }
    out.lengths.push_back(count);
    out.sharpness.push_back(s);
  };
  for (int32_t v = 0; v < nv; ++v)
    if (!passes(v))
      for (int32_t i = start[v]; i < start[v + 1]; ++i)
        if (!used[at[i]]) walk(v, at[i]);
  for (int32_t e = 0; e < ne; ++e)  // what is left are loops through passing vertices only
    if (sharp[e] > 0 && !used[e]) walk(ev[2 * e], e);
  return out;
}

}  // namespace lisse
