// Meshing a moved or refined outline afresh and putting the new mesh in place of the old one, the shape
// and stress carried over: the remeshing fit step, and the coarse level's end (refine, while_settling).
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/parallel.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/geom/outline_repair.hpp"
#include "engine/geom/surface_smoothing.hpp"
#include "engine/surgery/relocate.hpp"
#include "engine/surgery/two_sided.hpp"
#include "ops/create/create.hpp"
#include "ops/create/create_detail.hpp"

namespace plushie::ops {

using create_detail::mesher_budget;
using fit::scale_about_centroid;

Polyline2 CreateOperation::fine_outline(const Pattern& pattern) const {
  // The coarse outline's corners would show as kinks on the fine mesh: low-pass it at the coarse spacing
  // (Gaussian, sigma about half of it) over points at the fine spacing.
  const std::vector<Eigen::Vector2d> uv = pattern.patch(front_id_).all_uv();
  Polyline2 outline;
  for (int32_t v : rim_) outline.push_back(uv[v]);
  const double ratio = pattern_edge_ / fine_pattern_edge_;
  Polyline2 dense = resample_closed(outline, fine_pattern_edge_, 12);
  const int passes = std::clamp(static_cast<int>(std::lround(0.5 * ratio * ratio)), 1, 400);
  for (int pass = 0; pass < passes; ++pass) dense = smooth_closed(dense, 1.0);
  if (!is_simple_polygon(dense)) dense = outline;
  return dense;
}

void CreateOperation::while_settling(const Pattern& pattern) {
  // The coarse level is over: mesh the fine level while the solver settles the coarse shape it starts from.
  if (settled_ && !fine_mesh_) fine_mesh_ = mesh_outline(fine_outline(pattern), fine_pattern_edge_);
}

FitStatus CreateOperation::refine(Model& model, FitStatus st) {
  const std::vector<Eigen::Vector2d> uv = model.pattern.patch(front_id_).all_uv();
  // Meshed here unless while_settling() did it (a runner that does not settle).
  std::optional<FreshMesh> fresh =
      fine_mesh_ ? std::move(*fine_mesh_) : mesh_outline(fine_outline(model.pattern), fine_pattern_edge_);
  fine_mesh_.reset();
  settled_ = false;
  const double coarse_edge = pattern_edge_;
  pattern_edge_ = fine_pattern_edge_;
  if (!fresh || !place(model, std::move(*fresh), uv, true)) {
    // The model stays at the coarse resolution, not the design's: never a converged result.
    pattern_edge_ = coarse_edge;
    FitStatus failed = finish(st, "the fitted outline could not be meshed at the design's edge length");
    failed.converged = false;
    failed.note = "the fitted outline could not be meshed at the design's edge length " +
                  std::to_string(model.edge_length) + " cm; the model is the coarse one";
    return failed;
  }
  fitter_->start_level();  // a new fit at the fine level: its own iteration count, stall test and gains
  st.note = "refined to the design's edge length";
  st.refined = true;
  return st;
}

std::optional<CreateOperation::FreshMesh> CreateOperation::mesh_outline(const std::vector<Eigen::Vector2d>& moved_outline,
                                                                       double edge) const {
  // Moves along converging normals overshoot at concave parts and tips: the moved outline may cross
  // itself or pinch. Take the region it winds around, without the parts too narrow to sew at this
  // resolution, and space its points as the mesher wants them.
  try {
    Polyline2 outline = repair_outline(moved_outline, 0.5 * edge);
    if (outline.size() < 3) return std::nullopt;
    outline = resample_closed(outline, edge, 12);
    if (!is_simple_polygon(outline) || narrowest_part(outline, 2.0 * edge, 0.25 * edge).first < 0.25 * edge)
      return std::nullopt;
    const size_t budget = mesher_budget(signed_area(outline), edge, outline.size());
    FreshMesh fresh;
    fresh.pm = mesh_polygon(outline, edge, budget);
    fresh.sides = make_two_sided(fresh.pm, front_id_, back_id_);
    return fresh;
  } catch (const std::exception&) {
    return std::nullopt;  // Clipper, the mesher (its budget, CGAL's own checks) or a region in two parts
  }
}

bool CreateOperation::remesh(Model& model, const Polyline2& moved_outline,
                             const std::vector<Eigen::Vector2d>& moved_uv) {
  std::optional<FreshMesh> fresh = mesh_outline(moved_outline, pattern_edge_);
  return fresh && place(model, std::move(*fresh), moved_uv, false);
}

bool CreateOperation::place(Model& model, FreshMesh fresh, const std::vector<Eigen::Vector2d>& moved_uv,
                            bool from_coarser) {
  for (const auto& p : moved_uv)
    if (!p.allFinite()) return false;
  PlanarMesh& pm = fresh.pm;
  TwoSided& sides = fresh.sides;
  // Each new vertex starts where the old shape has its place in the old patch (as the step moved it):
  // the solver restarts next to its new equilibrium, as after a step that kept the triangles.
  const Patch& old_front = model.pattern.patch(front_id_);
  const Patch& old_back = model.pattern.patch(back_id_);
  const auto old_tris = old_front.triangles();
  const double area_before = old_front.area();
  const Relocation on_old = relocate(moved_uv, old_tris, pm.vertices, pm.triangles, 2.0 * pattern_edge_);
  std::vector<Eigen::Vector3d> world(sides.num_vertices3d);
  const int32_t n = static_cast<int32_t>(pm.vertices.size());
  par::parallel_for(0, n, 1024, [&](const par::Range& r) {
    for (int32_t i = r.begin(); i != r.end(); ++i) {
      const auto& t = old_tris[on_old.triangle[i]];
      const Eigen::Vector3d f = world_on(model, old_front, t, on_old.weights[i]);
      const Eigen::Vector3d b = world_on(model, old_back, t, on_old.weights[i]);  // the back is the front's mirror: same indices
      if (sides.back_v3[i] == i) {
        world[i] = 0.5 * (f + b);  // a rim vertex: both sides meet there
      } else {
        world[i] = f;
        world[sides.back_v3[i]] = b;
      }
    }
  });
  // Each new face lies on the old face under its centroid: the solver carries that face's stress over.
  const std::map<int32_t, int32_t> old_faces = first_faces(model.pattern);
  install(model, std::move(sides), pm, world);
  const std::map<int32_t, int32_t> new_faces = first_faces(model.pattern);
  std::vector<int32_t>& origin = model.mesh.face_origin;
  origin.assign(model.mesh.num_faces(), -1);
  for (size_t j = 0; j < on_old.under.size(); ++j) {
    if (on_old.under[j] < 0) continue;
    origin[new_faces.at(front_id_) + j] = old_faces.at(front_id_) + on_old.under[j];
    origin[new_faces.at(back_id_) + j] = old_faces.at(back_id_) + on_old.under[j];  // the back's triangles are the front's, mirrored
  }
  const double growth = std::sqrt(std::abs(model.pattern.patch(front_id_).area() / area_before));
  if (std::isfinite(growth) && std::abs(growth - 1.0) > 1e-3) scale_about_centroid(model.mesh, growth);
  if (from_coarser) {
    // Refined from a coarser mesh: the shape read off it is flat on each coarse triangle, and pressure on a
    // flat facet is balanced by nothing. Diffuse the facets away over about their width: the fine level
    // then starts nearer its equilibrium (docs/history.md).
    const double ratio = std::sqrt(static_cast<double>(pm.triangles.size()) / old_tris.size());
    smooth_facets(model.mesh, std::clamp(static_cast<int>(std::lround(ratio * ratio)), 1, 200));
  }
  ++remeshes_;
  return true;
}

}  // namespace plushie::ops
