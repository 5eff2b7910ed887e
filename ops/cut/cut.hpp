#pragma once
// The cut operation (paper, sections 2.1 and 3.2 "Cut"): a stroke that starts outside the model, crosses
// it and ends outside, swept along the view direction, cuts the model; what lies right of the stroke as
// drawn is removed, and a flat patch, the cross-section unrolled, closes each loop of the cut, sewn to
// the cut edges of every patch it meets (one seam per run on one patch). The body's patches are cut by
// the pattern-surgery layer (engine/surgery/cut_pattern, cross_section; docs/surgery.md), and the cut is
// fitted with the engine's outline fitter so that its stuffed rim lies on the swept stroke.
#include <memory>

#include <map>
#include <optional>

#include "engine/fit/outline_fitter.hpp"
#include "engine/geom/laplacian.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/op/operation.hpp"

namespace plushie::ops {

class CutOperation final : public Operation {
 public:
  CutOperation(Polyline2 stroke, View view);
  static std::unique_ptr<Operation> from_input(const OpInput& input);

  std::string_view name() const override { return "cut"; }
  void construct(Model& model) override;
  FitStatus fit(Model& model) override;

 private:
  // Thin parts follow their base (docs/ops/part.md): each part's vertices take its base's side, a base
  // the stroke crosses is refused. Returns the attachments of the parts that stay (old 3D ids).
  std::vector<Attachment> keep_or_remove_thin_parts(const Model& model, std::vector<double>& sides) const;
  // Sets up the fit once the cut model is compiled (caps: the patches from first_cap_id on).
  void prepare_fit(Model& model, int32_t first_cap_id);
  // The rim's view-plane distances to the stroke: mean and largest (the report's fit error).
  std::pair<double, double> rim_gaps(const Model& model) const;
  // Each cap's outline moved along itself to the lengths of the body's cut edges it is sewn to, its
  // interior relaxed after it: every seam's two sides stay of one length after a fit step.
  void resize_caps(Model& model);

  Polyline2 stroke_;  // view-plane cm, as drawn (repeated points dropped)
  View view_;
  std::vector<int32_t> rim_;  // the cut's rim: the new 3D vertices along every loop
  double size_ = 0.0;         // the cut model's bounding-box diagonal
  // The fit (docs/ops/cut.md, step 7): one fitter per stretch of a body patch's cut edges, its target the
  // stroke seen in the cut's view; the caps keep still and are re-sized after each step.
  std::vector<fit::OutlineFitter> fitters_;
  std::vector<uint8_t> fitted_;  // per fitter: its fit has ended
  std::vector<int32_t> cap_ids_;
  std::map<std::pair<int32_t, int32_t>, std::array<int32_t, 3>> cut_edge_;  // (3D a, 3D b) -> (body patch id, a, b)
  std::map<int32_t, LaplacianRelaxer> cap_relaxers_;
};

void register_cut(OperationRegistry& registry);

}  // namespace plushie::ops
