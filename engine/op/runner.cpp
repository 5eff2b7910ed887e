#include "engine/op/runner.hpp"

#include <oneapi/tbb/flow_graph.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <memory>
#include <sstream>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"

namespace plushie {

namespace flow = tbb::flow;

namespace {

// One fit step's progress: its gaps, the solver steps so far, the model's size (a fit may remesh it)
// and the time since the operation began.
std::string fit_line(std::string_view name, const RunProgress& p, const FitStatus& s, int32_t vertices, double seconds) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << name << ": ";
  if (s.refined) out << "refined, before it";
  else out << "fit " << p.fit_iterations;
  out << ": error mean " << s.error_mean << " cm, max " << s.error_max
      << " cm, " << p.cycles << " cycles, " << vertices << " vertices, ";
  out.precision(2);
  out << seconds << " s";
  if (s.done) out << (s.converged ? " (converged)" : " (stopped)");
  return out.str();
}

}  // namespace

SolverKind solver_kind_from_name(std::string_view name) {
  if (name == "paper-cycle") return SolverKind::PaperCycle;
  if (name == "tension-field") return SolverKind::TensionField;
  if (name == "admm") return SolverKind::Admm;
  throw InputError("unknown solver \"" + std::string(name) + "\" (known: paper-cycle, tension-field, admm)");
}

