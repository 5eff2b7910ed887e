#pragma once
// The pull operation (paper, sections 2.1 and 3.2 "Pull", Figure 16): a seam vertex grabbed in the view
// and dragged. Its target is the cursor on the plane through the vertex that contains the seam's tangent
// and faces the viewer most; the displacement, in the vertex's frame (the seam's tangent, the surface
// normal), moves the vertex's pattern copies in their own boundary frames, and the seam around it
// follows with the peeling fall-off (engine/fit/peeling.hpp); the interiors relax, the rest lengths
// follow, and simulation and adjustment iterate until the vertex reaches its target. docs/ops/pull.md.
//
// A drag is a sequence of targets. Each target's edit is computed from the drag's start pattern with the
// fall-off of that target's distance, so the result depends on where the cursor is, not on the path it
// took: `plushie run` applies the last one; PullDrag (below) follows every cursor position warm from the
// last state, as the designer does while the mouse moves.
#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "engine/fit/peeling.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/op/operation.hpp"
#include "engine/op/runner.hpp"

namespace plushie::ops {

// What a grab finds: the seam vertex, its frame and the plane its targets lie on.
struct PullGrab {
  int32_t vertex = -1;                       // 3D vertex
  Eigen::Vector3d start{0, 0, 0};            // its world position when grabbed
  Eigen::Vector3d tangent{1, 0, 0}, normal{0, 0, 1};  // the seam's direction, the surface normal (unit, orthogonal)
  Eigen::Vector3d plane_normal{0, 0, 1};     // the target plane: through start, containing the tangent
  double model_size = 0.0, edge = 0.0;
};

// The visible seam vertex nearest `grab` (view-plane cm) within 3% of the model's size, and its frame.
// Throws InputError when there is none.
PullGrab grab_seam_vertex(const Model& model, const View& view, const Eigen::Vector2d& grab);
// Where the cursor (view-plane cm) meets the grab's plane, world cm. Throws InputError when that is more
// than the model's size from the grabbed vertex.
Eigen::Vector3d pull_target(const PullGrab& g, const View& view, const Eigen::Vector2d& cursor);

class PullOperation final : public Operation {
 public:
  PullOperation(Eigen::Vector2d grab, Polyline2 drag, View view);
  static std::unique_ptr<Operation> from_input(const OpInput& input);

  std::string_view name() const override { return "pull"; }
  void construct(Model& model) override;
  FitStatus fit(Model& model) override;

  // What one target's fit learnt, for the next target of the same drag to start from: the edit it
  // ended with, what it aimed at (in the grabbed vertex's frame) and its secant model.
  struct Learnt {
    Eigen::Vector2d command{0, 0}, want{0, 0};
    Eigen::Matrix2d effect = Eigen::Matrix2d::Identity();
  };
  // For a drag followed target by target (PullDrag): the grab and the start pattern are given, and
  // what the last target learnt (null: nothing yet).
  PullOperation(std::shared_ptr<const PullGrab> grab, std::shared_ptr<const Pattern> start, Eigen::Vector2d cursor, View view,
                std::optional<Learnt> learnt = std::nullopt, fit::PeelingEdit::Relaxers* relaxers = nullptr);
  Learnt learnt() const;

  const PullGrab& grabbed() const { return *grab_; }
  const fit::PeelingEdit& edit() const { return *edit_; }
  // The edit applied: (along the seam, outward), cm in each copy's boundary frame.
  const Eigen::Vector2d& command() const { return command_; }

 private:
  FitStatus finish(bool converged, double error, std::string note) const;
  Eigen::Vector2d grab_point_{0, 0};
  Polyline2 drag_;
  View view_;
  std::shared_ptr<const PullGrab> grab_;
  std::shared_ptr<const Pattern> start_pattern_;  // the drag's start (a drag's later targets)
  std::optional<Learnt> prior_;
  fit::PeelingEdit::Relaxers* relaxers_ = nullptr;  // the drag's, kept across its targets
  Eigen::Vector3d target_{0, 0, 0};
  std::optional<fit::PeelingEdit> edit_;
  Eigen::Vector2d command_{0, 0};  // the edit applied: (along, out), cm
  // The fit's secant model: the vertex's move in its frame per unit of edit, and the last measure.
  Eigen::Matrix2d effect_ = Eigen::Matrix2d::Identity();
  Eigen::Vector2d last_at_{0, 0}, last_command_{0, 0};
  bool have_last_ = false;
  double best_error_ = INFINITY, tolerance_ = 0.0;
  int steps_ = 0, since_best_ = 0;
};

// A drag in progress: the start model and the grab kept, each new cursor position reached from the start
// pattern, warm from the last state reached (its positions and the solver's stress; the solver's
// factorization is made afresh for each target, its symbolic analysis too). Not thread-safe: one caller.
class PullDrag {
 public:
  // Throws InputError when `grab` finds no seam vertex.
  PullDrag(const Model& start, Eigen::Vector2d grab, View view);
  // The model for this cursor position (a new one supersedes: `cancel` stops the run under way, which
  // then throws Cancelled and leaves the last state as it was).
  OpReport to(const Eigen::Vector2d& cursor, const RunOptions& options = {});
  const Model& state() const { return last_; }
  const Eigen::Vector2d& command() const { return command_; }  // the last target's edit (PullOperation::command)
  const PullGrab& grabbed() const { return *grab_; }

 private:
  Model start_, last_;
  View view_;
  std::shared_ptr<const PullGrab> grab_;
  std::shared_ptr<const Pattern> start_pattern_;
  Eigen::Vector2d command_{0, 0};
  std::optional<PullOperation::Learnt> learnt_;
  fit::PeelingEdit::Relaxers relaxers_;
};

void register_pull(OperationRegistry& registry);

}  // namespace plushie::ops
