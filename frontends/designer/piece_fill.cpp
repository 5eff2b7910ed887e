#include "frontends/designer/piece_fill.hpp"

#include <algorithm>
#include <stdexcept>

#include "engine/geom/mesher.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie::designer {

PieceShape piece_shape(const Patch& patch) {
  PieceShape shape;
  const std::vector<Eigen::Vector2d> uv = patch.all_uv();
  for (const auto& q : uv) shape.box.extend(q);
  for (const auto& loop : patch.boundary_loops()) {
    std::vector<Eigen::Vector2d> pts;
    pts.reserve(loop.size());
    for (int32_t i : loop) pts.push_back(uv[i]);
    shape.loops.push_back(std::move(pts));
  }
  if (shape.loops.size() == 1 && shape.loops[0].size() >= 3 && is_simple_polygon(shape.loops[0])) {
    Polyline2 outline = shape.loops[0];
    if (signed_area(outline) < 0) std::reverse(outline.begin(), outline.end());
    try {
      // An edge as long as the piece: only the mesher's angle bound adds points.
      const double edge = std::max(shape.box.diagonal().norm(), 1e-6);
      const PlanarMesh m = mesh_polygon(outline, edge, 8 * outline.size() + 1000);
      for (const auto& t : m.triangles) shape.fill.push_back({m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]});
    } catch (const std::exception&) {
      shape.fill.clear();  // the piece's own triangles below
    }
  }
  if (shape.fill.empty())
    for (const auto& t : patch.triangles()) shape.fill.push_back({uv[t[0]], uv[t[1]], uv[t[2]]});
  return shape;
}

}  // namespace plushie::designer
