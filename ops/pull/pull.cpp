#include "ops/pull/pull.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/op/params.hpp"
#include "engine/query/surface_query.hpp"

namespace plushie::ops {

namespace {


}  // namespace

PullGrab grab_seam_vertex(const Model& model, const View& view, const Eigen::Vector2d& grab) {
  PullGrab g;
  g.model_size = model.size();
  g.edge = model.edge_length > 0 ? model.edge_length : model.mesh.mean_rest_length();
  const double reach = 0.03 * g.model_size;
  // The seam vertices by their distance from the grab in the view plane; the nearest visible one.
  std::vector<uint8_t> on_seam(static_cast<size_t>(model.mesh.num_vertices()), 0);
  for (const Seam& seam : model.pattern.seams) {
    const Patch& p = model.pattern.patch(seam.sides[0].patch);
    for (int32_t i : seam.sides[0].vertices) on_seam[p.vertex3d(i)] = 1;
  }
  for (const Attachment& a : model.attachments)
    if (a.vertex >= 0 && a.vertex < model.mesh.num_vertices()) on_seam[a.vertex] = 0;  // held on the body
  std::vector<std::pair<double, int32_t>> near;
  for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) {
    if (!on_seam[v]) continue;
    const double d = (view.to_view(model.world(v)).head<2>() - grab).norm();
    if (d <= reach) near.push_back({d, v});
  }
  std::sort(near.begin(), near.end());
  const SurfaceQuery seen(model, view);
  const double depth_slack = std::max(g.edge, 0.01 * g.model_size);
  for (const auto& [d, v] : near) {
    const Eigen::Vector3d at = view.to_view(model.world(v));
    const SurfaceHit hit = seen.at(at.head<2>());
    if (hit.hit && hit.depth > at.z() + depth_slack) continue;  // behind the surface seen there
    g.vertex = v;
    break;
  }
  if (g.vertex < 0)
    throw InputError("pull: no visible seam within " + params::centimetres(reach) + " (3% of the model's size) of the grab at (" +
                     std::to_string(grab.x()) + ", " + std::to_string(grab.y()) + "); grab a seam line");
  g.start = model.world(g.vertex);
  // The surface normal: the area-weighted normals of the faces around the vertex.
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (const auto& t : model.mesh.tri)
    if (t[0] == g.vertex || t[1] == g.vertex || t[2] == g.vertex)
      n += (model.world(t[1]) - model.world(t[0])).cross(model.world(t[2]) - model.world(t[0]));
  // The seam's tangent: along a seam through the vertex (one where it is not an end, if there is one).
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const Seam& seam : model.pattern.seams) {
    const Patch& p = model.pattern.patch(seam.sides[0].patch);
    const auto& vs = seam.sides[0].vertices;
    for (size_t k = 0; k < vs.size(); ++k) {
      if (p.vertex3d(vs[k]) != g.vertex) continue;
      const size_t a = k == 0 ? 0 : k - 1, b = std::min(k + 1, vs.size() - 1);
      const Eigen::Vector3d along = model.world(p.vertex3d(vs[b])) - model.world(p.vertex3d(vs[a]));
      if (t.norm() == 0.0 || (k > 0 && k + 1 < vs.size())) t = along;
    }
  }
  if (n.norm() == 0.0 || t.norm() == 0.0) throw NumericalError("pull: the grabbed seam vertex has no normal or tangent");
  g.normal = n.normalized();

  g.tangent = (t - t.dot(g.normal) * g.normal);
  if (g.tangent.norm() < 1e-9) throw NumericalError("pull: the seam runs along the surface normal there");
  g.tangent.normalize();
  // The target plane contains the tangent and faces the viewer most: its normal the view direction made
  // orthogonal to the tangent (the surface normal where the seam points at the viewer).
  const Eigen::Vector3d toward = view.basis().col(2);
  const Eigen::Vector3d m = toward - toward.dot(g.tangent) * g.tangent;
  g.plane_normal = m.norm() > 1e-6 ? Eigen::Vector3d(m.normalized()) : g.normal;
  return g;
}

