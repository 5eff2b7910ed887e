#pragma once
// The create operation (paper, section 3.2 "Creating a New Model"): a closed silhouette stroke on an
// empty canvas becomes two patches (front and back) sewn along the rim, inflated, and then fitted so that
// the inflated rim, seen in the stroke's view, lies on the stroke.
#include <array>
#include <memory>
#include <optional>

#include "engine/geom/laplacian.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/op/operation.hpp"
#include "engine/surgery/two_sided.hpp"

namespace plushie::ops {

struct CreateParams {
  int max_iterations = 20;         // fit iterations before giving up (the paper reports about 20)
  int smooth_every = 5;            // Gaussian smoothing of the outline every this many iterations (paper: 5)
  double smooth_weight = 0.5;      // blend of the (1/4, 1/2, 1/4) smoothing
  double tolerance_mean = 0.003;   // converged: mean gap below this fraction of the stroke's size ...
  double tolerance_max = 0.012;    // ... and the largest gap below this fraction
  double realizable_max = 0.02;    // gaps above this fraction of the size are reported as not realizable
  int gap_smoothing_passes = 2;    // at least this many (1/4, 1/2, 1/4) passes over the gaps along the outline
  double gap_smoothing_length = 0.017;  // ... and as many as spread a gap over this fraction of the size
  int stall_iterations = 4;        // give up when the mean gap has not improved by 2% for this many steps
  double min_area_ratio = 0.1;     // a fit step may not shrink a pattern triangle below this x its meshed area
  int target_vertices = 1500;      // vertices of the model when the design sets no edge_length
  // A design whose vertex estimate from its area (4 A / (sqrt(3) h^2) for both sides; the mesher makes
  // about 2.2 x as many) exceeds 2 x this fits first on a mesh estimated at this many (0: never).
  int coarse_vertices = 3000;
  double remesh_below = 0.5;       // a fit step held back to less than this fraction of its move remeshes the patch (0: never)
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
  // same ids, positions set, compiled) and resets the fit's per-mesh state.
  void install(Model& model, TwoSided sides, const PlanarMesh& pm, const std::vector<Eigen::Vector3d>& world);
  // Starts a level's fit (the first mesh, the fine level): its own iteration count, stall test and gains.
  void start_level();
  // Ends the fit: converged when why is empty (within tolerance) or the gap is small enough to call the
  // shape realized; otherwise the note says where the stroke could not be reached.
  FitStatus finish(FitStatus st, const std::string& why) const;
  // The width of the stroke's part whose tip is at `tip`, as the largest circle inside it within reach
  // of the tip (a broad part: about 2 x reach).
  double part_width(const Eigen::Vector2d& tip, double reach) const;

  // --- A fit step, in the order fit_step() takes them (fit.cpp) ---
  struct FitMove;  // the move a step makes of the front patch (create_detail.hpp)
  // One fit iteration: measure, decide whether to stop, work out the move and apply it.
  FitStatus fit_step(Model& model);
  // The simulated rim seen in the view, rigidly aligned with the stroke (align_rigidly).
  Polyline2 aligned_rim(const Model& model);
  // Updates the view-plane rigid transform that best maps the rim onto the stroke and applies it to rim2d.
  void align_rigidly(Polyline2& rim2d);
  // Moves the mesh by that transform (once, when the fit is done).
  void apply_alignment(Model& model) const;
  // Each rim vertex's signed gap to the stroke (> 0: grow) and the fit error from them.
  FitStatus measure_gaps(const Polyline2& rim2d, std::vector<double>& gap);
  // The gaps the other way, from the stroke to the rim: grows the rim vertex nearest to a stroke point
  // the rim has not reached, and counts that distance in the largest gap.
  void add_unreached_stroke(const Polyline2& rim2d, FitStatus& st, std::vector<double>& gap);
  // The pattern is meshed coarser than the design's edge length (a fine design's first level).
  bool coarse_level() const;
  // Ends this level: the fit (finish()), or on the coarse level a step that asks to settle, then refines.
  FitStatus end_level(FitStatus st, const std::string& why);
  // Converged, stalled or out of iterations: the level's end; nothing while the fit goes on.
  std::optional<FitStatus> decide_end(const FitStatus& st);
  // The gaps low-passed along the outline (the simulated rim wrinkles where the cloth is compressed).
  std::vector<double> smooth_gaps(const std::vector<Eigen::Vector2d>& outline0, const std::vector<double>& gap) const;
  // Scales the outline moves (the smoothed gaps, one per rim vertex) down where the last step overshot.
  void damp_oscillations(const Polyline2& rim2d, std::vector<double>& step);
  // Each outline vertex's move: along its outward normal by its step, smoothed every few iterations,
  // the vertices kept at their arc-length spacing.
  std::vector<Eigen::Vector2d> outline_move(const std::vector<Eigen::Vector2d>& outline0, const std::vector<double>& step) const;
  // Takes the move's uniform part (growth about the centroid) out as a scaling of the whole patch, the
  // relaxation's start; the second step's growth corrected by the gain the first showed.
  void split_uniform(FitMove& m);

