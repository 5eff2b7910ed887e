#pragma once
// The outline fitter (docs/fitter.md): after each equilibrium, moves a run of one patch's outline so that
// the simulated outline, seen in a view, comes to lie on a target curve. It measures the gaps, judges
// them at a physical scale, decides when to stop, smooths and damps the move, spreads it over the patch
// (equation 4 on the displacement), holds it back where it would break the patch, and asks its caller to
// mesh the patch afresh where the triangles cannot follow. Create fits the whole rim to the silhouette
// with alignment and uniform growth; a part, cut or pull fits an open run with the rest held.
//
// What it reads and writes: the run's patch's uv (and a seam partner's: a mirrored patch, or the partner
// vertices along their own seam frame), the model's rest lengths, and, with uniform growth, the whole
// 3D mesh scaled about its centroid. Everything runs on the calling thread; no result depends on the
// thread count.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/core/view.hpp"
#include "engine/geom/laplacian.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/op/operation.hpp"

namespace plushie::fit {

struct FitParams {
  int max_iterations = 20;         // fit steps per level before giving up (the paper reports about 20)
  int smooth_every = 5;            // Gaussian smoothing of the run every this many steps (paper: 5)
  double smooth_weight = 0.5;      // blend of the (1/4, 1/2, 1/4) smoothing
  double tolerance_mean = 0.003;   // converged: mean gap below this fraction of the size ...
  double tolerance_max = 0.012;    // ... and the largest gap below this fraction
  int gap_smoothing_passes = 2;    // at least this many (1/4, 1/2, 1/4) passes over the gaps along the run
  double gap_smoothing_length = 0.017;  // ... and as many as spread a gap over this fraction of the size
  int stall_iterations = 4;        // give up when the mean gap has not improved by 2% for this many steps
  double stall_gain = 0.0;         // ... nor by this fraction of the size (0: only the 2% count)
  double min_area_ratio = 0.1;     // a step may not shrink a pattern triangle below this x its meshed area
  double remesh_below = 0.5;       // a step held back to less than this fraction of its move remeshes (0: never)
  // The gaps are low-passed along the run at this fraction of the size (Gaussian sigma) before they are
  // judged: a compressed seam crimps in waves a few centimetres long, as a sewn toy's does.
  double compare_smoothing = 0.04;
  // Only for a closed run with nothing held: the rim aligned rigidly with the target in the view plane
  // before the gaps are measured, and the move's uniform part taken out as a growth of the whole patch.
  bool align_rigidly = false;
  bool uniform_growth = false;
  // The target is reached both ways: the error also counts each target point's distance to the run, and a
  // target point the run has not reached asks the nearest run vertex to grow (a silhouette's tips). Off:
  // only the run's distance to the target counts, for a target that goes on beyond the run (a cut's
  // stroke, which runs past the model, seen edge-on as the cut's rim).
  bool two_way = true;
};

// What the fitter moves: a run of outline vertices of one patch, in the boundary's order (the patch's
// inside on the left, as a counter-clockwise outline has it). closed: the whole outline loop, else an
// open stretch of it whose ends stay put. Every other vertex of the patch's boundary is held, and so are
// the vertices listed in `held`. The seam partners of the vertices it moves follow them: the partner
// patch given as `mirror_patch` (two_sided's back: vertex i the mirror image of the run patch's vertex
// i) is kept the exact mirror; any other partner vertex moves by the same displacement in its own seam's
// frame (along the seam and across it), and its patch's interior is relaxed after it, so both sides of
// every seam keep their lengths.
struct FitRun {
  int32_t patch = 0;
  std::vector<int32_t> vertices;
  bool closed = true;
  std::vector<int32_t> held;
  int32_t mirror_patch = -1;
  // Patches whose vertices do not follow as seam partners: their operation keeps them sewable itself (a
  // cut's cap, re-sized to the body's cut edges after each step).
  std::vector<int32_t> still_partners;
  // Run vertices within this distance (pattern cm) of a triangle that a move folds are held back with it;
  // 0: 2.3 x the run's mean edge.
  double fold_reach = 0.0;
};

// Scales the 3D mesh by s about its centroid: the stuffed shape of a pattern scaled by s is the old shape
// scaled by s, so the solver restarts next to its new equilibrium after the pattern grew.
void scale_about_centroid(SimMesh& mesh, double s);

// What one step leaves the next (and what a level's start resets).
struct FitState {
  int iteration = 0;
  double best_mean = INFINITY;
  int since_best = 0;
  Polyline2 last_rim;                        // the last step's rim in the view (aligned)
  std::vector<double> last_step, last_gain;  // ... its smoothed gaps and the gains they were moved by
  double last_uniform_demand = 0.0, last_uniform_move = 0.0;  // the last step's uniform growth, cm
  Eigen::Vector2d worst_point{0, 0};         // view-plane place of the largest gap in the last measure
  Eigen::Matrix2d align_rot = Eigen::Matrix2d::Identity();  // view plane: p -> align_rot p + align_shift
  Eigen::Vector2d align_shift = Eigen::Vector2d::Zero();
};

// Meshes the run's patch afresh with its outline at `outline` (the whole move, where the old triangles
// could not follow it; moved_uv: the old patch as the move left it) and puts it in the model; the caller
// then calls set_run() with the new mesh. False, with the model untouched, when it cannot.
using Remesher = std::function<bool(Model&, const Polyline2& outline, const std::vector<Eigen::Vector2d>& moved_uv)>;

class OutlineFitter {
 public:
  // target: view-plane cm, closed (counter-clockwise) or open (in the run's order); size: the length the
  // tolerances are fractions of (create: the stroke's bounding-box diagonal).
  OutlineFitter(Polyline2 target, bool closed, View view, FitParams params, double size);
  OutlineFitter(OutlineFitter&&) noexcept;
  OutlineFitter& operator=(OutlineFitter&&) noexcept;
  ~OutlineFitter();

