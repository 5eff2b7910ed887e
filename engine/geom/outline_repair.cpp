#include "engine/geom/outline_repair.hpp"

#include <clipper.hpp>

#include <cmath>

namespace plushie {

namespace {

// Clipper works on integers: steps of 1e-6 of the outline's size, relative to its first point, so the
// outline's place in the plane costs no precision.
struct Frame {
  Eigen::Vector2d origin;
  double scale;
  ClipperLib::IntPoint to(const Eigen::Vector2d& p) const {
    return {static_cast<ClipperLib::cInt>(std::llround((p.x() - origin.x()) * scale)),
            static_cast<ClipperLib::cInt>(std::llround((p.y() - origin.y()) * scale))};
  }
  Eigen::Vector2d from(const ClipperLib::IntPoint& q) const {
    return origin + Eigen::Vector2d(static_cast<double>(q.X), static_cast<double>(q.Y)) / scale;
  }
};

ClipperLib::Paths offset(const ClipperLib::Paths& in, double delta, double arc_tolerance) {
  ClipperLib::ClipperOffset off;
  off.ArcTolerance = arc_tolerance;
  off.AddPaths(in, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  off.Execute(out, delta);
  return out;
}

}  // namespace

Polyline2 repair_outline(const Polyline2& moved, double width) {
  if (moved.size() < 3) return {};
  for (const auto& p : moved)
    if (!p.allFinite()) return {};
  const double size = bounding_box(moved).diagonal().norm();
  if (!(size > 0) || !std::isfinite(size)) return {};
  const Frame frame{moved.front(), 1e6 / size};
  ClipperLib::Path path;
  for (const auto& p : moved) path.push_back(frame.to(p));
  ClipperLib::Paths region;
  ClipperLib::SimplifyPolygon(path, region, ClipperLib::pftNonZero);
  // Opening (in, then out) drops slivers; closing (out, then in) fills cracks. Arcs within 1% of the radius.
  const double r = 0.5 * width * frame.scale;
  if (r > 0) {
    const double tol = std::max(1.0, 0.01 * r);
    region = offset(region, -r, tol);
    region = offset(region, r, tol);
    region = offset(region, r, tol);
    region = offset(region, -r, tol);
  }
  const ClipperLib::Path* best = nullptr;
  double best_area = 0.0;
  for (const auto& p : region) {
    const double a = ClipperLib::Area(p);  // > 0: an outer loop (counter-clockwise)
    if (a > best_area) {
      best_area = a;
      best = &p;
    }
  }
  if (!best) return {};
  Polyline2 out;
  for (const auto& q : *best) out.push_back(frame.from(q));
  return out;
}

}  // namespace plushie
