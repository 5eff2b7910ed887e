// The fit (docs/ops/create.md, steps 6 and 7) on the engine's outline fitter (engine/fit/, docs/fitter.md):
// the whole rim of the front patch fitted to the cleaned stroke, the back kept its mirror image, the rim
// aligned rigidly and the move's uniform part taken as a growth. What is create's own: the report's gap
// to the stroke as drawn, the coarse level's end and refinement, and the remeshing of the two sides.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "ops/create/create.hpp"

namespace plushie::ops {

FitStatus CreateOperation::fit(Model& model) {
  FitStatus st = fit_step(model);
  // The mesh itself is moved only once, at the end, so the solver's warm start stays in its own frame.
  if (st.done) fitter_->apply_alignment(model);
  return st;
}

FitStatus CreateOperation::fit_step(Model& model) {
  FitStatus st = fitter_->measure(model);
  add_input_error(st);
  // The coarse level's end, whatever the reason, is where the fine level starts.
  if (coarse_level() && settled_) return refine(model, st);
  if (std::optional<std::string> why = fitter_->end(st)) return end_level(st, *why);
  const fit::Remesher remesher = [this](Model& m, const Polyline2& outline, const std::vector<Eigen::Vector2d>& moved_uv) {
    return remesh(m, outline, moved_uv);
  };
  if (std::optional<FitStatus> moved = fitter_->move(model, st, remesher)) return *moved;
  return end_level(st, "the outline cannot move further without crossing itself or folding the patch");
}

void CreateOperation::add_input_error(FitStatus& st) const {
  // The rim as the fitter judged it, against the stroke as drawn (before its jitter was low-passed).
  const Polyline2& compared = fitter_->last_compared();
  st.input_error_mean = 0.0;
  st.input_error_max = 0.0;
  for (const Eigen::Vector2d& p : compared) {
    const double d = stroke_->distance(p);
    st.input_error_mean += d;
    st.input_error_max = std::max(st.input_error_max, d);
  }
  st.input_error_mean /= static_cast<double>(compared.size());
  const PolygonDistance compared_distance(compared);
  for (const auto& q : stroke_->polygon()) st.input_error_max = std::max(st.input_error_max, compared_distance.distance(q));
}

bool CreateOperation::coarse_level() const { return pattern_edge_ > fine_pattern_edge_ * (1.0 + 1e-9); }

FitStatus CreateOperation::end_level(FitStatus st, const std::string& why) {
  if (!coarse_level()) return finish(st, why);
  // At the coarse level's end, the fine mesh is made while the coarse shape settles (the fine level then
  // starts nearer its equilibrium): this step leaves the model as it is.
  settled_ = true;
  st.settle = true;
  return st;
}

}  // namespace plushie::ops