  // The run the next steps move: after construct, and after each remeshing. Takes the patch's triangles'
  // areas now as the meshed ones (the fold check's floor) and the run's spacing along it.
  void set_run(const Model& model, FitRun run);
  // A level's start (the first mesh, a finer mesh): its own step count, stall test and gains.
  void start_level();

  // One fit step, in three parts: measure (counts a step; the gaps and the report's error), then end()
  // (why the level should end: "" when converged, a reason when it stalled or ran out of steps; nothing
  // while it goes on), then move(): the move applied to the pattern (or remeshed), or nothing when every
  // try breaks the patch and it cannot be remeshed.
  FitStatus measure(const Model& model);
  std::optional<std::string> end(const FitStatus& st);
  std::optional<FitStatus> move(Model& model, const FitStatus& st, const Remesher& remesh = {});
  // measure, end and move in one: done when the level ended (converged or not, with the why in note).
  FitStatus step(Model& model, const Remesher& remesh = {});

  // Moves the 3D mesh by the rigid alignment found (once, when the fit is done: the solver's warm start
  // stays in its own frame meanwhile). Nothing without align_rigidly.
  void apply_alignment(Model& model) const;
  // A stopped fit's note when the gap stays large: how far and where, and what the target has there (a
  // tip sharper than stuffed cloth can be, a notch, or a part only a few cloth edges wide). reach: the
  // arc over which the target's bend is measured (two pattern edges); cloth_edge: the design's edge length.
  std::string diagnosis(const FitStatus& st, const std::string& why, double reach, double cloth_edge) const;

  const FitState& state() const { return state_; }
  const FitParams& params() const { return params_; }
  const PolygonDistance& target() const { return target_; }
  const FitRun& run() const { return run_; }
  // The last measure's run as the fit judged it (its gaps low-passed at compare_smoothing, laid off from
  // the target): what an operation compares with its raw input.
  const Polyline2& last_compared() const { return compared_; }
  double size() const { return size_; }
  // A level's step count (the smoothing cadence counts it).
  int iteration() const { return state_.iteration; }

 private:
  struct Move;
  class FoldCheck;
  Polyline2 seen_run(const Model& model);
  void align_rigidly(Polyline2& rim2d);
  Polyline2 compared(const Polyline2& rim2d, const std::vector<double>& gap) const;
  void add_unreached_target(const Polyline2& rim2d, std::vector<double>& gap) const;
  std::vector<double> smooth_gaps(const Polyline2& outline0, const std::vector<double>& gap) const;
  void damp_oscillations(const Polyline2& rim2d, std::vector<double>& step);
  std::vector<Eigen::Vector2d> outline_move(const Polyline2& outline0, const std::vector<double>& step) const;
  void split_uniform(Move& m);
  std::vector<Eigen::Vector2d> relaxed(const Move& m, const Polyline2& outline) const;
  FitStatus commit(Model& model, const Move& m, const std::vector<Eigen::Vector2d>& uv, const std::vector<double>& scale,
                   FitStatus st);
  void follow_partners(Model& model, const std::vector<Eigen::Vector2d>& uv0, const std::vector<Eigen::Vector2d>& uv);
  double part_width(const Eigen::Vector2d& tip, double reach) const;
  bool nothing_held() const { return run_.closed && run_.held.empty(); }

  PolygonDistance target_;
  View view_;
  FitParams params_;
  double size_ = 0.0;
  FitRun run_;
  std::vector<uint8_t> free_;        // per run vertex: 0 where held
  std::vector<double> run_spacing_;  // arc-length fraction of each run vertex when meshed
  std::vector<double> tri_area0_;    // the patch's triangle areas when meshed, in triangles() order
  std::optional<LaplacianRelaxer> relaxer_;
  std::vector<double> gap_;          // the last measure's gaps, one per run vertex (> 0: grow)
  Polyline2 rim2d_;                  // ... the run as seen
  Polyline2 compared_;               // ... and as compared
  std::map<int32_t, LaplacianRelaxer> partner_relaxers_;  // per partner patch (not the mirror), by id
  FitState state_;
};

}  // namespace plushie::fit