Eigen::Vector3d pull_target(const PullGrab& g, const View& view, const Eigen::Vector2d& cursor) {
  const Eigen::Vector3d toward = view.basis().col(2);
  const Eigen::Vector3d on_ray = view.to_world(cursor.x(), cursor.y(), 0.0);
  const double facing = toward.dot(g.plane_normal);
  // The plane faces the viewer (facing > 0) unless the seam points at the viewer: then the ray's
  // nearest point to the vertex on it.
  const double s = std::abs(facing) > 1e-6 ? (g.start - on_ray).dot(g.plane_normal) / facing : (g.start - on_ray).dot(toward);
  const Eigen::Vector3d target = on_ray + s * toward;
  const double far = (target - g.start).norm();
  if (!target.allFinite() || far > g.model_size)
    throw InputError("pull: the target at (" + std::to_string(cursor.x()) + ", " + std::to_string(cursor.y()) + ") is " +
                     params::centimetres(far) + " from the grabbed seam, more than the model's size (" + params::centimetres(g.model_size) + ")");
  return target;
}

PullOperation::PullOperation(Eigen::Vector2d grab, Polyline2 drag, View view)
    : grab_point_(std::move(grab)), drag_(std::move(drag)), view_(view) {}

PullOperation::PullOperation(std::shared_ptr<const PullGrab> grab, std::shared_ptr<const Pattern> start,
                             Eigen::Vector2d cursor, View view, std::optional<Learnt> learnt,
                             fit::PeelingEdit::Relaxers* relaxers)
    : drag_{std::move(cursor)},
      view_(view),
      grab_(std::move(grab)),
      start_pattern_(std::move(start)),
      prior_(std::move(learnt)),
      relaxers_(relaxers) {}

PullOperation::Learnt PullOperation::learnt() const {
  Learnt l;
  l.command = command_;
  l.want = Eigen::Vector2d((target_ - grab_->start).dot(grab_->tangent), (target_ - grab_->start).dot(grab_->normal));
  l.effect = effect_;
  return l;
}

std::unique_ptr<Operation> PullOperation::from_input(const OpInput& in) {
  params::check_fields(in.params, {"op", "grab", "drag", "view"}, in.path);
  const Eigen::Vector2d grab = params::read_point(in.params, "grab", in.path, "x, y");
  if (!in.params.contains("drag")) throw InputError(in.path + ".drag: missing (the cursor's positions [[x, y], ...])");
  if (in.params["drag"].is_array() && in.params["drag"].empty()) throw InputError(in.path + ".drag: empty (no cursor position)");
  return std::make_unique<PullOperation>(grab, params::read_stroke(in.params, "drag", in.path), in.view);
}

void PullOperation::construct(Model& model) {
  if (model.pattern.patches.empty()) throw InputError("pull needs a model: the canvas is empty (create one first)");
  if (drag_.empty()) throw InputError("pull: the drag is empty (no cursor position)");
  if (!grab_) grab_ = std::make_shared<const PullGrab>(grab_seam_vertex(model, view_, grab_point_));
  // Every cursor position is checked; the result is the last one's.
  for (const auto& c : drag_) target_ = pull_target(*grab_, view_, c);
  if (start_pattern_) model.pattern = *start_pattern_;  // the drag's start: same topology, the last state's shape
  const PullGrab& g = *grab_;
  edit_.emplace(model, g.vertex, g.tangent, fit::peel_reach((target_ - g.start).norm(), g.edge), relaxers_);
  tolerance_ = std::max(0.001 * g.model_size, 0.02 * g.edge);
  // The first move: the whole displacement, in the vertex's frame; or, on a drag's later target, the last
  // target's edit corrected through what its fit learnt of the cloth (its secant model). Held back where
  // a piece would fold.
  const Eigen::Vector3d d = target_ - g.start;
  Eigen::Vector2d want(d.dot(g.tangent), d.dot(g.normal));
  if (prior_) {
    effect_ = prior_->effect;
    want = prior_->command + effect_.inverse() * (want - prior_->want);
  }
  for (int k = 0; k < 6; ++k, want *= 0.5) {
    if (edit_->apply(model.pattern, want.x(), want.y()).empty()) {
      command_ = want;
      break;
    }
  }
  // Same faces as before: the solver's stored stress carries over (SimMesh::face_origin).
  if (!model.mesh.face_stress.empty()) {
    model.mesh.face_origin.resize(model.mesh.tri.size());
    for (size_t f = 0; f < model.mesh.face_origin.size(); ++f) model.mesh.face_origin[f] = static_cast<int32_t>(f);
  }
  model.update_rest_lengths();
}

FitStatus PullOperation::finish(bool converged, double error, std::string note) const {
  FitStatus st;
  st.done = true;
  st.converged = converged;
  st.error_mean = st.error_max = error;
  st.note = std::move(note);
  return st;
}

