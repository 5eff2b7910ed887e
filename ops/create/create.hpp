#pragma once
// The create operation (paper, section 3.2 "Creating a New Model"): a closed silhouette stroke on an
// empty canvas becomes two patches (front and back) sewn along the rim, inflated, and then fitted so that
// the inflated rim, seen in the stroke's view, lies on the stroke.
#include <array>
#include <memory>
#include <optional>

#include "engine/fit/outline_fitter.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/op/operation.hpp"
#include "engine/surgery/two_sided.hpp"

namespace plushie::ops {

struct CreateParams {
  // The fit's tuning (engine/fit/outline_fitter.hpp); create aligns the rim rigidly and takes the move's
  // uniform part out as a growth (fit.align_rigidly, fit.uniform_growth: set by the constructor).
  fit::FitParams fit;
  double realizable_max = 0.02;    // gaps above this fraction of the size are reported as not realizable
  int target_vertices = 1500;      // vertices of the model when the design sets no edge_length
  // A design whose vertex estimate from its area (4 A / (sqrt(3) h^2) for both sides; the mesher makes
  // about 2.2 x as many) exceeds 2 x this fits first on a mesh estimated at this many (0: never).
  int coarse_vertices = 3000;
  // The fit's target is the stroke low-passed at this fraction of its size (Gaussian sigma), whatever the
  // resolution: the hand's jitter is about 0.3% of the size.
  double target_smoothing = 0.005;
  double inflated_size = 0.763;    // the pattern is the silhouette / this (a pillow's inflated / cut size); 1: as drawn
};

// Turns a hand-drawn stroke into a clean closed counter-clockwise silhouette: drops repeated points,
// trims an overshooting end where the stroke crosses its own start, and checks that it is closed, simple
// and encloses an area. Throws InputError saying what is wrong.
Polyline2 prepare_silhouette(const Polyline2& raw);

class CreateOperation final : public Operation {
 public:
  CreateOperation(Polyline2 stroke, View view, CreateParams params = {});
  static std::unique_ptr<Operation> from_input(const OpInput& input);

  std::string_view name() const override { return "create"; }
  void construct(Model& model) override;
  FitStatus fit(Model& model) override;
  void while_settling(const Pattern& pattern) override;

  const Polyline2& silhouette() const { return silhouette_; }
  int remeshes() const { return remeshes_; }  // fit steps that meshed the patch afresh, the refinement included

 private:
  // --- The first mesh and the fit's end (create.cpp) ---
  // Puts the two sides into the model (install_two_sided: the old patches and seams replaced under the
  // same ids, positions set, compiled) and gives the fitter the new rim.
  void install(Model& model, TwoSided sides, const PlanarMesh& pm, const std::vector<Eigen::Vector3d>& world);
  // Ends the fit: converged when why is empty (within tolerance) or the gap is small enough to call the
  // shape realized; otherwise the note says where the stroke could not be reached.
  FitStatus finish(FitStatus st, const std::string& why) const;

  // --- A fit step on the engine's fitter (fit.cpp) ---
  FitStatus fit_step(Model& model);
  // The fit's error against the stroke as drawn, before its jitter was low-passed: the report's second gap.
  void add_input_error(FitStatus& st) const;
  // The pattern is meshed coarser than the design's edge length (a fine design's first level).
  bool coarse_level() const;
  // Ends this level: the fit (finish()), or on the coarse level a step that asks to settle, then refines.
  FitStatus end_level(FitStatus st, const std::string& why);

  // --- Meshing afresh (remesh.cpp) ---
  // A fresh mesh of the patch and its two sides, before it is placed in the model.
  struct FreshMesh {
    PlanarMesh pm;
    TwoSided sides;
  };
  // Meshes a moved outline afresh at that edge length; nothing when it cannot be meshed. Reads no model.
  std::optional<FreshMesh> mesh_outline(const std::vector<Eigen::Vector2d>& outline, double edge) const;
  // The fitter's remeshing step: meshes the moved outline afresh at pattern_edge_ (the old triangles
  // could not follow it). False, with the model untouched, when the outline cannot be meshed.
  bool remesh(Model& model, const Polyline2& outline, const std::vector<Eigen::Vector2d>& moved_uv);
  // Puts a fresh mesh in the model in place of the old one; it starts from the old shape, read at each new
  // vertex's place in the old patch as the step moved it (moved_uv: the old front vertices). from_coarser:
  // refine()'s finer mesh, whose start is smoothed.
  bool place(Model& model, FreshMesh fresh, const std::vector<Eigen::Vector2d>& moved_uv, bool from_coarser);
  // The fine level's outline: the fitted coarse outline at the fine spacing, low-passed.
  Polyline2 fine_outline(const Pattern& pattern) const;
  // Ends the coarse level: meshes the fitted outline at the design's edge length (or takes the mesh
  // while_settling() made), and the fit goes on there.
  FitStatus refine(Model& model, FitStatus st);

  // --- The stroke and the fit ---
  Polyline2 silhouette_;  // prepared stroke, view-plane cm, CCW
  View view_;
  CreateParams params_;
  double size_ = 0.0;     // the silhouette's bounding-box diagonal
  // The fitter, its target the stroke cleaned at target_smoothing (made by construct).
  std::optional<fit::OutlineFitter> fitter_;
  std::unique_ptr<PolygonDistance> stroke_;  // the stroke as prepared, not low-passed: the report's second gap

  // --- The mesh now ---
  std::vector<int32_t> rim_;  // front patch outline (CCW), = back patch vertex ids, = 3D ids
  int32_t front_id_ = 0, back_id_ = 1;
  std::array<int32_t, 2> seam_ids_{0, 1};
  double pattern_edge_ = 0.0;       // the edge length the pattern is meshed at now (coarse, then fine)
  double fine_pattern_edge_ = 0.0;  // ... and at the design's edge_length
  double cloth_edge_ = 0.0;         // the design's edge_length (3D, cm)
  int remeshes_ = 0;

  // --- The coarse level's end ---
  bool settled_ = false;  // the coarse level's end asked to settle: the next fit refines
  // The fine level's mesh as while_settling() made it (empty inside: the outline could not be meshed).
  std::optional<std::optional<FreshMesh>> fine_mesh_;
};

void register_create(OperationRegistry& registry);

}  // namespace plushie::ops
