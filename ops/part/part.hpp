#pragma once
// The part operation (paper, sections 2.1 and 3.2 "Creation of a Part"): a stroke that starts and ends on
// the model is the silhouette of a new part. Its ends are placed on the body (engine/query), the stroke is
// projected onto the plane through them that faces the viewer as much as it can, and the part is built in
// that plane:
//   thin (ears, tails): a closed two-patch pocket whose base line, between the ends, is held on the body's
//   surface by attachments (Model::attachments: per base vertex a body triangle and weights, re-read
//   whenever the body moves), its pattern length that of the line on the stuffed body;
//   fat (arms, legs): docs/ops/part.md says what is built.
// Then fitted with the engine's outline fitter (base held) so its silhouette in the op's view lies on the
// stroke. docs/ops/part.md.
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "engine/fit/outline_fitter.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/op/operation.hpp"
#include "engine/op/runner.hpp"
#include "engine/query/surface_query.hpp"

namespace plushie::ops {

enum class PartKind { Fat, Thin };

class PartOperation final : public Operation {
 public:
  // name: empty for part-N (N one more than the model's parts).
  PartOperation(Polyline2 stroke, View view, PartKind kind, std::string name = {});
  static std::unique_ptr<Operation> from_input(const OpInput& input);

  std::string_view name() const override { return "part"; }
  void construct(Model& model) override;
  FitStatus fit(Model& model) override;

  const std::string& part_name() const { return name_; }

 private:
  // The stroke's ends placed on the body and the part's plane: through both, facing the viewer as much
  // as it can; the stroke projected onto it (x along the base from P0, y across).
  struct Placement {
    SurfaceHit h0, h1;
    Eigen::Vector3d p0, p1, toward, e1, n, e2;
    double chord = 0.0, edge = 0.0, body_size = 0.0;
    Polyline2 flat;
  };
  Placement place_ends(const Model& model, const SurfaceQuery& seen) const;
  void construct_thin(Model& model);
  void construct_fat(Model& model);
  // The fit of the front's stroke side (the base held), the back its mirror.
  void start_fit(Model& model, const std::vector<int32_t>& base_vertices, bool reversed, bool two_way);

  Polyline2 stroke_;  // view-plane cm, as drawn (repeated points dropped)
  View view_;
  PartKind kind_;
  std::string name_;
  int32_t front_id_ = -1, back_id_ = -1;
  double size_ = 0.0;  // the stroke's bounding-box diagonal: the fit's tolerances are fractions of it
  std::optional<fit::OutlineFitter> fitter_;
};

// Both candidates of one part stroke, fat and thin, each built and fitted on its own copy of the model,
// at once (two tasks: engine/core/parallel.hpp `beside`): what the designer offers as two thumbnails.
// Each holds the model with that part and its report, or, where that kind is refused, why.
struct PartCandidate {
  PartKind kind = PartKind::Thin;
  std::optional<Model> model;
  OpReport report;
  std::string refused;
};
std::array<PartCandidate, 2> part_candidates(const Model& model, const Polyline2& stroke, const View& view,
                                             const std::string& name, const RunOptions& options = {});

void register_part(OperationRegistry& registry);

}  // namespace plushie::ops
