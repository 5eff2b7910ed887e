// The create operation's frame: construction from the design's input, the first mesh and the two sides
// (construct), the end-of-fit report, and the registration. The stroke's cleaning is in silhouette.cpp,
// the fit steps in fit.cpp and apply_move.cpp, the meshing afresh in remesh.cpp.
#include "ops/create/create.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/core/error.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/op/params.hpp"
#include "engine/surgery/two_sided.hpp"
#include "ops/create/create_detail.hpp"

namespace plushie::ops {

using create_detail::mesher_budget;
using create_detail::pillow_vertex_estimate;

CreateOperation::CreateOperation(Polyline2 stroke, View view, CreateParams params)
    : silhouette_(prepare_silhouette(stroke)), view_(view), params_(params) {
  size_ = bounding_box(silhouette_).diagonal().norm();
  // A free model drifts and turns as a rigid body, and a pillow's first step is mostly growth.
  params_.fit.align_rigidly = true;
  params_.fit.uniform_growth = true;
}

std::unique_ptr<Operation> CreateOperation::from_input(const OpInput& in) {
  params::check_fields(in.params, {"op", "stroke", "view"}, in.path);
  return std::make_unique<CreateOperation>(params::read_stroke(in.params, "stroke", in.path), in.view);
}

void CreateOperation::construct(Model& model) {
  if (!model.pattern.patches.empty())
    throw InputError("create needs an empty canvas: the design already has a model (create must be the first op)");
  const double area = signed_area(silhouette_);
  const double per = perimeter(silhouette_);

  // Resolution: the edge length that gives target_vertices by pillow_vertex_estimate.
  double h = model.edge_length;
  if (h <= 0) h = std::sqrt(4.0 * area / (std::sqrt(3.0) * params_.target_vertices));
  auto estimate = [&](double edge) { return pillow_vertex_estimate(area, edge); };
  if (estimate(h) > params::kMaxVertices)
    throw InputError("edge_length " + std::to_string(h) + " cm gives about " + std::to_string(int64_t(estimate(h))) +
                     " vertices, more than the limit of " + std::to_string(int64_t(params::kMaxVertices)));

  // The stroke low-passed (Gaussian, standard deviation sigma, as 32 passes of (1/4, 1/2, 1/4) over points
  // sigma / 4 apart); the raw stroke where that would make it cross itself.
  auto smoothed_at = [&](double sigma) {
    Polyline2 dense = resample_closed(silhouette_, sigma / 4.0, 64);
    for (int pass = 0; pass < 32; ++pass) dense = smooth_closed(dense, 1.0);
    return is_simple_polygon(dense) ? dense : resample_closed(silhouette_, sigma / 4.0, 64);
  };
  // The fit's target: the stroke cleaned of the hand's jitter at a scale of the stroke itself, the same
  // for every edge length (docs/ops/create.md, step 2).
  const double target_sigma = params_.target_smoothing * size_;
  // The outline a level is meshed from: the fabric cannot follow details smaller than an edge, so it is
  // low-passed at half the edge length too.
  auto mesh_at = [&](double edge) {
    Polyline2 outline = resample_closed(smoothed_at(std::max(target_sigma, 0.5 * edge)), edge, 12);
    if (!is_simple_polygon(outline))
      throw InputError("the stroke has parts narrower than the edge length " + std::to_string(edge) +
                       " cm; draw it wider or set a smaller edge_length");
    // A part much narrower than an edge makes the mesher refine down to its width (vertex counts
    // explode) and cannot be sewn at this resolution anyway.
    const auto [width, where] = narrowest_part(outline, 2.0 * edge, 0.25 * edge);
    if (width < 0.25 * edge) {
      const Eigen::Vector2d at = outline[static_cast<size_t>(where)];
      throw InputError("the stroke has a part only " + std::to_string(width) + " cm wide near (" +
                       std::to_string(at.x()) + ", " + std::to_string(at.y()) + "), under a quarter of the edge length " +
                       std::to_string(edge) + " cm; draw it wider or set a smaller edge_length");
    }
    const size_t budget = mesher_budget(area, edge, outline.size());
    try {
      return mesh_polygon(outline, edge, budget);
    } catch (const std::length_error&) {
      throw InputError("meshing the stroke at edge length " + std::to_string(edge) + " cm needs more than " +
                       std::to_string(budget) + " vertices (it has very narrow parts); draw it wider or set a smaller edge_length");
    }
  };
  // A fine model fits its outline first on a coarse mesh, where a fit step is cheap, and then once or
  // twice at its own edge length (refine()); a stroke the coarse mesh cannot follow (a part narrower than
  // its edge) is fitted at the fine edge length from the start.
  PlanarMesh pm;
  if (model.edge_length > 0 && params_.coarse_vertices > 0 && estimate(h) > 2.0 * params_.coarse_vertices) {
    const double coarse_h = std::sqrt(4.0 * area / (std::sqrt(3.0) * params_.coarse_vertices));
    try {
      pm = mesh_at(coarse_h);
      h = coarse_h;
    } catch (const InputError&) {
      pm = mesh_at(h);
    }
  } else {
    pm = mesh_at(h);
  }
  if (model.edge_length <= 0) {
    // The mesher's edges come out shorter than its bound: correct once from the count it produced.
    const double n3 = 2.0 * pm.vertices.size() - per / h;
    if (n3 > 0) {
      h *= std::sqrt(n3 / params_.target_vertices);
      pm = mesh_at(h);
    }
    model.edge_length = h;
  }

  // The pattern is cut larger than the silhouette: a sewn flat pattern inflates to a smaller outline (two
  // discs to 0.763 of their radius, the Mylar balloon), so the first stuffed shape lands near the stroke
  // and the fit corrects only how this outline's shrink differs from a disc's.
  if (params_.inflated_size > 0 && params_.inflated_size != 1.0) {
    const Eigen::Vector2d c = bounding_box(silhouette_).center();
    for (auto& v : pm.vertices) v = c + (v - c) / params_.inflated_size;
  }

  pattern_edge_ = params_.inflated_size > 0 ? h / params_.inflated_size : h;
  fine_pattern_edge_ = pattern_edge_ * model.edge_length / h;
  cloth_edge_ = model.edge_length;
  front_id_ = model.pattern.next_patch_id++;
  back_id_ = model.pattern.next_patch_id++;
  seam_ids_ = {model.pattern.next_seam_id, model.pattern.next_seam_id + 1};
  model.pattern.next_seam_id += 2;
  TwoSided sides = make_two_sided(pm, front_id_, back_id_);
  // The flat two-sided mesh in the plane through the world origin facing the viewer; the mesh's own
  // origin is the stroke's centre, so its float positions stay precise however far away it was drawn.
  {
    const Eigen::Vector2d c = bounding_box(silhouette_).center();
    model.origin = view_.to_world(c.x(), c.y(), 0.0);
  }
  std::vector<Eigen::Vector3d> flat(sides.num_vertices3d);
  for (size_t i = 0; i < pm.vertices.size(); ++i)
    flat[i] = flat[sides.back_v3[i]] = view_.to_world(pm.vertices[i].x(), pm.vertices[i].y(), 0.0);
  fitter_.emplace(smoothed_at(target_sigma), true, view_, params_.fit, size_);
  stroke_ = std::make_unique<PolygonDistance>(silhouette_);
  remeshes_ = 0;
  install(model, std::move(sides), pm, flat);
}

void CreateOperation::install(Model& model, TwoSided sides, const PlanarMesh& pm, const std::vector<Eigen::Vector3d>& world) {
  rim_ = sides.rim;
  install_two_sided(model, std::move(sides), pm.vertices, world, seam_ids_);
  // The whole rim, the back following as the front's mirror image; a fold blames the rim within about 2.3
  // of the mesh's edges (on the coarse level too).
  fit::FitRun run;
  run.patch = front_id_;
  run.vertices = rim_;
  run.closed = true;
  run.mirror_patch = back_id_;
  run.fold_reach = 3.0 * model.edge_length * pattern_edge_ / fine_pattern_edge_;
  fitter_->set_run(model, std::move(run));
}

FitStatus CreateOperation::finish(FitStatus st, const std::string& why) const {
  st.done = true;
  st.converged = why.empty() || st.error_max <= params_.realizable_max * size_;
  st.note = why;
  if (!st.converged)
    st.note = "not realizable with two patches: " + fitter_->diagnosis(st, why, 2.0 * fine_pattern_edge_, cloth_edge_);
  return st;
}

// Registers create with the inputs it must refuse and what its message says (the transactions test
// checks each refusal).
void register_create(OperationRegistry& registry) {
  using On = Refusal::On;
  registry.add("create", "a closed silhouette stroke on an empty canvas: two patches sewn at the rim, inflated and fitted",
               &CreateOperation::from_input,
               {
                   {On::EmptyCanvas, R"({})", "stroke: missing"},
                   {On::EmptyCanvas, R"({"stroke": 5})", "not a list of [x, y] points"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, "a"], [1, 1]]})", "is not a number"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [0, 0], [0, 0]]})", "too small"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [0, 0], [1, 1]]})", "fewer than three distinct points"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, 1], [2, 2], [3, 3]]})", "encloses almost no area"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [10, 10], [10, 0], [0, 10]]})", "crosses itself"},
                   {On::EmptyCanvas, R"({"stroke": [[5, 0], [3.5, 3.5], [0, 5], [-3.5, 3.5], [-5, 0]]})", "not closed"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, 0], [1, 1]], "bogus": true})", "bogus: unknown field"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, 0], [1, 1]], "view": "up"})", "view: not an object"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1e9, 0], [1, 1]]})", "outside the limit"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [5000, 0], [5000, 0.001], [0, 0.001]]})", "almost no area"},
                   {On::Model, R"({"stroke": [[3, 0], [0, 3], [-3, 0], [0, -3]]})", "empty canvas"},
               });
}

}  // namespace plushie::ops
