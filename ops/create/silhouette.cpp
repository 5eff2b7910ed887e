// prepare_silhouette(): a hand-drawn stroke cleaned into a closed, simple, counter-clockwise outline
// (docs/ops/create.md, step 1), or an InputError saying what is wrong with it.
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "ops/create/create.hpp"

namespace plushie::ops {

namespace {

// The median distance between consecutive points: the stroke's sampling step, robust to a few jumps.
double median_spacing(const Polyline2& pts) {
  std::vector<double> d;
  for (size_t i = 1; i < pts.size(); ++i) d.push_back((pts[i] - pts[i - 1]).norm());
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

// Drops samples that spike out and straight back (a tablet glitch): a point more than 10 median spacings
// from both neighbours while they lie within a quarter of that of each other. One at a time, since each
// removal changes its neighbours' test.
Polyline2 remove_stray_samples(Polyline2 pts) {
  for (bool changed = true; changed && pts.size() > 3;) {
    changed = false;
    const double spacing = median_spacing(pts);
    for (size_t i = 1; i + 1 < pts.size(); ++i) {
      const double out = (pts[i] - pts[i - 1]).norm(), back = (pts[i + 1] - pts[i]).norm();
      if (std::min(out, back) > 10.0 * spacing && (pts[i + 1] - pts[i - 1]).norm() < 0.25 * std::min(out, back)) {
        pts.erase(pts.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return pts;
}

// "(x, y)" in cm, for messages about a place on the stroke.
std::string format_point(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

}  // namespace

Polyline2 prepare_silhouette(const Polyline2& raw) {
  if (raw.size() < 3) throw InputError("the stroke has fewer than three points");
  const double size = bounding_box(raw).diagonal().norm();
  if (!(size > 1e-2)) throw InputError("the stroke is too small (under 0.1 mm across) to enclose a shape");
  Polyline2 pts = remove_duplicates(raw, 1e-9 * size, false);
  if (pts.size() < 3) throw InputError("the stroke has fewer than three distinct points");

  // A tablet may drop a stray sample far off the line: a spike out and straight back. Such a sample is
  // much farther from both neighbours than the stroke's spacing while they sit close together.
  pts = remove_stray_samples(pts);
  if (pts.size() < 3) throw InputError("the stroke has fewer than three distinct points");

  // A stroke along one line (drawn back and forth over itself) crosses itself everywhere; say what it is.
  {
    Eigen::Vector2d mean(0, 0);
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    const Eigen::Vector2d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues();
    if (!(spread(0) > 1e-6 * spread(1))) throw InputError("the stroke is a line: it encloses almost no area");
  }

  // A wobbling pen draws small loops: cut out those shorter than 2% of the stroke.
  pts = remove_small_loops(pts, 0.02 * open_length(pts), false);

  // A hand often overshoots: the end crosses the beginning. Keep the loop between the crossing points
  // when the crossing lies near both ends.
  const double length = open_length(pts);
  auto [i, j] = first_self_intersection(pts);
  if (i >= 0) {
    Polyline2 head(pts.begin(), pts.begin() + i + 1), tail(pts.begin() + j + 1, pts.end());
    const double before = open_length(head), after = open_length(tail) + (pts[j + 1] - pts[j]).norm();
    if (before > 0.1 * length || after > 0.1 * length)
      throw InputError("the stroke crosses itself near " + format_point(intersection_point(pts[i], pts[i + 1], pts[j], pts[j + 1])) +
                       "; draw the silhouette as one loop");
    Polyline2 loop;
    loop.push_back(intersection_point(pts[i], pts[i + 1], pts[j], pts[j + 1]));
    loop.insert(loop.end(), pts.begin() + i + 1, pts.begin() + j + 1);
    pts = remove_duplicates(loop, 1e-9 * size, true);
  } else {
    // Closed when the gap between its ends is small against the stroke or against its point spacing (a
    // polygon given by its corners does not repeat its first point).
    const double gap = (pts.back() - pts.front()).norm();
    if (gap > std::max(0.15 * length, 2.5 * median_spacing(pts)))
      throw InputError("the stroke is not closed: its ends are " + std::to_string(gap) +
                       " cm apart; draw the silhouette as a closed loop");
    pts = remove_duplicates(pts, 1e-9 * size, true);
  }
  // Closing the loop may cross a hook at either end; cut such small loops too.
  pts = remove_small_loops(pts, 0.02 * perimeter(pts), true);
  if (pts.size() < 3) throw InputError("the stroke has fewer than three distinct points");
  if (const auto crossing = crossing_edges(pts); !crossing.empty()) {
    const size_t e = static_cast<size_t>(crossing.front());
    throw InputError("the stroke crosses itself near " + format_point(0.5 * (pts[e] + pts[(e + 1) % pts.size()])) +
                     "; draw the silhouette as one loop");
  }
  const double area = signed_area(pts);
  const double per = perimeter(pts);
  if (std::abs(area) < 1e-3 * per * per) throw InputError("the stroke encloses almost no area");
  if (area < 0) std::reverse(pts.begin(), pts.end());
  return pts;
}

}  // namespace plushie::ops