  // --- Applying the move (apply_move.cpp) ---
  // The patch with its outline at `outline`, the interior relaxed by equation 4 from m.base.
  std::vector<Eigen::Vector2d> relaxed(const FitMove& m, const std::vector<Eigen::Vector2d>& outline) const;
  // Tries the move, held back where it breaks the patch, and takes the first try that keeps it (or
  // remeshes); nothing when every try breaks it.
  std::optional<FitStatus> apply_move(Model& model, FitMove& m, const FitStatus& st);
  // Takes a step's patch into the model: the front's new positions, the back mirrored, the 3D shape
  // scaled by the growth, the rest lengths updated.
  FitStatus commit_step(Model& model, const std::vector<Eigen::Vector2d>& uv, const std::vector<double>& scale, FitStatus st);

  // --- Meshing afresh (remesh.cpp) ---
  // A fresh mesh of the patch and its two sides, before it is placed in the model.
  struct FreshMesh {
    PlanarMesh pm;
    TwoSided sides;
  };
  // Meshes a moved outline afresh at that edge length; nothing when it cannot be meshed. Reads no model.
  std::optional<FreshMesh> mesh_outline(const std::vector<Eigen::Vector2d>& outline, double edge) const;
  // A fit step that meshes the moved outline afresh at pattern_edge_ (the old triangles could not follow
  // it). False, with the model untouched, when the outline cannot be meshed.
  bool remesh(Model& model, const std::vector<Eigen::Vector2d>& outline, const std::vector<Eigen::Vector2d>& moved_uv);
  // Puts a fresh mesh in the model in place of the old one; it starts from the old shape, read at each new
  // vertex's place in the old patch as the step moved it (moved_uv: the old front vertices). from_coarser:
  // refine()'s finer mesh, whose start is smoothed.
  bool place(Model& model, FreshMesh fresh, const std::vector<Eigen::Vector2d>& moved_uv, bool from_coarser);
  // The fine level's outline: the fitted coarse outline at the fine spacing, low-passed.
  Polyline2 fine_outline(const Pattern& pattern) const;
  // Ends the coarse level: meshes the fitted outline at the design's edge length (or takes the mesh
  // while_settling() made), and the fit goes on there.
  FitStatus refine(Model& model, FitStatus st);

  // --- The stroke and the fit's target ---
  Polyline2 silhouette_;  // prepared stroke, view-plane cm, CCW
  View view_;
  CreateParams params_;
  double size_ = 0.0;     // the silhouette's bounding-box diagonal
  std::unique_ptr<PolygonDistance> target_;

  // --- The mesh now ---
  std::vector<int32_t> rim_;  // front patch outline (CCW), = back patch vertex ids, = 3D ids
  std::vector<double> rim_spacing_;  // arc-length fraction of each outline vertex when meshed
  std::vector<double> tri_area0_;    // front patch triangle areas when meshed, in triangles() order
  std::optional<LaplacianRelaxer> relaxer_;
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

  // --- What one fit step leaves the next ---
  Polyline2 last_rim_;  // the last step's aligned rim, its smoothed gaps and the gains they were moved by
  std::vector<double> last_step_, last_gain_;
  int iteration_ = 0;
  double best_mean_ = INFINITY;
  int since_best_ = 0;
  double last_uniform_demand_ = 0.0, last_uniform_move_ = 0.0;  // the last step's uniform growth, cm
  Eigen::Vector2d worst_point_{0, 0};  // view-plane position of the largest gap in the last fit
  Eigen::Matrix2d align_rot_ = Eigen::Matrix2d::Identity();  // view plane: p -> align_rot_ p + align_shift_
  Eigen::Vector2d align_shift_ = Eigen::Vector2d::Zero();
};

void register_create(OperationRegistry& registry);

}  // namespace plushie::ops
