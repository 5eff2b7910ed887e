#pragma once
// The fast route to the stuffed shape: minimise the tension-field energy (tension_field.hpp) with
// L-BFGS. The equilibrium is the maximum-volume shape under a per-triangle stretch limit: compression and
// wrinkles are free, stretch beyond the fabric's tolerance is not.
//
// Stopping rule: the optimality residual, not a count and not "the shape stopped changing". The
// residual is the root mean square over the cloth of each vertex's force imbalance |dE/dx_v| relative to
// the pressure load p a_v on its share a_v of the cloth; converged when it is below residual_tolerance.
// A slack region carries its full pressure load unbalanced (residual 1 there), so a shape that is still
// creeping is not converged however slowly it moves. (The largest imbalance over vertices was tried and
// is a poor rule: a few vertices on the seam's crease keep it jumping between 0.02 and 0.4 for thousands
// of iterations after the shape has stopped changing in its fifth digit.)
#include <cstdint>
#include <vector>

#include "engine/sim/solver.hpp"
#include "engine/sim/tension_field.hpp"

namespace plushie {

struct EnergyParams {
  double stretch_tolerance = 0.0;    // the fabric's allowed stretch: 0 for balloon film, ~0.03 for fleece
  double penalty_residual = 0.002;   // the penalty's stiffness is set so it leaves about this much stretch
  int memory = 12;                   // L-BFGS history pairs
  double residual_tolerance = 0.01;  // converged when the RMS force imbalance is below this
  int64_t max_iterations = 100000;   // guard
};

class EnergySolver final : public Solver {
 public:
  explicit EnergySolver(EnergyParams params = {}) : params_(params) {}
  std::string_view name() const override { return "tension-field"; }
  void reset(SimMesh& mesh, bool warm = false) override;
  SimStatus run(SimMesh& mesh, int64_t budget) override;
  const SimStatus& status() const override { return status_; }

  // The residual (see above) of the mesh's current shape, for tests and reports.
  double residual(const SimMesh& mesh);

 private:
  EnergyParams params_;
  TensionFieldParams tf_;
  TriangleRest rest_;
  SimStatus status_;
  std::vector<double> x_, g_, face_grad_;
  double energy_ = 0.0;
  double step_cap_ = 0.0;  // largest vertex move per iteration, cm
  std::vector<std::vector<double>> s_hist_, y_hist_;
  std::vector<double> rho_hist_;
  double residual_of(const std::vector<double>& g) const;
  void write_back(SimMesh& mesh) const;
};

}  // namespace plushie
