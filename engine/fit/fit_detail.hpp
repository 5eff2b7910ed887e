#pragma once
// What the outline fitter's files share; not part of its interface.
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "engine/fit/outline_fitter.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie::fit {

// The move a step makes of the run's patch, and the patch it starts from: outline_fitter.cpp works it
// out, fit_apply.cpp applies it.
struct OutlineFitter::Move {
  std::vector<Eigen::Vector2d> uv0;       // the patch before the step
  Polyline2 outline0;                     // the run, in run order
  std::vector<Eigen::Vector2d> move;      // each run vertex's move
  std::vector<Eigen::Vector2d> base;      // where the relaxation starts: uv0, grown by the uniform part
  bool scaled = false;                    // base is grown (not uv0)
  Polyline2 full_outline;                 // the first try, the whole move: what a remesh meshes
  std::vector<Eigen::Vector2d> full_uv;
};

namespace detail {

// Outward unit normal of a run (the inside on its left) at vertex k; an open run's ends one-sided.
inline Eigen::Vector2d outward_normal(const Polyline2& run, size_t k, bool closed) {
  const size_t n = run.size();
  const size_t before = closed ? (k + n - 1) % n : (k == 0 ? 0 : k - 1);
  const size_t after = closed ? (k + 1) % n : std::min(k + 1, n - 1);
  const Eigen::Vector2d t = run[after] - run[before];
  Eigen::Vector2d nrm(t.y(), -t.x());
  const double l = nrm.norm();
  return l > 0 ? Eigen::Vector2d(nrm / l) : Eigen::Vector2d(0, 0);
}

// The run's length (closed: with its closing edge).
inline double length_of(const Polyline2& run, bool closed) {
  const size_t n = run.size();
  double len = 0.0;
  for (size_t k = 0; k + (closed ? 0 : 1) < n; ++k) len += (run[(k + 1) % n] - run[k]).norm();
  return len;
}

// Arc-length fraction of each vertex along the run (first 0; an open run's last 1).
inline std::vector<double> arc_fractions(const Polyline2& run, bool closed) {
  if (closed) return arc_length_fractions(run);
  std::vector<double> f = cumulative_lengths(run);
  const double total = f.back();
  for (double& x : f) x = total > 0 ? x / total : 0.0;
  return f;
}

// One pass of (1/4, 1/2, 1/4) smoothing of an open run, blended by weight; its ends stay.
inline Polyline2 smooth_open(const Polyline2& run, double weight) {
  Polyline2 out = run;
  for (size_t i = 1; i + 1 < run.size(); ++i)
    out[i] = (1.0 - weight) * run[i] + weight * (0.25 * run[i - 1] + 0.5 * run[i] + 0.25 * run[i + 1]);
  return out;
}

// The vertices moved along the open run they form to the arc-length fractions given; the ends stay.
inline Polyline2 redistribute_open(const Polyline2& run, const std::vector<double>& fractions) {
  const size_t n = run.size();
  const std::vector<double> have = arc_fractions(run, false);
  Polyline2 out(n);
  size_t seg = 0;
  for (size_t k = 0; k < n; ++k) {
    const double t = fractions[k];
    while (seg + 2 < n && have[seg + 1] < t) ++seg;
    const double a = have[seg], b = have[seg + 1];
    const double u = b > a ? std::clamp((t - a) / (b - a), 0.0, 1.0) : 0.0;
    out[k] = run[seg] + u * (run[seg + 1] - run[seg]);
  }
  out.front() = run.front();
  out.back() = run.back();
  return out;
}

}  // namespace detail
}  // namespace plushie::fit
