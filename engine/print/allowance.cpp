// Seam allowance: the sewing loops offset outward with Clipper (libpolyclipping), round joins, so that
// every point of the cut line is the allowance away from the sewing line. The only Clipper unit.
#include <clipper.hpp>

#include <algorithm>
#include <cmath>

#include "engine/print/print.hpp"

namespace plushie::print {

namespace {
constexpr double kScale = 1e5;  // Clipper works on integers: 0.1 micrometre steps, cm up to 9e13
}

std::vector<Polyline2> offset_loops(const std::vector<Polyline2>& loops, double distance) {
  ClipperLib::Paths in;
  for (const auto& loop : loops) {
    ClipperLib::Path path;
    for (const auto& p : loop)
      path.emplace_back(static_cast<ClipperLib::cInt>(std::llround(p.x() * kScale)),
                        static_cast<ClipperLib::cInt>(std::llround(p.y() * kScale)));
    in.push_back(std::move(path));
  }
  ClipperLib::ClipperOffset offset;
  offset.ArcTolerance = 0.0005 * kScale;  // round joins within 5 micrometres of a true arc
  offset.AddPaths(in, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  offset.Execute(out, distance * kScale);
  std::vector<Polyline2> result;
  for (const auto& path : out) {
    Polyline2 loop;
    for (const auto& q : path) loop.emplace_back(double(q.X) / kScale, double(q.Y) / kScale);
    result.push_back(std::move(loop));
  }
  // Outer loops (counter-clockwise, positive area) first, the largest first; then holes.
  std::stable_sort(result.begin(), result.end(),
                   [](const Polyline2& a, const Polyline2& b) { return signed_area(a) > signed_area(b); });
  return result;
}

}  // namespace plushie::print
