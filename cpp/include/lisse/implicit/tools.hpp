#pragma once
/// Small tools of the implicit layer: point-in-polygon and sampled ranges (the reference the
/// range oracles' overestimation is measured against).
#include <cstddef>
#include <cstdint>

#include "lisse/implicit/tape.hpp"

namespace lisse::implicit {

/// W. Randolph Franklin's crossing test (PNPOLY), even-odd rule: polygon n by 2 vertices (n >= 3;
/// several loops concatenated with returns to each loop's start), points m by 2 -> inside m (0/1).
/// The half-open test (yi > ty) != (yj > ty) counts a vertex on the ray once; points exactly on
/// an edge get an unspecified but deterministic answer. The answers are those of the
/// brute-force test (every point against every edge) bit for bit, found in about
/// O((n + m) log m) time when each ray crosses few edges (simple polygons); crossing-heavy
/// self-intersecting ones cost more (10^6 random vertices, 10^4 points: ~3 s, brute force
/// ~90 s). Ctrl-C is polled. Throws std::invalid_argument on a
/// non-finite coordinate or more than 2^32 - 1 vertices or points.
void pointInPolygon(const double* polygon, size_t n, const double* points, size_t m,
                    uint8_t* inside);

/// For each of S half-widths h[k]: max - min of f over the samples^d grid c + h[k] * t, t in
/// linspace(-1, 1, samples) per axis (samples >= 2), evaluated in blocks; Ctrl-C between blocks.
void sampledRanges(const Tape& tape, const double* centre, const double* halfWidths, size_t S,
                   int samples, double* out);

}  // namespace lisse::implicit
