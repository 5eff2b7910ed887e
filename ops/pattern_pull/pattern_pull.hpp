#pragma once
// The pattern-pull operation (paper, section 2.2, Figure 9): a piece's boundary grabbed in the 2D pattern
// and dragged, with the same peeling fall-off as the 3D pull (engine/fit/peeling.hpp). The grabbed
// vertex goes where the drag ends; its seam partners move by the same amount in their own boundary
// frames, the seam kept equal in length, so the pattern stays sewable; the 3D shape follows by
// simulation. docs/ops/pattern-pull.md.
#include <memory>
#include <optional>

#include "engine/fit/peeling.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/op/operation.hpp"

namespace plushie::ops {

class PatternPullOperation final : public Operation {
 public:
  // patch: its id; grab and drag in that patch's own (u, v), cm.
  PatternPullOperation(int32_t patch, Eigen::Vector2d grab, Polyline2 drag);
  static std::unique_ptr<Operation> from_input(const OpInput& input);

  std::string_view name() const override { return "pattern-pull"; }
  void construct(Model& model) override;
  FitStatus fit(Model& model) override;

  int32_t grabbed_vertex() const { return vertex_; }  // the pattern vertex of `patch`
  const fit::PeelingEdit& edit() const { return *edit_; }

 private:
  int32_t patch_;
  Eigen::Vector2d grab_;
  Polyline2 drag_;
  int32_t vertex_ = -1;
  Eigen::Vector2d target_{0, 0};
  std::optional<fit::PeelingEdit> edit_;
  std::string held_back_;  // why the edit was held back short of the target (empty: it was not)
};

void register_pattern_pull(OperationRegistry& registry);

}  // namespace plushie::ops
