#pragma once
// The paper's simulation cycle (section 3.1): one pressure step along the faces' normals, then
// `stretch_iterations` stretch-only edge iterations, repeated until the shape stops drifting; then a
// projection that removes the residual stretch the cycle leaves.
//
// Why alpha is relative: the paper's alpha = 0.02 is a length. On a disc of radius 1 cm that is far
// more than the edge step can undo in ten iterations (edges end up to +198% long), and it would behave
// differently at every resolution. Here alpha = pressure_step x mean rest length, so each cycle moves a
// vertex by the same fraction of an edge at any mesh size.
//
// Why a projection at the end: at the cycle's equilibrium each pressure step is undone by the edge step,
// which needs a residual stretch roughly proportional to alpha (docs/solver.md gives the figures). The
// stuffed shape is the limit alpha -> 0. Reaching it by shrinking alpha is slow, because the shape creeps
// by at most alpha per cycle; instead, once the cycle has converged, stretch sweeps without pressure
// (over-relaxed, `projection_beta`) pull the over-long edges back until none exceeds stretch_limit. On the
// bear this takes 400 to 1,500 sweeps and ends at the same volume as the slow anneal
// (1,291 vs 1,284 cm^3, the anneal stopping at 1.8% stretch instead of 3%).
//
// Convergence: every `window` cycles the solver compares the positions with those at the window's start.
// At the equilibrium each cycle still moves vertices by about alpha, but the net drift tends to 0; the
// cycle has converged when the largest drift per cycle over a window is below drift_tolerance x alpha.
#include <cstdint>
#include <vector>

#include "engine/core/sim_mesh.hpp"
#include "engine/sim/solver.hpp"
#include "engine/sim/workspace.hpp"

namespace plushie {

struct PaperCycleParams {
  double pressure_step = 0.02;    // alpha as a fraction of the mean rest length
  double beta = 1.0;              // weight of the edge step within a cycle (paper: 1)
  int stretch_iterations = 10;    // edge iterations per cycle (paper: 10)
  bool gauss_seidel = false;      // colour-by-colour sweeps instead of Jacobi iterations in the cycle
  int window = 20;                // cycles between drift measurements
  double drift_tolerance = 0.1;  // the cycle has converged when drift per cycle < drift_tolerance x alpha
  double stretch_limit = 0.03;    // the projection stops once no edge is longer than rest x (1 + this)
  double projection_beta = 1.9;   // over-relaxation of the projection's sweeps
  int max_projection_sweeps = 20000;
  int max_cycles = 20000;         // per equilibrium, a guard against non-termination
};

class PaperCycleSolver final : public Solver {
 public:
  explicit PaperCycleSolver(PaperCycleParams params = {}) : params_(params) {}
  std::string_view name() const override { return "paper-cycle"; }

  // Starts a new equilibrium search on mesh (after a compile or a rest-length change) from its current
  // shape. warm: the rest lengths changed a little since the last run (a fit step); the shape then
  // resumes from the cycle's own equilibrium, i.e. the projection's pull-back is added back onto the
  // current positions, so the cycle needs a few windows instead of re-inflating the stretch it carries.
  // (Resuming from the projected shape at a smaller pressure step was measured and is slower: the shape
  // creeps by at most alpha per cycle.)
  void reset(SimMesh& mesh, bool warm = false) override;
  // One cycle: pressure then the edge iterations.
  void cycle(SimMesh& mesh);
  // Runs at most `budget` cycles; stops early on convergence. Throws NumericalError on NaN.
  SimStatus run(SimMesh& mesh, int64_t budget) override;
  const SimStatus& status() const override { return status_; }
  const PaperCycleParams& params() const { return params_; }

 private:
  PaperCycleParams params_;
  SimWorkspace ws_;
  float alpha_ = 0.0f;
  SimStatus status_;
  bool cycle_converged_ = false;
  int since_snapshot_ = 0;
  std::vector<float> sx_, sy_, sz_;
  std::vector<float> pull_x_, pull_y_, pull_z_;  // cycle equilibrium minus projected shape, per vertex
  void snapshot(const SimMesh& mesh);
  double max_drift(const SimMesh& mesh) const;
  void project(SimMesh& mesh, int64_t budget);
};

}  // namespace plushie
