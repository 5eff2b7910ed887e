#pragma once
// The stuffed shape with a hard stretch limit per triangle, by the alternating direction method of
// multipliers (docs/solver.md). The same equilibrium as the tension-field energy (tension_field.hpp) in
// its stiff limit: the maximum-volume shape in which no triangle's principal stretch exceeds
// 1 + stretch_tolerance, compression and wrinkles free. Each triangle t carries a copy z_t of its
// deformation gradient F_t(x) that must lie in the allowed set C = {3x2 matrices with singular values
// <= s_max} (a convex set), and a scaled multiplier u_t. One iteration:
//
//   x   <- argmin_x  -p grad V(x_k) . x + (rho/2) sum_t A_t |F_t(x) - z_t + u_t|^2 + (rho mu / 2) |x - x_k|^2_M
//                    + (1/2) x^T Kb x
//          one solve with the rest cloth's cotangent Laplacian plus the seams' bending stiffness Kb
//          (factored once per rest shape)
//   z_t <- clamp the singular values of F_t(x) + u_t to s_max (closed form, per triangle)
//   u_t <- u_t + F_t(x) - z_t
//
// over-relaxed on a cold start (F_t(x) replaced by alpha F_t(x) + (1 - alpha) z_t in the last two lines,
// alpha = 1.5): the classic cheap speed-up of ADMM, a third fewer iterations from a flat pattern.
// Where the stress lags far behind the stretch (wrinkled cloth, the penalty holding the tension field
// back), rho is softened once per equilibrium (residual balancing, AdmmParams::rho_soft).
//
// At convergence F_t = z_t (the limit holds exactly, not up to a penalty's give), and rho u_t is the
// cloth's stress (first Piola-Kirchhoff), which balances the pressure. Why this beats the penalty: the
// stiffness of the linear solve is rho, about the membrane's own tension, not the 250 x tension a
// penalty needs to hold the stretch to 0.2%, and the Laplacian solve moves the whole cloth at once, so the
// iteration count barely grows with the mesh.
//
// The seams bend like a thin rod (kb/2 times the squared curvature of the seam line, kb = seam_bending x
// p R^4): sewn fabric is stiff along a seam, and without it the stretch-only membrane leaves the seam free
// to scallop and grow fins, which a fit then chases (docs/solver.md).
//
// Stopping rule (KKT): the force imbalance |p dV/dx_v - sum_t A_t (rho u_t) dF_t/dx_v - (Kb x)_v| relative to the
// pressure load p a_v, as an RMS over the cloth, below residual_tolerance, and the RMS distance of the
// triangles' F from the allowed set below stretch_residual_tolerance. A creeping shape carries unbalanced
// pressure and is not called converged.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/sim/solver.hpp"

