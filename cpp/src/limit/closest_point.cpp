// Closest points on the limit surface: candidates from a tessellation (held in a BVH), then
// Newton's method on the squared distance inside each candidate cell's (sub-)face domain.
#include "lisse/limit/closest_point.hpp"

#include <glm/glm.hpp>
#include <tbb/parallel_for.h>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/progress.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "triangle_bvh.hpp"

namespace lisse::limit {
namespace {

using glm::dvec2;
using glm::dvec3;

dvec3 row3(const Buffer& b, size_t i) { return {b[3 * i], b[3 * i + 1], b[3 * i + 2]}; }

void checkSettings(const ClosestPointOptions& s) {
  if (s.rate < 1 || s.rate > 256)
    throw std::invalid_argument("rate: expected 1..256, got " + std::to_string(s.rate));
  if (s.iterations < 0 || s.iterations > 1000)
    throw std::invalid_argument("iterations: expected 0..1000, got " + std::to_string(s.iterations));
  if (s.candidates < 1 || s.candidates > 64)
    throw std::invalid_argument("candidates: expected 1..64, got " + std::to_string(s.candidates));
}

// One Newton run: a query, its (sub-)face domain box and the current (u, v).
struct Run {
  int32_t query, face;
  dvec2 uv, lo, hi;
  bool done = false;
  // A corner of the domain at a vertex of high valence, where Newton works in polar
  // coordinates about it: uv = pole + axes * rho (cos theta, sin theta). (Near such a vertex the
  // limit is about rho^a (cos, sin)(2 pi theta / (valence pi / 2)): the valley of the distance
  // is a circle about the pole in (u, v), along which (u, v) Newton crawled, 1e-3 short after 20
  // iterations at valence 1,000; in (rho, theta) it is straight.)
  bool polar = false;
  dvec2 pole{0.0}, axes{1.0};
};

// Valence from which Newton runs in polar coordinates about a domain corner.
constexpr int32_t kPolarValence = 8;

// uv clamped into the run's domain: its box, and for Loop the triangle u + v <= 1.
dvec2 intoDomain(dvec2 uv, const Run& run, bool loop) {
  uv = glm::clamp(uv, run.lo, run.hi);
  if (loop && uv.x + uv.y > 1.0) {
    uv /= uv.x + uv.y;
    uv.y = std::min(uv.y, std::nextafter(1.0 - uv.x, 0.0));
  }
  return uv;
}

}  // namespace

ClosestPoints closestPoints(const Mesh& cage, const subdiv::Options& options, const double* points,
                            int64_t n, const ClosestPointOptions& settings) {
  checkSettings(settings);
  for (int64_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(points[3 * i + k]))
        throw std::invalid_argument("points: row " + std::to_string(i) +
                                    " is not finite (NaN or infinite coordinate)");
  const bool loop = options.scheme == subdiv::Scheme::Loop;
  const Backend backend = settings.backend;

  // The tessellation, its points, and its polygons as triangle fans (uv of each triangle corner
  // in its polygon's face).
  TessellationPattern pat = tessellationPattern(cage, options, nullptr, settings.rate);
  const int64_t np = static_cast<int64_t>(pat.faces.size());
  const Evaluation pe = evaluateWith(backend, cage, options, pat.faces.data(), pat.uv.data(), np, 0);
  const size_t npoly = pat.polySizes.size();
  std::vector<int64_t> polyStart(npoly + 1, 0), triStart(npoly + 1, 0);
  for (size_t p = 0; p < npoly; ++p) {
    polyStart[p + 1] = polyStart[p] + pat.polySizes[p];
    triStart[p + 1] = triStart[p] + pat.polySizes[p] - 2;
  }
  const int64_t nt = triStart[npoly];
  std::vector<int32_t> tri(3 * nt), triPoly(nt);
  std::vector<dvec2> triUv(3 * nt);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, npoly, 4096), [&](const auto& r) {
    for (size_t p = r.begin(); p < r.end(); ++p) {
      const int64_t c0 = polyStart[p];
      for (int64_t k = 0; k + 2 < pat.polySizes[p]; ++k) {
        const int64_t t = triStart[p] + k;
        const int64_t c[3] = {c0, c0 + k + 1, c0 + k + 2};
        for (int j = 0; j < 3; ++j) {
          tri[3 * t + j] = pat.polyVertices[c[j]];
          triUv[3 * t + j] = {pat.polyUv[2 * c[j]], pat.polyUv[2 * c[j] + 1]};
        }
        triPoly[t] = static_cast<int32_t>(p);
      }
    }
  });

  // eps: how far the tessellation strays from the limit, measured at each polygon's centre
  // (the centroid of its corners' uv against the centroid of its corners' points), doubled.
  double eps = 0;
  {
    std::vector<int32_t> cf(npoly);
    std::vector<double> cuv(2 * npoly);
    for (size_t p = 0; p < npoly; ++p) {
      dvec2 s(0.0);
      for (int64_t c = polyStart[p]; c < polyStart[p + 1]; ++c)
        s += dvec2(pat.polyUv[2 * c], pat.polyUv[2 * c + 1]);
      s /= static_cast<double>(pat.polySizes[p]);
      cf[p] = pat.polyFaces[p], cuv[2 * p] = s.x, cuv[2 * p + 1] = s.y;
    }
    const Evaluation ce = evaluateWith(backend, cage, options, cf.data(), cuv.data(),
                                       static_cast<int64_t>(npoly), 0);
    for (size_t p = 0; p < npoly; ++p) {
      dvec3 m(0.0);
      for (int64_t c = polyStart[p]; c < polyStart[p + 1]; ++c)
        m += row3(pe.positions, pat.polyVertices[c]);
      m /= static_cast<double>(pat.polySizes[p]);
      eps = std::max(eps, glm::length(row3(ce.positions, p) - m));
    }
    eps *= 2;
  }
  std::vector<double> pts(pe.positions.begin(), pe.positions.end());
  detail::TriangleBvh bvh(pts.data(), tri.data(), static_cast<int32_t>(nt));

  // Candidates: the nearest cells within (distance + 2 eps), at most settings.candidates each.
  // The pole of a run's domain: its corner at the vertex of highest valence, when that is at
  // least kPolarValence (an n-gon's sub-face i has its corner lo at vertex i; a quad's corners
  // (0,0), (1,0), (1,1), (0,1) and a Loop triangle's (0,0), (1,0), (0,1) are its vertices 0..)
  const auto& sizes = cage.faceSizes();
  const std::vector<int32_t> valence = cage.valences();
  const auto& offsets = cage.faceOffsets();
  const auto& faceVerts = cage.faceVertices();
  auto setPole = [&](Run& run) {
    const int32_t* fv = &faceVerts[offsets[run.face]];
    const int32_t size = sizes[run.face];
    int32_t best = 0;
    if (loop || size == 4) {
      static const dvec2 quad[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      static const dvec2 quadAxes[4] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
      for (int c = 0; c < (loop ? 3 : 4); ++c)
        if (valence[fv[c]] > best) best = valence[fv[c]], run.pole = quad[c], run.axes = quadAxes[c];
    } else {
      const int32_t d = static_cast<int32_t>(std::ceil(std::sqrt(static_cast<double>(size))));
      const int32_t i = static_cast<int32_t>(run.lo.x) + d * static_cast<int32_t>(run.lo.y);
      if (i >= 0 && i < size) best = valence[fv[i]], run.pole = run.lo, run.axes = dvec2(1.0);
    }
    run.polar = best >= kPolarValence;
  };
  const int K = settings.candidates;
  std::vector<int32_t> runCount(n, 0);
  std::vector<Run> runs(static_cast<size_t>(n) * K);
  // Queries in Morton order of their position: each starts its nearest search bounded by the
  // triangle its predecessor found (a bound only prunes: the distances found are the same).
  std::vector<int64_t> byPlace(n);
  {
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (int64_t i = 0; i < n; ++i) {
      const dvec3 q(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
    const dvec3 ext = glm::max(hi - lo, dvec3(1e-300));
    std::vector<uint64_t> code(n);
    for (int64_t i = 0; i < n; ++i) {
      const dvec3 t = (dvec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]) - lo) / ext;
      uint64_t c = 0;
      const uint32_t x = static_cast<uint32_t>(t.x * 1023.0), y = static_cast<uint32_t>(t.y * 1023.0),
                     z = static_cast<uint32_t>(t.z * 1023.0);
      for (int b = 9; b >= 0; --b) c = (c << 3) | (((x >> b) & 1) << 2) | (((y >> b) & 1) << 1) | ((z >> b) & 1);
      code[i] = c;
      byPlace[i] = i;
    }
    std::sort(byPlace.begin(), byPlace.end(), [&](int64_t a, int64_t b) {
      return code[a] < code[b] || (code[a] == code[b] && a < b);
    });
  }
  core::Progress* progress = core::currentProgress();  // progress=: queries searched
  if (progress) progress->addTotal(n);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, 256), [&](const auto& r) {
    core::pollInterrupt();
    if (progress) progress->advance(static_cast<int64_t>(r.size()));
    std::vector<std::pair<int32_t, double>> near;
    int32_t previous = -1;
    for (int64_t k = r.begin(); k < r.end(); ++k) {
      const int64_t i = byPlace[k];
      const dvec3 q(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const double bound = previous >= 0 ? bvh.squaredTo(previous, q) : INFINITY;
      bvh.nearestAndWithin(q, 2 * eps, bound, near);
      // nearest first; ties by triangle number (a deterministic order)
      std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) {
        return a.second < b.second || (a.second == b.second && a.first < b.first);
      });
      if (!near.empty()) previous = near.front().first;
      // the K nearest cells; the runs from their seeds, a seed another run of this query
      // already starts from dropped (the cells around a nearest tessellation vertex, within one
      // face, all give that vertex)
      int cells = 0, count = 0;
      int32_t lastPolys[64];
      Run* mine = &runs[static_cast<size_t>(i) * K];
      for (const auto& [t, d2] : near) {
        if (cells == K) break;
        const int32_t p = triPoly[t];
        if (std::find(lastPolys, lastPolys + cells, p) != lastPolys + cells) continue;
        lastPolys[cells++] = p;
        double wb, wc;
        detail::closestOnTriangle(q, bvh.corner(t, 0), bvh.corner(t, 1), bvh.corner(t, 2), wb, wc);
        Run run;
        run.query = static_cast<int32_t>(i);
        run.face = pat.polyFaces[p];
        run.uv = (1 - wb - wc) * triUv[3 * t] + wb * triUv[3 * t + 1] + wc * triUv[3 * t + 2];
        // the domain: a quad's [0,1]^2, an n-gon sub-face's tile, Loop's triangle (box [0,1]^2)
        const dvec2 centre = (triUv[3 * t] + triUv[3 * t + 1] + triUv[3 * t + 2]) / 3.0;
        if (loop || sizes[run.face] == 4) {
          run.lo = dvec2(0.0), run.hi = dvec2(1.0);
        } else {
          run.lo = glm::floor(centre), run.hi = run.lo + 0.5;
        }
        run.uv = intoDomain(run.uv, run, loop);
        setPole(run);
        if (std::none_of(mine, mine + count, [&](const Run& o) {
              return o.face == run.face && o.lo == run.lo && glm::length(o.uv - run.uv) <= 1e-12;
            }))
          mine[count++] = run;
      }
      runCount[i] = count;
    }
  });
  // compact the runs (query order, nearest candidate first)
  {
    size_t w = 0;
    for (int64_t i = 0; i < n; ++i)
      for (int k = 0; k < runCount[i]; ++k) runs[w++] = runs[static_cast<size_t>(i) * K + k];
    runs.resize(w);
  }

  // Damped Newton (Levenberg-Marquardt) on f = |S(u,v) - q|^2 / 2, every active run evaluated
  // together per iteration, each step projected into the run's domain and kept only when it
  // lowers f (so no run ends farther than it started): near a vertex of high valence the
  // sub-faces are slivers whose du and dv are almost parallel, and plain Newton steps, clipped to
  // the sliver, ran to the vertex (0.1 off at valence 4,000). The plain Newton step comes first;
  // a refused step raises the damping (0.5, then x4: from 1e-3 by x10, runs at valence 1,000
  // spent most of their 20 iterations refused), an accepted one lowers it (/4, to 0 below 1e-3).
  std::vector<size_t> active(runs.size());
  for (size_t j = 0; j < runs.size(); ++j) active[j] = j;
  struct State {
    bool has = false;      // f, g, H below hold the last accepted point
    double f = 0, mu = 0;  // its value; the damping (relative to the Hessian's diagonal)
    dvec2 g{0.0};
    double huu = 0, huv = 0, hvv = 0;
    bool gaussNewton = false;  // huu, huv, hvv are the Gram matrix (the Hessian was not definite)
    double fuu = 0, fuv = 0, fvv = 0;  // the Hessian itself
    dvec2 trialUv{0.0};
    bool newton = false;  // trialUv is an undamped step of the full (positive definite) Hessian
  };
  std::vector<State> state(runs.size());
  // Newton in (rho, theta) about the run's pole (see Run): the gradient and Hessian through
  // the chain rule; false (nothing proposed) at the pole or where that Hessian is not definite
  auto polarStep = [&](Run& run, State& st) {
    const dvec2 ab = run.axes * (run.uv - run.pole);
    const double rho = glm::length(ab);
    if (!(rho > 1e-12)) return false;
    const double c = ab.x / rho, sn = ab.y / rho, th = std::atan2(ab.y, ab.x);
    const double sx = run.axes.x, sy = run.axes.y;
    // J = d(u, v) / d(rho, theta)
    const double ju_r = sx * c, ju_t = -sx * rho * sn, jv_r = sy * sn, jv_t = sy * rho * c;
    const dvec2 g(ju_r * st.g.x + jv_r * st.g.y, ju_t * st.g.x + jv_t * st.g.y);
    auto quad = [&](double au, double av, double bu, double bv) {
      return au * (st.fuu * bu + st.fuv * bv) + av * (st.fuv * bu + st.fvv * bv);
    };
    double hrr = quad(ju_r, jv_r, ju_r, jv_r);
    double hrt = quad(ju_r, jv_r, ju_t, jv_t) + st.g.x * (-sx * sn) + st.g.y * (sy * c);
    double htt = quad(ju_t, jv_t, ju_t, jv_t) + st.g.x * (-sx * rho * c) + st.g.y * (-sy * rho * sn);
    hrr *= 1 + st.mu, htt *= 1 + st.mu;
    const double det = hrr * htt - hrt * hrt;
    if (!(det > 0 && hrr > 0 && std::isfinite(det))) return false;
    const double r2 = std::max(0.0, rho - (htt * g.x - hrt * g.y) / det);
    const double t2 = th - (hrr * g.y - hrt * g.x) / det;
    st.trialUv = intoDomain(run.pole + run.axes * (r2 * dvec2(std::cos(t2), std::sin(t2))), run, loop);
    st.newton = st.mu == 0;
    return true;
  };
  auto propose = [&](Run& run, State& st) {
    // the step from the accepted point under the current damping: the full Hessian when it
    // is positive definite, else Gauss-Newton's (du, dv Gram matrix, never indefinite)
    const double huu = st.huu * (1 + st.mu), hvv = st.hvv * (1 + st.mu), huv = st.huv;
    // Sides of the domain the point is on while f falls outward are held (an active set):
    // the step is Newton's along the one side left free, none at a corner. (Clipping the 2D
    // step instead slid along the side a damped fraction at a time: 20 iterations.)
    dvec2 normals[3];
    int held = 0;
    const dvec2& uv = run.uv;
    if ((uv.x <= run.lo.x && st.g.x > 0) || (uv.x >= run.hi.x && st.g.x < 0)) normals[held++] = {1, 0};
    if ((uv.y <= run.lo.y && st.g.y > 0) || (uv.y >= run.hi.y && st.g.y < 0)) normals[held++] = {0, 1};
    if (loop && uv.x + uv.y >= 1 - 1e-15 && st.g.x + st.g.y < 0) normals[held++] = {1, 1};
    dvec2 step(0.0);
    st.newton = false;
    if (held == 0 && run.polar && polarStep(run, st)) return;
    if (held == 1) {
      const dvec2 t(-normals[0].y, normals[0].x);
      const double tht = t.x * t.x * huu + 2 * t.x * t.y * huv + t.y * t.y * hvv;
      if (tht > 0 && std::isfinite(tht)) {
        step = t * (glm::dot(st.g, t) / tht);
        st.newton = st.mu == 0 && !st.gaussNewton;
      }
    } else if (held == 0) {
      const double det = huu * hvv - huv * huv;
      if (det > 0 && huu > 0 && std::isfinite(det)) {
        step = dvec2(hvv * st.g.x - huv * st.g.y, huu * st.g.y - huv * st.g.x) / det;
        st.newton = st.mu == 0 && !st.gaussNewton;
      } else if (huu + hvv > 0) {
        step = st.g / (huu + hvv);
      }
    }
    st.trialUv = intoDomain(uv - step, run, loop);
  };
  std::vector<int32_t> af;
  std::vector<double> auv;
  for (int it = 0; it <= settings.iterations && !active.empty(); ++it) {
    af.resize(active.size()), auv.resize(2 * active.size());
    for (size_t j = 0; j < active.size(); ++j) {
      const Run& run = runs[active[j]];
      const State& st = state[active[j]];
      const dvec2 at = st.has ? st.trialUv : run.uv;
      af[j] = run.face, auv[2 * j] = at.x, auv[2 * j + 1] = at.y;
    }
    const Evaluation ev = evaluateWith(backend, cage, options, af.data(), auv.data(),
                                       static_cast<int64_t>(af.size()), 2);
    const bool last = it == settings.iterations;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, active.size(), 1024), [&](const auto& r) {
      core::pollInterrupt();
      for (size_t j = r.begin(); j < r.end(); ++j) {
        Run& run = runs[active[j]];
        State& st = state[active[j]];
        const dvec3 q(points[3 * run.query], points[3 * run.query + 1], points[3 * run.query + 2]);
        const dvec3 e = row3(ev.positions, j) - q;
        const double f = 0.5 * glm::dot(e, e);
        // (a rise within f's rounding, near convergence, is no reason to refuse)
        const double noise = 1e-14 * (st.f + glm::dot(q, q));
        if (st.has && !(f <= st.f + noise)) {  // refused: more damping, the same accepted point
          st.mu = st.mu == 0 ? 0.5 : st.mu * 4;
          run.done = last || st.mu > 1e12;
          if (!run.done) propose(run, st);
          continue;
        }
        const dvec2 moved = st.has ? st.trialUv - run.uv : dvec2(1.0);
        if (st.has) run.uv = st.trialUv, st.mu = st.mu < 1e-3 ? 0 : st.mu * 0.25;
        const dvec3 du = row3(ev.du, j), dv = row3(ev.dv, j);
        st.has = true;
        st.f = f;
        st.g = dvec2(glm::dot(e, du), glm::dot(e, dv));
        const double guu = glm::dot(du, du), guv = glm::dot(du, dv), gvv = glm::dot(dv, dv);
        st.huu = guu + glm::dot(e, row3(ev.duu, j));
        st.huv = guv + glm::dot(e, row3(ev.duv, j));
        st.hvv = gvv + glm::dot(e, row3(ev.dvv, j));
        st.fuu = st.huu, st.fuv = st.huv, st.fvv = st.hvv;
        st.gaussNewton = !(st.huu > 0 && st.huu * st.hvv - st.huv * st.huv > 0);
        if (st.gaussNewton) st.huu = guu, st.huv = guv, st.hvv = gvv;
        run.done = last || glm::length(moved) <= 1e-15;
        if (!run.done) {
          propose(run, st);
          const double step = glm::length(st.trialUv - run.uv);
          run.done = step <= 1e-15;
          // an undamped Newton step this short is in the quadratic regime: taken, it leaves an
          // error of the order of its square (below rounding), so it is taken unevaluated (the
          // final evaluation below places the point) and the run ends
          if (!run.done && st.newton && step <= 1e-8) run.uv = st.trialUv, run.done = true;
        }
      }
    });
    active.erase(std::remove_if(active.begin(), active.end(), [&](size_t j) { return runs[j].done; }),
                 active.end());
  }

  // The nearest of each query's runs.
  af.resize(runs.size()), auv.resize(2 * runs.size());
  for (size_t j = 0; j < runs.size(); ++j)
    af[j] = runs[j].face, auv[2 * j] = runs[j].uv.x, auv[2 * j + 1] = runs[j].uv.y;
  const Evaluation fin = evaluateWith(backend, cage, options, af.data(), auv.data(),
                                      static_cast<int64_t>(af.size()), 0);
  ClosestPoints out;
  out.faces.resize(n), out.uv.resize(2 * n), out.positions.resize(3 * n), out.distances.resize(n);
  size_t j = 0;
  for (int64_t i = 0; i < n; ++i) {
    const dvec3 q(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    size_t best = j;
    double bestD = std::numeric_limits<double>::infinity();
    for (int k = 0; k < runCount[i]; ++k, ++j) {
      const double d = glm::length(row3(fin.positions, j) - q);
      if (d < bestD) bestD = d, best = j;
    }
    out.faces[i] = runs[best].face;
    out.uv[2 * i] = runs[best].uv.x, out.uv[2 * i + 1] = runs[best].uv.y;
    for (int k = 0; k < 3; ++k) out.positions[3 * i + k] = fin.positions[3 * best + k];
    out.distances[i] = bestD;
  }
  return out;
}

}  // namespace lisse::limit
