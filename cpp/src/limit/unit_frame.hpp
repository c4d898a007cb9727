// The limit's entry points run in core's unit frame (core/unit_frame.hpp): a cage far from unit
// size is evaluated scaled by a power of two and its results multiplied back. Positions and
// derivatives scale with the cage; unit normals do not.
#pragma once

#include "core/unit_frame.hpp"
#include "lisse/limit/limit.hpp"
#include "lisse/limit/tessellate.hpp"

namespace lisse::limit::detail {

inline void scaleBack(Evaluation& r, int e) {
  for (Buffer* b : {&r.positions, &r.du, &r.dv, &r.duu, &r.duv, &r.dvv}) core::scaleByPowerOfTwo(*b, e);
}
inline void scaleBack(LimitPoints& r, int e) {
  for (std::vector<double>* b : {&r.positions, &r.du, &r.dv}) core::scaleByPowerOfTwo(*b, e);
}
inline void scaleBack(Tessellation& r, int e) { core::scaleMeshPoints(r.mesh, e); }

/// fn(cage), in the unit frame.
template <class Fn>
auto inUnitFrame(const Mesh& cage, Fn&& fn) {
  return core::inFrame(cage, core::kLimitWindow, std::forward<Fn>(fn),
                       [](auto& r, int e) { scaleBack(r, e); });
}

}  // namespace lisse::limit::detail
