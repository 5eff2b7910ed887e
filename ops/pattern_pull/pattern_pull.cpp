#include "ops/pattern_pull/pattern_pull.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/op/params.hpp"

namespace plushie::ops {

PatternPullOperation::PatternPullOperation(int32_t patch, Eigen::Vector2d grab, Polyline2 drag)
    : patch_(patch), grab_(std::move(grab)), drag_(std::move(drag)) {}

std::unique_ptr<Operation> PatternPullOperation::from_input(const OpInput& in) {
  params::check_fields(in.params, {"op", "patch", "grab", "drag"}, in.path);
  const auto it = in.params.find("patch");
  if (it == in.params.end()) throw InputError(in.path + ".patch: missing (a piece's id, as pattern.json gives it)");
  if (!it->is_number_integer() || it->get<int64_t>() < 0 || it->get<int64_t>() > (int64_t{1} << 30))
    throw InputError(in.path + ".patch: not a piece id (a whole number from 0)");
  const Eigen::Vector2d grab = params::read_point(in.params, "grab", in.path, "u, v");
  if (!in.params.contains("drag")) throw InputError(in.path + ".drag: missing (the cursor's positions [[u, v], ...])");
  if (in.params["drag"].is_array() && in.params["drag"].empty()) throw InputError(in.path + ".drag: empty (no cursor position)");
  return std::make_unique<PatternPullOperation>(static_cast<int32_t>(it->get<int64_t>()), grab,
                                                params::read_stroke(in.params, "drag", in.path));
}

void PatternPullOperation::construct(Model& model) {
  if (model.pattern.patches.empty()) throw InputError("pattern-pull needs a model: the canvas is empty (create one first)");
  if (drag_.empty()) throw InputError("pattern-pull: the drag is empty (no cursor position)");
  const auto found = std::find_if(model.pattern.patches.begin(), model.pattern.patches.end(),
                                  [&](const Patch& p) { return p.id == patch_; });
  if (found == model.pattern.patches.end()) {
    std::string ids;
    for (const Patch& p : model.pattern.patches) ids += (ids.empty() ? "" : ", ") + std::to_string(p.id);
    throw InputError("pattern-pull: there is no piece " + std::to_string(patch_) + " (the pieces are " + ids + ")");
  }
  const Patch& patch = *found;
  // The boundary vertex nearest the grab, within 3% of the piece's size.
  Eigen::AlignedBox2d box;
  for (int32_t i = 0; i < patch.num_vertices(); ++i) box.extend(patch.uv(i));
  const double piece_size = box.diagonal().norm(), reach = 0.03 * piece_size;
  double best = INFINITY;
  std::vector<int32_t> loop_of;
  int32_t before = -1, after = -1;
  for (const auto& loop : patch.boundary_loops())
    for (size_t j = 0; j < loop.size(); ++j) {
      const double d = (patch.uv(loop[j]) - grab_).norm();
      if (d < best) {
        best = d;
        vertex_ = loop[j];
        before = loop[(j + loop.size() - 1) % loop.size()];
        after = loop[(j + 1) % loop.size()];
      }
    }
  if (vertex_ < 0 || best > reach)
    throw InputError("pattern-pull: no edge of piece " + std::to_string(patch_) + " within " + params::centimetres(reach) +
                     " (3% of its size) of the grab at (" + std::to_string(grab_.x()) + ", " + std::to_string(grab_.y()) + ")");
  const int32_t v3 = patch.vertex3d(vertex_);
  for (const Attachment& a : model.attachments)
    if (a.vertex == v3) throw InputError("pattern-pull: that edge is a thin part's base, held on the body; grab the part elsewhere");
  const Eigen::Vector2d start = patch.uv(vertex_);
  for (const auto& p : drag_)
    if ((p - start).norm() > piece_size)
      throw InputError("pattern-pull: the drag to (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                       ") goes farther than the piece's size (" + params::centimetres(piece_size) + ")");
  target_ = drag_.back();
  // "Along" is the way this piece's outline runs here, in 3D.
  const Eigen::Vector3d tangent = model.world(patch.vertex3d(after)) - model.world(patch.vertex3d(before));
  const double edge = model.edge_length > 0 ? model.edge_length : model.mesh.mean_rest_length();
  const Eigen::Vector2d d = target_ - start;
  edit_.emplace(model, v3, tangent, fit::peel_reach(d.norm(), edge));
  const auto& peeled = edit_->peeled();
  const auto me = std::find_if(peeled.begin(), peeled.end(), [&](const fit::PeeledVertex& pv) {
    return pv.patch == patch_ && pv.vertex == vertex_;
  });
  if (me == peeled.end()) throw NumericalError("pattern-pull: the grabbed vertex has no boundary frame");
  Eigen::Vector2d command(d.dot(me->along), d.dot(me->out));
  for (int k = 0; k < 6; ++k, command *= 0.5) {
    const std::string why = edit_->apply(model.pattern, command.x(), command.y());
    if (why.empty()) break;
    held_back_ = why;
    if (k == 5) command.setZero();
  }
  if (!model.mesh.face_stress.empty()) {
    model.mesh.face_origin.resize(model.mesh.tri.size());
    for (size_t f = 0; f < model.mesh.face_origin.size(); ++f) model.mesh.face_origin[f] = static_cast<int32_t>(f);
  }
  model.update_rest_lengths();
}

FitStatus PatternPullOperation::fit(Model& model) {
  // The pattern is the user's: the 3D shape only follows it, so one equilibrium is the whole op.
  FitStatus st;
  st.done = true;
  const double stayed = (model.pattern.patch(patch_).uv(vertex_) - target_).norm();
  st.error_mean = st.error_max = stayed;
  st.converged = held_back_.empty();
  if (!held_back_.empty()) st.note = "held back (" + held_back_ + "): the edge stayed " + params::centimetres(stayed) + " from the drag's end";
  return st;
}

void register_pattern_pull(OperationRegistry& registry) {
  using On = Refusal::On;
  registry.add("pattern-pull", "a piece's edge dragged in the 2D pattern, its seam partners following; the 3D shape follows by simulation",
               &PatternPullOperation::from_input,
               {
                   {On::Model, R"({"grab": [0, 0], "drag": [[1, 0]]})", "patch: missing"},
                   {On::Model, R"({"patch": -1, "grab": [0, 0], "drag": [[1, 0]]})", "not a piece id"},
                   {On::Model, R"({"patch": 77, "grab": [0, 0], "drag": [[1, 0]]})", "there is no piece 77"},
                   {On::Model, R"({"patch": 0, "drag": [[1, 0]]})", "grab: missing"},
                   {On::Model, R"({"patch": 0, "grab": [0, 0]})", "drag: missing"},
                   {On::Model, R"({"patch": 0, "grab": [0, 0], "drag": []})", "drag: empty"},
                   {On::Model, R"({"patch": 0, "grab": [0, 0], "drag": [[1, 0]], "view": {"yaw": 0}})", "view: unknown field"},
                   {On::Model, R"({"patch": 0, "grab": [500, 500], "drag": [[501, 500]]})", "no edge of piece 0"},
                   {On::EmptyCanvas, R"({"patch": 0, "grab": [0, 0], "drag": [[1, 0]]})", "canvas is empty"},
               });
}

}  // namespace plushie::ops
