#pragma once
// What the create operation's files share (construct, the fit, the remeshing); not part of its interface.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/sim_mesh.hpp"
#include "engine/op/params.hpp"
#include "ops/create/create.hpp"

namespace plushie::ops {

// The move a fit step makes of the front patch, and the patch it starts from: fit.cpp works it out,
// apply_move.cpp applies it.
struct CreateOperation::FitMove {
  std::vector<Eigen::Vector2d> uv0;       // the front patch before the step
  std::vector<Eigen::Vector2d> outline0;  // its outline, in rim_ order
  std::vector<Eigen::Vector2d> move;      // each outline vertex's move
  std::vector<Eigen::Vector2d> base;      // where the relaxation starts: uv0, grown by the uniform part
  bool scaled = false;                    // base is grown (not uv0)
  std::vector<Eigen::Vector2d> full_outline, full_uv;  // the first try, the whole move: what a remesh meshes
};

}  // namespace plushie::ops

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

// Scales the 3D mesh by s about its centroid: the stuffed shape of a pattern scaled by s is the old shape
// scaled by s, so the solver restarts next to its new equilibrium after the pattern grew.
inline void scale_about_centroid(SimMesh& m, double s) {
  double c[3] = {0, 0, 0};
  const int32_t n = m.num_vertices();
  for (int32_t v = 0; v < n; ++v) {
    c[0] += m.x[v];
    c[1] += m.y[v];
    c[2] += m.z[v];
  }
  for (double& ci : c) ci /= std::max(1, n);
  for (int32_t v = 0; v < n; ++v) {
    m.x[v] = static_cast<float>(c[0] + s * (m.x[v] - c[0]));
    m.y[v] = static_cast<float>(c[1] + s * (m.y[v] - c[1]));
    m.z[v] = static_cast<float>(c[2] + s * (m.z[v] - c[2]));
  }
}

}  // namespace plushie::ops::create_detail
