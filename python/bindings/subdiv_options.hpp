#pragma once
// What _lisse.subdiv and _lisse.limit both take: the option words of a subdivision (resolved
// from the mesh's tags and defaults in lisse/subdivision.py), the face-varying mode and the
// face-varying result.
#include <nanobind/nanobind.h>

#include <stdexcept>
#include <string>

#include "arrays.hpp"
#include "lisse/subdiv/face_varying.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::py {

inline subdiv::Options subdivOptions(const std::string& scheme, const std::string& boundary,
                                     const std::string& creaseMethod,
                                     const std::string& triangleRule) {
  subdiv::Options o;
  o.scheme = subdiv::parseScheme(scheme);
  o.boundary = parseBoundary(boundary);
  o.creaseMethod = parseCreaseMethod(creaseMethod, "crease_method");
  o.triangleRule = parseTriangleRule(triangleRule, "triangle_rule");
  return o;
}

/// mode: the index of lisse.subdivision.FVAR_MODES (OpenSubdiv's FVarLinearInterpolation).
inline FVarLinear fvarMode(int mode) {
  if (mode < 0 || mode > 5) throw std::invalid_argument("mode: expected 0..5");
  return static_cast<FVarLinear>(mode);
}

/// Face-varying refinement by `refine` (ours or Far's: the same arguments) from numpy arrays:
/// values (T, width), indices one per corner -> (values (T', width), indices (corners',)).
template <class Refine>
nb::tuple refineFaceVaryingArrays(Refine refine, const Mesh& cage, const CArray<double>& values,
                                  const CArray<int32_t>& indices, subdiv::Options options,
                                  int level, int mode) {
  options.fvarLinear = fvarMode(mode);
  const int width = values.ndim() == 2 ? static_cast<int>(values.shape(1)) : 1;
  std::vector<double> vals = toVector(values);
  std::vector<int32_t> idx = toVector(indices);
  subdiv::FaceVaryingLevel r;
  {
    nb::gil_scoped_release release;
    r = refine(cage, options, level, vals, width, idx);
  }
  const size_t rows = r.values.size() / width, ni = r.indices.size();
  return nb::make_tuple(owned(std::move(r.values), {rows, static_cast<size_t>(width)}),
                        owned(std::move(r.indices), {ni}));
}

}  // namespace lisse::py