namespace plushie {

struct AdmmParams {
  double stretch_tolerance = 0.0;             // the fabric's allowed stretch: 0 balloon film, ~0.03 fleece
  double rho_scale = 4.0;                     // rho in units of the membrane tension p R / 2 (unstable < 2)
  double residual_tolerance = 0.05;           // RMS force imbalance / pressure load
  double stretch_residual_tolerance = 1e-3;   // RMS distance of F from the allowed set (strain)
  // Bending stiffness of the seams, kb / (p R^4) (R: the model's size). Sewn fabric resists bending along
  // a seam; without it the seam of a balloon-film pillow has no stiffness against scalloping and fins.
  double seam_bending = 1e-5;
  // Over-relaxation alpha of a cold start (Boyd et al. 2011, 3.4.3): the z and u updates use
  // alpha F(x) + (1 - alpha) z_old. 1.5 takes about a third fewer iterations than plain ADMM (1) from
  // a flat pattern (docs/solver.md); 1.7 and above stall. A warm reset runs plain ADMM, which gets there
  // sooner from nearby.
  double over_relaxation = 1.5;
  // The substitutions read the factor's values rounded to float (half the memory traffic, the
  // substitutions' bound) and solve for the correction of the last iterate, K dx = b - K x_k: the
  // rounding error shrinks with dx and vanishes at the fixed point (same iterations and shape as with
  // doubles). Off, or a factor that does not contract the correction enough, uses the doubles.
  bool rounded_factor = true;
  double rounded_shortfall_limit = 0.1;       // |r - K dx| / |r| above which the doubles take over
  // Free vertices from which the factor is supernodal (with the project's parallel substitutions and the
  // rounded factor); below, CHOLMOD's simplicial factor and solve, faster for small meshes.
  int32_t supernodal_from = 10000;
  // The widest vectors the kernels may use, in doubles: 8 (AVX-512: the face pass eight faces at a time),
  // 4 (AVX2: the face pass four at a time, and the substitutions' kernels) or 2 (SSE2), as far as the
  // processor has them. The results are the same bits at any width.
  int max_lanes = 8;
  // Residual balancing: once per equilibrium, from the rho_balance_after-th iteration, when the force
  // imbalance (in units of residual_tolerance) exceeds rho_balance times the stretch residual (in units
  // of stretch_residual_tolerance), rho is scaled by rho_soft (one numeric refactorization), and stays so
  // for the later equilibria of the same cloth (a remesh too); back to rho_scale until the next cold
  // start if the stretch or the imbalance then doubles. Only on the supernodal path (supernodal_from);
  // a smaller mesh that meets the rule keeps rho, but a warm reset onto a finer mesh of the same cloth
  // starts softened (create's fine level after its coarse one), saving a factorization. rho_soft 1
  // turns it off.
  double rho_balance = 3.0;
  double rho_soft = 0.625;
  int64_t rho_balance_after = 32;
  // settle(): the equilibrium carried on to settle_tolerance times both tolerances, or settle_iterations
  // more iterations. Create settles its coarse level so (while it meshes the fine one): the fine level
  // then starts nearer its own equilibrium and needs fewer iterations there (docs/ops/create.md).
  double settle_tolerance = 0.2;
  int64_t settle_iterations = 600;
  int64_t max_iterations = 20000;             // guard
  // An equilibrium whose force imbalance has not fallen by 2% for plateau_iterations, while it is within
  // plateau_tolerance times its tolerance and the stretch within its own, is as settled as the cloth
  // gets: a long, evenly compressed rim buckles into crimps that swing the imbalance about its tolerance
  // (a hand-drawn round body at 250k vertices hovered at 1.0-1.25 x for 150 iterations). 0: off.
  int64_t plateau_iterations = 48;
  double plateau_tolerance = 1.5;
};

class AdmmSolver final : public Solver {
 public:
  explicit AdmmSolver(AdmmParams params = {});
  ~AdmmSolver() override;
  std::string_view name() const override { return "admm"; }
  void reset(SimMesh& mesh, bool warm = false) override;
  SimStatus run(SimMesh& mesh, int64_t budget) override;
  const SimStatus& status() const override { return status_; }
  void settle() override;
  void store_stress(SimMesh& mesh) const override;
  double stretch_residual() const { return stretch_residual_; }
  // The penalty now, relative to AdmmParams::rho_scale (rho_soft once residual balancing softened it), and
  // whether a softened penalty swung and was taken back since the last cold start.
  double rho_factor() const;
  bool rho_swung() const;
  // Whether the last equilibrium met the balancing rule (on a small mesh too, where rho stays): a warm
  // reset onto other triangles (a remesh, the fine level after a coarse one) then starts softened.
  bool stress_lagged() const;
  // Whether the substitutions read the rounded factor (false: off, not checked yet, or it fell short).
  bool uses_rounded_factor() const;
  // Faces at once in the face pass since the last reset (8, 4 or 2: AdmmParams::max_lanes and the processor).
  int face_lanes() const;
  // The most faces at once this build and processor allow (8: AVX-512, 4: AVX2, 2: SSE2).
  static int available_face_lanes();
  // Wall time spent in each part of the iterations since the last reset (for profiling the kernels:
  // plushie_bench --iteration).
  struct PhaseTimes {
    int64_t iterations = 0;
    double solve_ms = 0.0;   // the x-update: right-hand side correction and substitutions
    double faces_ms = 0.0;   // the face pass: z- and u-updates, each face's corner contributions
    double gather_ms = 0.0;  // the corner contributions summed per vertex, and the force imbalance
  };
  const PhaseTimes& phase_times() const { return phase_times_; }

 private:
  struct Impl;
  void balance_rho(SimMesh& mesh);
  AdmmParams params_;
  SimStatus status_;
  double stretch_residual_ = 0.0;
  double tolerance_factor_ = 1.0;  // the stopping rule's tolerances scaled (settle(), until the next reset)
  int64_t settle_until_ = -1;      // settle(): the iteration count at which it stops anyway
  PhaseTimes phase_times_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace plushie
