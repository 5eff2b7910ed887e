#pragma once
// What the operation runner needs of a simulation: start an equilibrium search from the mesh's current
// shape, advance it in budgets (so a frontend can watch and cancel), and say when it is done.
#include <cstdint>
#include <memory>
#include <string_view>

#include "engine/core/sim_mesh.hpp"

namespace plushie {

struct SimStatus {
  int64_t cycles = 0;          // solver steps since the last reset(): paper cycles (each 10 projection
                               // sweeps count as one), or L-BFGS iterations
  int64_t projection_sweeps = 0;
  bool converged = false;      // equilibrium reached and stretch within the limit
  bool exhausted = false;      // a guard stopped it first
  double drift = 0.0;          // paper cycle: last drift per cycle, in units of alpha
  double residual = 0.0;       // energy solver: RMS force imbalance relative to the pressure load
  double max_stretch = 0.0;    // measured at the end
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual std::string_view name() const = 0;
  // Starts a new equilibrium search from the mesh's shape (after a compile or a rest-length change).
  // warm: the rest lengths changed only a little since the last run (a fit step).
  virtual void reset(SimMesh& mesh, bool warm = false) = 0;
  // Runs at most `budget` steps; stops early on convergence. Throws NumericalError on NaN.
  virtual SimStatus run(SimMesh& mesh, int64_t budget) = 0;
  virtual const SimStatus& status() const = 0;
  // Carries the equilibrium just reached on to tighter tolerances, for a bounded number of steps (the same
  // rest lengths; run() then stops at the tighter rule or the bound), until the next reset. A solver
  // without it stays where it is (run() returns at once).
  virtual void settle() {}
  // Leaves the stress of the equilibrium just reached in mesh.face_stress for the next operation's first
  // reset (SimMesh::face_stress); a solver that keeps none clears it.
  virtual void store_stress(SimMesh& mesh) const { mesh.face_stress.clear(); }
};

}  // namespace plushie
