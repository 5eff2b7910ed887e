#pragma once
// Runs one operation on a document: construct -> (simulate <-> fit until done), as a small oneTBB flow
// graph so that a frontend can watch intermediate shapes and cancel. The document changes only if the
// whole operation succeeds: the graph works on a copy that is swapped in at the end.
//
//   [construct] --> [simulate] --(not yet at equilibrium: next chunk)--> [simulate]
//                       |
//                       +--(equilibrium)--> [fit] --(not done)--> [simulate]
//                                             +----(done)------> (finish)
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "engine/core/model.hpp"
#include "engine/op/operation.hpp"
#include "engine/sim/admm_solver.hpp"
#include "engine/sim/energy_solver.hpp"
#include "engine/sim/paper_cycle.hpp"

namespace plushie {

struct RunProgress {
  int fit_iterations = 0;
  int64_t cycles = 0;          // simulation cycles since construct
  bool at_equilibrium = false;
  double error_mean = 0.0, error_max = 0.0;
};

enum class SolverKind {
  PaperCycle,    // the paper's cycle with the final projection (engine/sim/paper_cycle.hpp)
  TensionField,  // L-BFGS on the per-triangle stretch-limit energy (engine/sim/energy_solver.hpp)
  Admm,          // the same limit held exactly, by ADMM (engine/sim/admm_solver.hpp), the default
};

// "paper-cycle", "tension-field" or "admm"; throws InputError for anything else.
SolverKind solver_kind_from_name(std::string_view name);

struct RunOptions {
  SolverKind solver = SolverKind::Admm;
  PaperCycleParams sim;
  EnergyParams energy;
  AdmmParams admm;
  int chunk_cycles = 100;   // solver steps between observer calls and cancellation checks
  const std::atomic<bool>* cancel = nullptr;
  // Called on the graph's worker thread after every chunk with the working model (read-only).
  std::function<void(const Model&, const RunProgress&)> on_shape;
  // One line per fit iteration (the CLI prints them to stderr).
  std::function<void(const std::string&)> log;
  // Checks Model::validity_problem() after construct and after every fit; a broken invariant is a
  // std::logic_error naming the operation and the step (the document stays as it was). On by default in
  // debug and sanitizer builds (PLUSHIE_CHECK_INVARIANTS), where its cost does not matter; any build
  // checks when the environment sets PLUSHIE_CHECK_INVARIANTS=1.
  bool check_invariants = kCheckInvariantsByDefault;
#if defined(PLUSHIE_CHECK_INVARIANTS)
  static constexpr bool kCheckInvariantsByDefault = true;
#else
  static constexpr bool kCheckInvariantsByDefault = false;
#endif
};

struct OpReport {
  std::string name;
  bool converged = false;
  int iterations = 0;
  int64_t cycles = 0;
  double wall_ms = 0.0;
  double error_mean = 0.0, error_max = 0.0;
  double input_error_mean = -1.0, input_error_max = -1.0;  // FitStatus's: to the input as given (< 0: none)
  std::string note;
};

class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

// Throws what construct or fit threw (InputError, NumericalError) or Cancelled; `document` is then
// untouched.
OpReport run_operation(Model& document, Operation& op, const RunOptions& options);

}  // namespace plushie