OpReport run_operation(Model& document, Operation& op, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Model work = document;
  std::unique_ptr<Solver> solver_ptr;
  if (options.solver == SolverKind::TensionField) solver_ptr = std::make_unique<EnergySolver>(options.energy);
  else if (options.solver == SolverKind::Admm) solver_ptr = std::make_unique<AdmmSolver>(options.admm);
  else solver_ptr = std::make_unique<PaperCycleSolver>(options.sim);
  Solver& solver = *solver_ptr;
  RunProgress progress;
  FitStatus last;
  std::exception_ptr failure;
  bool finished = false;

  auto cancelled = [&] { return options.cancel && options.cancel->load(std::memory_order_relaxed); };
  static const bool check_from_environment = [] {
    const char* v = std::getenv("PLUSHIE_CHECK_INVARIANTS");
    return v && std::string_view(v) == "1";
  }();
  auto check = [&](const char* step) {
    if (!options.check_invariants && !check_from_environment) return;
    if (const std::string why = work.validity_problem(); !why.empty())
      throw std::logic_error(std::string(op.name()) + ": after " + step + ", the model breaks an invariant: " + why);
  };

  // The nodes run one after another on TBB's threads; the baton tells ThreadSanitizer so (parallel.hpp).
  using par::Baton;
  struct Passes {  // passes the baton when a node's body ends without handing over
    ~Passes() { Baton::pass(); }
  };
  flow::graph g;
  using Step = int;
  using SimNode = flow::multifunction_node<Step, std::tuple<Step, Step>>;
  using FitNode = flow::multifunction_node<Step, std::tuple<Step>>;

  flow::function_node<Step, Step> construct(g, flow::serial, [&](Step s) -> Step {
    Baton::take();
    const Passes on_exit;
    try {
      op.construct(work);
      if (!work.mesh.all_finite()) throw NumericalError("construct produced non-finite positions");
      check("construct");
      solver.reset(work.mesh);
    } catch (...) {
      failure = std::current_exception();
    }
    return s;
  });

  // An ADMM iteration is a sparse solve, about ten paper cycles' worth: shorter chunks keep the observer's
  // shapes and the cancel checks as frequent.
  auto solver_chunk = [&]() -> int64_t {
    return options.solver == SolverKind::Admm ? std::max(1, options.chunk_cycles / 10) : options.chunk_cycles;
  };
  int64_t cycles_before_reset = 0;  // cycles of the equilibria before the solver's last reset
  constexpr int kFollowRounds = 8;  // the most times one equilibrium re-reads the attachments
  int follow_rounds = 0;
  auto last_log = t0;
  // One chunk of solver iterations and what follows each: the cancel check, the progress, a line for
  // the log every few seconds (a long equilibrium does not leave a user in silence), the observer.
  auto run_chunk = [&]() -> SimStatus {
    if (cancelled()) throw Cancelled();
    const SimStatus st = solver.run(work.mesh, solver_chunk());
    progress.cycles = cycles_before_reset + st.cycles;
    if (options.log && std::chrono::steady_clock::now() - last_log > std::chrono::seconds(5)) {
      last_log = std::chrono::steady_clock::now();
      std::ostringstream line;
      line << op.name() << ": simulating (" << solver.name() << "), " << progress.cycles << " steps, "
           << static_cast<int64_t>(std::chrono::duration<double>(last_log - t0).count()) << " s";
      options.log(line.str());
    }
    progress.at_equilibrium = st.converged || st.exhausted;
    if (options.on_shape) options.on_shape(work, progress);
    return st;
  };
  SimNode simulate(g, flow::serial, [&](Step s, SimNode::output_ports_type& out) {
    Baton::take();
    const Passes on_exit;
    if (failure) return;
    try {
      run_chunk();
      if (progress.at_equilibrium && !work.attachments.empty() && follow_rounds < kFollowRounds) {
        // Thin parts are held on the body by pins: once the body has moved (a cut, a pull), the pins go
        // where their body points are now and the parts settle again, until they stop moving.
        const double follow_tolerance = 0.01 * (work.edge_length > 0 ? work.edge_length : work.mesh.mean_rest_length());
        if (work.follow_attachments() > follow_tolerance) {
          ++follow_rounds;
          cycles_before_reset += solver.status().cycles;
          solver.reset(work.mesh, true);
          progress.at_equilibrium = false;
        }
      }
      // Decided before the baton passes: once it has, the next node may already be writing the progress.
      const bool at_equilibrium = progress.at_equilibrium;
      if (at_equilibrium) follow_rounds = 0;
      Baton::pass();
      if (at_equilibrium) std::get<1>(out).try_put(s);
      else std::get<0>(out).try_put(s);
    } catch (...) {
      failure = std::current_exception();
    }
  });

  FitNode fit(g, flow::serial, [&](Step s, FitNode::output_ports_type& out) {
    Baton::take();
    const Passes on_exit;
    if (failure) return;
    try {
      if (cancelled()) throw Cancelled();
      progress.cycles = cycles_before_reset + solver.status().cycles;
      ++progress.fit_iterations;
      last = op.fit(work);
      if (last.refined) --progress.fit_iterations;
      check("fit");
      progress.error_mean = last.error_mean;
      progress.error_max = last.error_max;
      if (options.log)
        options.log(fit_line(op.name(), progress, last, work.mesh.num_vertices(),
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
      if (last.done) {
        finished = true;
        return;
      }
      if (last.settle) {
        // The pattern stays: the solver carries this equilibrium on while the operation prepares its
        // next step from the pattern on another core (create meshes its fine level); then fit again.
        par::beside([&] { op.while_settling(std::as_const(work).pattern); },
                    [&] {
                      solver.settle();
                      for (SimStatus st = solver.status(); !st.converged && !st.exhausted;) st = run_chunk();
                    });
        Baton::pass();
        std::get<0>(out).try_put(s + 1);
        return;
      }
      cycles_before_reset += solver.status().cycles;
      solver.reset(work.mesh, true);  // rest lengths changed: a new equilibrium, warm-started from this shape
      Baton::pass();
      std::get<0>(out).try_put(s + 1);
    } catch (...) {
      failure = std::current_exception();
    }
  });

  flow::make_edge(construct, simulate);
  flow::make_edge(flow::output_port<0>(simulate), simulate);
  flow::make_edge(flow::output_port<1>(simulate), fit);
  flow::make_edge(flow::output_port<0>(fit), simulate);

  Baton::pass();
  construct.try_put(0);
  g.wait_for_all();
  Baton::take();

  if (failure) std::rethrow_exception(failure);
  if (!finished) throw std::logic_error("operation graph stopped without finishing");

  OpReport rep;
  rep.name = std::string(op.name());
  rep.converged = last.converged;
  rep.iterations = progress.fit_iterations;
  rep.cycles = progress.cycles;
  rep.error_mean = last.error_mean;
  rep.error_max = last.error_max;
  rep.input_error_mean = last.input_error_mean;
  rep.input_error_max = last.input_error_max;
  rep.note = last.note;
  rep.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  solver.store_stress(work.mesh);  // the next operation starts from this stress (SimMesh::face_stress)
  document = std::move(work);
  return rep;
}

}  // namespace plushie
