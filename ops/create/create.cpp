// The create operation's frame: construction from the design's input, the first mesh and the two sides
// (construct), the end-of-fit report, and the registration. The stroke's cleaning is in silhouette.cpp,
// the fit steps in fit.cpp and apply_move.cpp, the meshing afresh in remesh.cpp.
#include "ops/create/create.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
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

  // The fabric cannot follow details smaller than an edge; the jitter of a hand (or of a tablet) only
  // makes the outline ragged. Low-pass the stroke at half the edge length (Gaussian, sigma = h / 2, as
  // repeated (1/4, 1/2, 1/4) passes over points h / 8 apart) and fit to that.
  auto smoothed_at = [&](double edge) {
    Polyline2 dense = resample_closed(silhouette_, edge / 8.0, 64);
    for (int pass = 0; pass < 32; ++pass) dense = smooth_closed(dense, 1.0);
    return is_simple_polygon(dense) ? dense : resample_closed(silhouette_, edge / 8.0, 64);
  };
  Polyline2 smoothed;
  auto mesh_at = [&](double edge) {
    smoothed = smoothed_at(edge);
    Polyline2 outline = resample_closed(smoothed, edge, 12);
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
  const double fine_h = h;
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
  if (h != fine_h) smoothed = smoothed_at(fine_h);  // the fit's target: the stroke as the fine cloth can follow it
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
  install(model, std::move(sides), pm, flat);
  target_ = std::make_unique<PolygonDistance>(std::move(smoothed));
  align_rot_.setIdentity();
  align_shift_.setZero();
  remeshes_ = 0;
  start_level();
}

void CreateOperation::install(Model& model, TwoSided sides, const PlanarMesh& pm, const std::vector<Eigen::Vector3d>& world) {
  rim_ = sides.rim;
  install_two_sided(model, std::move(sides), pm.vertices, world, seam_ids_);
  const Pattern& pattern = model.pattern;
  const Patch& front = pattern.patch(front_id_);
  relaxer_.reset();  // factored when a step first moves this mesh's outline (a refined mesh may need none)
  tri_area0_.clear();
  for (const auto& t : front.triangles())
    tri_area0_.push_back(triangle_area(pm.vertices[t[0]], pm.vertices[t[1]], pm.vertices[t[2]]));
  Polyline2 outline;
  for (int32_t v : rim_) outline.push_back(pm.vertices[v]);
  rim_spacing_ = arc_length_fractions(outline);  // the same topology serves the mirrored back patch
}

void CreateOperation::start_level() {
  iteration_ = 0;
  best_mean_ = INFINITY;
  since_best_ = 0;
  last_uniform_demand_ = last_uniform_move_ = 0.0;
  last_rim_.clear();
}

FitStatus CreateOperation::finish(FitStatus st, const std::string& why) const {
  st.done = true;
  st.converged = why.empty() || st.error_max <= params_.realizable_max * size_;
  st.note = why;
  if (!st.converged) {
    std::ostringstream msg;
    msg.precision(3);
    msg << std::fixed << "not realizable with two patches: the model stays up to " << st.error_max
        << " cm from the stroke near (" << worst_point_.x() << ", " << worst_point_.y() << ") (" << why << "); ";
    // A tip is rounded by the stuffing (to about the cloth's local half-width), a notch is bridged by it.
    const double r = target_ ? bend_radius(target_->polygon(), worst_point_, 2.0 * fine_pattern_edge_) : -1.0;
    // A part only a few edges wide is the mesh's limit, not the cloth's: its tube has too few triangles
    // around to inflate (a 1 cm tail converges at edge length 0.15, not at 0.3).
    const double width = r > 0 ? part_width(worst_point_, 4.0 * cloth_edge_) : INFINITY;
    if (width < 4.0 * cloth_edge_)
      msg << "the part there is only about " << width << " cm wide, " << std::setprecision(1) << width / cloth_edge_
          << " edges of the cloth mesh; set edge_length to about " << std::setprecision(3) << width / 7.0
          << " cm or less, or draw it wider";
    else if (r > 0)
      msg << "the stroke's tip there (radius about " << r << " cm) is sharper than stuffed cloth can be; draw it blunter";
    else msg << "sharp concavities need more seams";
    st.note = msg.str();
  }
  return st;
}

double CreateOperation::part_width(const Eigen::Vector2d& tip, double reach) const {
  // The largest circle inside the stroke whose centre is within reach of the tip: inside a part of width
  // w longer than reach its radius is w / 2; in a broad body it is about reach.
  constexpr int kSteps = 24;
  double half = 0.0;
  for (int i = -kSteps; i <= kSteps; ++i)
    for (int j = -kSteps; j <= kSteps; ++j) {
      const Eigen::Vector2d off(reach * i / kSteps, reach * j / kSteps);
      if (off.norm() > reach) continue;
      const Eigen::Vector2d p = tip + off;
      if (target_->inside(p)) half = std::max(half, target_->distance(p));
    }
  return 2.0 * half;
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
