#pragma once
// What the create operation's files share (construct, the remeshing); not part of its interface.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/op/params.hpp"
#include "ops/create/create.hpp"

namespace plushie::ops::create_detail {

// Vertices of a pillow (front and back) meshed at edge length `edge` over a region of `area`: an
// equilateral mesh of edge h has about 2 A / (sqrt(3) h^2) vertices per patch.
inline double pillow_vertex_estimate(double area, double edge) { return 4.0 * area / (std::sqrt(3.0) * edge * edge); }

// The most vertices the mesher may make for one patch: well above the estimate (it refines near the
// outline and at narrow parts), never above the engine's limit.
inline size_t mesher_budget(double area, double edge, size_t outline_points) {
  return static_cast<size_t>(std::min<double>(params::kMaxVertices, 4.0 * pillow_vertex_estimate(area, edge) +
                                                                         4.0 * static_cast<double>(outline_points) + 1000));
}

}  // namespace plushie::ops::create_detail