FitStatus PullOperation::fit(Model& model) {
  const PullGrab& g = *grab_;
  const Eigen::Vector3d e = target_ - model.world(g.vertex);
  const double err = e.norm();
  // The vertex in its frame (along the seam, outward) against the edit: both parts fitted, by Broyden's
  // secant updates of the edit's effect (along the seam the cloth slides, and a slide of the edit moves
  // the vertex by about a third as much; outward it follows nearly one to one).
  const Eigen::Vector3d moved = model.world(g.vertex) - g.start;
  const Eigen::Vector2d at(moved.dot(g.tangent), moved.dot(g.normal));
  const Eigen::Vector2d want((target_ - g.start).dot(g.tangent), (target_ - g.start).dot(g.normal));
  const Eigen::Vector2d r = want - at;
  ++steps_;
  if (r.norm() <= tolerance_) {
    if (err <= std::max(tolerance_, 0.01 * g.model_size)) return finish(true, err, "");
    // What is left lies across the seam: the edit moves a seam along its pieces, not across itself.
    return finish(false, err, "stayed " + params::centimetres(err) + " from its target, across the seam (the edit moves a seam along its pieces, not across itself)");
  }
  if (r.norm() < 0.98 * best_error_) {
    best_error_ = r.norm();
    since_best_ = 0;
  } else {
    ++since_best_;
  }
  const std::string stayed = "stayed " + params::centimetres(err) + " from its target";
  if (since_best_ >= 3 || steps_ >= 20)
    return finish(false, err, stayed + (steps_ >= 20 ? " after 20 steps" : " (it stopped getting closer)"));
  if (have_last_) {
    const Eigen::Vector2d dc = command_ - last_command_, dx = at - last_at_;
    if (dc.squaredNorm() > 0) effect_ += ((dx - effect_ * dc) * dc.transpose()) / dc.squaredNorm();
    // A secant from noise (an equilibrium that moved for its own reasons) is dropped.
    if (!(effect_.determinant() > 0.01) || effect_.cwiseAbs().maxCoeff() > 5.0) effect_ = Eigen::Matrix2d::Identity();
  }
  have_last_ = true;
  last_at_ = at;
  last_command_ = command_;
  Eigen::Vector2d step = effect_.inverse() * r;
  if (step.norm() > 4.0 * r.norm()) step *= 4.0 * r.norm() / step.norm();
  std::string why;
  for (int k = 0; k < 5; ++k, step *= 0.5) {
    why = edit_->apply(model.pattern, command_.x() + step.x(), command_.y() + step.y());
    if (why.empty()) {
      command_ += step;
      model.update_rest_lengths();
      FitStatus st;
      st.error_mean = st.error_max = err;
      return st;
    }
  }
  return finish(false, err, "the pattern cannot grow that far without a piece folding (" + why + "); " + stayed);
}

PullDrag::PullDrag(const Model& start, Eigen::Vector2d grab, View view) : start_(start), last_(start), view_(view) {
  if (start.pattern.patches.empty()) throw InputError("pull needs a model: the canvas is empty (create one first)");
  grab_ = std::make_shared<const PullGrab>(grab_seam_vertex(start, view, grab));
  start_pattern_ = std::make_shared<const Pattern>(start.pattern);
}

OpReport PullDrag::to(const Eigen::Vector2d& cursor, const RunOptions& options) {
  Model work = last_;
  PullOperation op(grab_, start_pattern_, cursor, view_, learnt_, &relaxers_);
  const OpReport rep = run_operation(work, op, options);
  last_ = std::move(work);
  command_ = op.command();
  learnt_ = op.learnt();
  return rep;
}

void register_pull(OperationRegistry& registry) {
  using On = Refusal::On;
  registry.add("pull", "a seam grabbed and dragged: the pattern grows there, with the peeling fall-off, until the seam reaches the cursor",
               &PullOperation::from_input,
               {
                   {On::Model, R"({"drag": [[5, 0]]})", "grab: missing"},
                   {On::Model, R"({"grab": [4, 0]})", "drag: missing"},
                   {On::Model, R"({"grab": [4, 0], "drag": []})", "drag: empty"},
                   {On::Model, R"({"grab": [4], "drag": [[5, 0]]})", "grab: not a point"},
                   {On::Model, R"({"grab": [4, 0], "drag": [[5, 0]], "bogus": 1})", "bogus: unknown field"},
                   {On::Model, R"({"grab": [0, 0], "drag": [[1, 0]]})", "no visible seam"},
                   {On::Model, R"({"grab": [4, 0], "drag": [[5, 0], [300, 0]]})", "more than the model's size"},
                   {On::EmptyCanvas, R"({"grab": [4, 0], "drag": [[5, 0]]})", "canvas is empty"},
               });
}

}  // namespace plushie::ops
