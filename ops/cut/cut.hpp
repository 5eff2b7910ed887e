#pragma once
// The cut operation (paper, sections 2.1 and 3.2 "Cut"): a stroke that starts outside the model, crosses
// it and ends outside, swept along the view direction, cuts the model; what lies right of the stroke as
// drawn is removed, and a flat patch, the cross-section unrolled, closes each loop of the cut, sewn to
// the cut edges of every patch it meets (one seam per run on one patch). The body's patches are cut by
// the pattern-surgery layer (engine/surgery/cut_pattern, cross_section; docs/surgery.md).
#include <memory>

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
  Polyline2 stroke_;  // view-plane cm, as drawn (repeated points dropped)
  View view_;
  std::vector<int32_t> rim_;  // the cut's rim: the new 3D vertices along every loop
};

void register_cut(OperationRegistry& registry);

}  // namespace plushie::ops
