// Benchmarks of the solver kernels and of the create operation, as a table of named scenes.
//
//   plushie_bench [--quick] [--csv FILE]
//
// Scenes are pillows (two discs sewn at the rim) at about 2k, 20k and 200k cloth vertices. For each
// scene and thread count (1 and 2, or what --threads lists) it measures
//   cycle:  one paper cycle (pressure + 10 stretch sweeps) on the inflated pillow, median of repeats;
//           also ns per edge per stretch sweep
//   create: a full create (stroke -> converged, fitted pattern), wall time, cycles and fit iterations
// --quick skips the 200k create (minutes on 2 cores). Figures go to docs/performance.md.
//
//   plushie_bench --stuffed [--max-vertices N] [--solver NAME]
//
// Time from the flat pattern to the stuffed shape (no fitting), with each solver: the paper's cycle with
// its projection and one-level L-BFGS on the tension field (the baselines, on scenes up to N vertices,
// default 25,000), and ADMM with the hard per-triangle limit (every scene). --solver NAME runs one only.
//
//   plushie_bench --iteration [--edge-length 0.088] [--repeats 5]
//
// The cost of one ADMM iteration by part (x-update, face pass, gather), in ms: on the pillow at that edge
// length (0.088: 200k vertices), 64 iterations from the flat pattern per repeat, the median of the
// repeats. For profiling the kernels: a change to one part shows in its own column.
//
//   plushie_bench --create DESIGN.json|hand-drawn [--edge-lengths 0.27,0.15,0.084 | --vertices 2000,30000,250000]
//                 [--coarse-vertices N]
//
// The design's first op (a create), or each of six hand-drawn strokes (tests/support/hand_drawn.hpp), at
// each edge length (or at each stroke's own edge length for about that many vertices): vertices, wall
// time, fit steps, the steps that meshed the patch afresh (the refinement from the coarse level is one),
// solver iterations, the fit's gaps to its target and to the stroke as drawn.
// --coarse-vertices sets CreateParams::coarse_vertices (0: no coarse first level).
//
//   plushie_bench --cut [--vertices 2000,20000] [--repeats 3]
//   plushie_bench --part [--vertices 2000,20000] [--repeats 3]
//   plushie_bench --pull [--vertices 2000,20000] [--repeats 3]
//
// A cut's latency: the hand-drawn circle of tests/support/hand_drawn.hpp created at about that many
// vertices, then cut flat 3 cm below its centre by a straight stroke: the cut's construct (the loops,
// the pattern cut, the caps meshed and sewn) and the whole op to its stuffed shape, medians of the
// repeats, with its solver iterations and the rim's gaps to the stroke. --part: the same for a thin ear on
// top of the circle, its silhouette's gaps to its stroke; then both candidates of an arm stroke (fat and
// thin, ops::part_candidates) at once against one after the other. --pull: the circle's rim grabbed at
// its right and dragged out 2 cm in 8 cursor positions (ops::PullDrag): each drag step, a new target
// reached from the last state to the solver's tolerance, its median and slowest; and the whole pull op
// of the last target alone from the start, as `plushie run` computes it.
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "engine/core/cholmod_threads.hpp"
#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "engine/op/params.hpp"
#include "engine/op/runner.hpp"
#include "engine/sim/admm_solver.hpp"
#include "engine/sim/energy_solver.hpp"
#include "engine/sim/paper_cycle.hpp"
#include "engine/surgery/two_sided.hpp"
#include "ops/create/create.hpp"
#include "ops/cut/cut.hpp"
#include "ops/part/part.hpp"
#include "ops/pull/pull.hpp"
#include "tests/support/hand_drawn.hpp"

using namespace plushie;
using Clock = std::chrono::steady_clock;

namespace {

Polyline2 circle(double r, int n) {
  Polyline2 p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    p.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return p;
}

struct Scene {
  const char* name;
  double edge_length;  // on a disc of radius 10 cm
};

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

int stuffed_table(int max_vertices, const char* only) {
  const std::vector<Scene> scenes = {{"pillow-2k", 0.88}, {"pillow-20k", 0.28}, {"pillow-200k", 0.088}};
  std::printf("%-12s %-14s %8s %10s %9s %11s %12s %10s\n", "scene", "solver", "vertices", "ms", "steps", "radius/a",
              "thick/radius", "stretch");
  for (const Scene& sc : scenes) {
    for (int kind = 0; kind < 3; ++kind) {
      static const char* kinds[] = {"paper-cycle", "tension-field", "admm"};
      if (only && std::strcmp(only, kinds[kind])) continue;
      Model m = flat_pillow(circle(10.0, 400), sc.edge_length);  // two discs of cut radius 10 cm
      // The baselines take minutes at 20k and hours at 200k; ADMM runs every scene.
      if (kind != 2 && m.mesh.num_vertices() > max_vertices) continue;
      std::unique_ptr<Solver> solver;
      if (kind == 0) solver = std::make_unique<PaperCycleSolver>();
      else if (kind == 1) solver = std::make_unique<EnergySolver>();
      else solver = std::make_unique<AdmmSolver>();
      const auto t0 = Clock::now();
      solver->reset(m.mesh);
      SimStatus st = solver->status();
      if (std::getenv("PLUSHIE_TRACE")) {
        while (!st.converged && !st.exhausted) {
          st = solver->run(m.mesh, 10);
          std::printf("  it %lld residual %.4g stretch %.4g %.0f ms\n", static_cast<long long>(st.cycles), st.residual,
                      st.max_stretch, ms_since(t0));
        }
      } else {
        st = solver->run(m.mesh, 10'000'000);
      }
      const double ms = ms_since(t0);
      double r = 0, zmin = 1e30, zmax = -1e30;
      for (int v = 0; v < m.mesh.num_vertices(); ++v) {
        r = std::max(r, double(std::hypot(m.mesh.x[v], m.mesh.y[v])));
        zmin = std::min(zmin, double(m.mesh.z[v]));
        zmax = std::max(zmax, double(m.mesh.z[v]));
      }
      std::printf("%-12s %-14s %8d %10.0f %9lld %11.4f %12.4f %10.4f%s\n", sc.name, std::string(solver->name()).c_str(),
                  m.mesh.num_vertices(), ms, static_cast<long long>(st.cycles), r / 10.0, (zmax - zmin) / r,
                  st.max_stretch, st.converged ? "" : " (not converged)");
      std::fflush(stdout);
    }
  }
  return 0;
}

int iteration_table(double edge_length, int repeats) {
  Model m = flat_pillow(circle(10.0, 400), edge_length);
  const SimMesh flat = m.mesh;
  std::vector<double> solve, faces, gather, total;
  AdmmSolver solver;
  for (int r = 0; r < repeats; ++r) {
    m.mesh = flat;
    solver.reset(m.mesh);
    const auto t0 = Clock::now();
    solver.run(m.mesh, 64);
    const double ms = ms_since(t0);
    const AdmmSolver::PhaseTimes& pt = solver.phase_times();
    const double n = static_cast<double>(std::max<int64_t>(pt.iterations, 1));
    solve.push_back(pt.solve_ms / n);
    faces.push_back(pt.faces_ms / n);
    gather.push_back(pt.gather_ms / n);
    total.push_back(ms / n);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("%-8s %8s %8s %10s %10s %10s %10s\n", "edge cm", "vertices", "repeats", "solve ms", "faces ms",
              "gather ms", "total ms");
  std::printf("%-8.3f %8d %8d %10.2f %10.2f %10.2f %10.2f\n", edge_length, m.mesh.num_vertices(), repeats,
              median(solve), median(faces), median(gather), median(total));
  return 0;
}

// One stroke to create, named for the table.
struct CreateScene {
  std::string name;
  Polyline2 stroke;
  View view;
};

// "hand-drawn": the six hand-drawn shapes of tests/support/hand_drawn.hpp; else a design file's first op.
std::vector<CreateScene> create_scenes(const char* path) {
  std::vector<CreateScene> scenes;
  if (!std::strcmp(path, "hand-drawn")) {
    for (const auto& shape : test::hand_drawn_shapes()) scenes.push_back({shape.name, test::hand_drawn(shape), View{}});
    return scenes;
  }
  const Design d = load_design_file(path);
  if (d.ops.empty()) throw InputError(std::string(path) + ": no ops");
  scenes.push_back({std::filesystem::path(path).stem().string(), params::read_stroke(d.ops[0], "stroke", "$.ops[0]"),
                    params::read_view(d.ops[0], "$.ops[0]")});
  return scenes;
}

int create_table(const char* path, const std::vector<double>& edges, const ops::CreateParams& params, bool log_steps) {
  std::printf("%-10s %-8s %8s %10s %5s %8s %8s %10s %9s %9s %9s %9s\n", "stroke", "edge cm", "vertices", "ms", "fits",
              "remeshes", "cycles", "converged", "mean cm", "max cm", "drawn mean", "drawn max");
  for (const CreateScene& scene : create_scenes(path)) {
    for (double asked : edges) {
      // A vertex count (given negative): the edge length that gives about that many for this stroke.
      const double e = asked > 0 ? asked : test::edge_length_for(scene.stroke, -asked);
      Model m;
      m.edge_length = e;
      ops::CreateOperation op(scene.stroke, scene.view, params);
      const auto t0 = Clock::now();
      RunOptions options;
      // --log: each fit step's line (gaps, solver steps so far, vertices, seconds) on stderr, to see
      // where a create's time goes: the coarse level's steps, the refinement, the fine level's.
      if (log_steps) options.log = [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); };
      const OpReport rep = run_operation(m, op, options);
      std::printf("%-10s %-8.3f %8d %10.0f %5d %8d %8lld %10s %9.3f %9.3f %9.3f %9.3f\n", scene.name.c_str(), e,
                  m.mesh.num_vertices(), ms_since(t0), rep.iterations, op.remeshes(), static_cast<long long>(rep.cycles),
                  rep.converged ? "yes" : "no", rep.error_mean, rep.error_max, rep.input_error_mean, rep.input_error_max);
      std::fflush(stdout);
    }
  }
  return 0;
}

// An edit's latency on the hand-drawn circle created at about each vertex count: the edit's construct
// alone, and the whole op to its stuffed, fitted shape (medians of the repeats).
int edit_table(const std::function<std::unique_ptr<Operation>()>& make, const std::vector<double>& vertices, int repeats) {
  std::printf("%-10s %8s %8s %13s %10s %8s %9s %9s\n", "scene", "before", "after", "construct ms", "total ms", "cycles",
              "mean cm", "max cm");
  const auto shapes = test::hand_drawn_shapes();
  const Polyline2 stroke = test::hand_drawn(shapes.front());  // the circle
  for (double n : vertices) {
    Model created;
    created.edge_length = test::edge_length_for(stroke, n);
    ops::CreateOperation create(stroke, View{});
    run_operation(created, create, {});
    std::vector<double> construct_ms, total_ms;
    OpReport rep;
    Model after;
    for (int r = 0; r < repeats; ++r) {
      Model copy = created;
      const std::unique_ptr<Operation> timed = make();
      const auto t0 = Clock::now();
      timed->construct(copy);
      construct_ms.push_back(ms_since(t0));
      after = created;
      const std::unique_ptr<Operation> op = make();
      const auto t1 = Clock::now();
      rep = run_operation(after, *op, {});
      total_ms.push_back(ms_since(t1));
    }
    std::sort(construct_ms.begin(), construct_ms.end());
    std::sort(total_ms.begin(), total_ms.end());
    std::printf("%-10s %8d %8d %13.1f %10.1f %8lld %9.3f %9.3f\n", "circle", created.mesh.num_vertices(),
                after.mesh.num_vertices(), construct_ms[construct_ms.size() / 2], total_ms[total_ms.size() / 2],
                static_cast<long long>(rep.cycles), rep.error_mean, rep.error_max);
    std::fflush(stdout);
  }
  return 0;
}

// Both candidates of one part stroke (an arm out of the circle's side) computed at once, as the designer
// asks for them, against the two one after the other: what the shared locks (CHOLMOD's) cost.
int candidates_table(const std::vector<double>& vertices, int repeats) {
  std::printf("%-10s %8s %12s %12s %10s %10s %9s %9s %12s %8s\n", "scene", "before", "at once ms", "in turn ms", "fat cyc",
              "thin cyc", "fat cm", "thin cm", "lock wait ms", "waits");
  const auto shapes = test::hand_drawn_shapes();
  const Polyline2 stroke = test::hand_drawn(shapes.front());
  Polyline2 arm;
  for (int k = 0; k <= 40; ++k) {
    const double t = k / 40.0;
    arm.emplace_back(7.0 + 5.0 * std::pow(std::sin(3.14159265 * t), 0.7), 1.6 - 3.2 * t);
  }
  for (double n : vertices) {
    Model created;
    created.edge_length = test::edge_length_for(stroke, n);
    ops::CreateOperation create(stroke, View{});
    run_operation(created, create, {});
    std::vector<double> at_once, in_turn, waited;
    std::vector<int64_t> waits;
    std::array<ops::PartCandidate, 2> both;
    for (int r = 0; r < repeats; ++r) {
      const CholmodWaits before = cholmod_waits();
      const auto t0 = Clock::now();
      both = ops::part_candidates(created, arm, View{}, "arm");
      at_once.push_back(ms_since(t0));
      const CholmodWaits after = cholmod_waits();
      waited.push_back(1e-6 * static_cast<double>(after.nanoseconds - before.nanoseconds));
      waits.push_back(after.waits - before.waits);
      const auto t1 = Clock::now();
      for (ops::PartKind kind : {ops::PartKind::Fat, ops::PartKind::Thin}) {
        Model copy = created;
        ops::PartOperation op(arm, View{}, kind, "arm");
        run_operation(copy, op, {});
      }
      in_turn.push_back(ms_since(t1));
    }
    std::sort(at_once.begin(), at_once.end());
    std::sort(in_turn.begin(), in_turn.end());
    std::sort(waited.begin(), waited.end());
    std::sort(waits.begin(), waits.end());
    std::printf("%-10s %8d %12.1f %12.1f %10lld %10lld %9.3f %9.3f %12.1f %8lld\n", "circle", created.mesh.num_vertices(),
                at_once[at_once.size() / 2], in_turn[in_turn.size() / 2], static_cast<long long>(both[0].report.cycles),
                static_cast<long long>(both[1].report.cycles), both[0].report.error_mean, both[1].report.error_mean,
                waited[waited.size() / 2], static_cast<long long>(waits[waits.size() / 2]));
    std::fflush(stdout);
  }
  return 0;
}

int pull_table(const std::vector<double>& vertices, int repeats) {
  std::printf("%-10s %8s %14s %14s %10s %10s %12s %10s\n", "scene", "vertices", "step median ms", "step max ms", "steps cyc",
              "step fits", "whole op ms", "gap cm");
  const auto shapes = test::hand_drawn_shapes();
  const Polyline2 stroke = test::hand_drawn(shapes.front());
  for (double n : vertices) {
    Model created;
    created.edge_length = test::edge_length_for(stroke, n);
    ops::CreateOperation create(stroke, View{});
    run_operation(created, create, {});
    // The rightmost rim vertex, grabbed just outside it.
    Eigen::Vector2d grab(-1e300, 0.0);
    for (int32_t v = 0; v < created.mesh.num_vertices(); ++v) {
      const Eigen::Vector3d p = created.world(v);
      if (p.x() > grab.x()) grab = {p.x(), p.y()};
    }
    grab.x() += 0.05;
    std::vector<double> steps, whole;
    int64_t cycles = 0, fits = 0;
    double gap = 0.0;
    for (int r = 0; r < repeats; ++r) {
      ops::PullDrag drag(created, grab, View{});
      for (int k = 1; k <= 8; ++k) {
        const auto t0 = Clock::now();
        const OpReport rep = drag.to(grab + Eigen::Vector2d(0.25 * k, 0.02 * k));
        if (k > 1) steps.push_back(ms_since(t0));  // the first step starts the drag from rest
        cycles += rep.cycles;
        fits += rep.iterations;
      }
      Model m = created;
      ops::PullOperation op(grab, {grab + Eigen::Vector2d(2.0, 0.16)}, View{});
      const auto t1 = Clock::now();
      gap = run_operation(m, op, {}).error_max;
      whole.push_back(ms_since(t1));
    }
    std::sort(steps.begin(), steps.end());
    std::sort(whole.begin(), whole.end());
    std::printf("%-10s %8d %14.1f %14.1f %10lld %10.1f %12.1f %10.3f\n", "circle", created.mesh.num_vertices(), steps[steps.size() / 2],
                steps.back(), static_cast<long long>(cycles / (8 * repeats)), static_cast<double>(fits) / (8 * repeats),
                whole[whole.size() / 2], gap);
    std::fflush(stdout);
  }
  return 0;
}

int main(int argc, char** argv) {
  bool quick = false;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--create")) {
      std::vector<double> edges = {0.27, 0.15, 0.084};
      ops::CreateParams params;
      for (int j = 1; j + 1 < argc; ++j) {
        if (!std::strcmp(argv[j], "--edge-lengths")) {
          edges.clear();
          for (char* tok = std::strtok(argv[j + 1], ","); tok; tok = std::strtok(nullptr, ",")) edges.push_back(std::atof(tok));
        }
        if (!std::strcmp(argv[j], "--coarse-vertices")) params.coarse_vertices = std::atoi(argv[j + 1]);
        if (!std::strcmp(argv[j], "--vertices")) {
          edges.clear();  // negative: a vertex count, turned into each stroke's own edge length
          for (char* tok = std::strtok(argv[j + 1], ","); tok; tok = std::strtok(nullptr, ",")) edges.push_back(-std::atof(tok));
        }
      }
      try {
        bool log_steps = false;
        for (int j = 1; j < argc; ++j) log_steps = log_steps || !std::strcmp(argv[j], "--log");
        return create_table(argv[i + 1], edges, params, log_steps);
      } catch (const InputError& e) {
        std::fprintf(stderr, "plushie_bench: %s\n", e.what());
        return 2;
      }
    }
  }
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--cut") || !std::strcmp(argv[i], "--part") || !std::strcmp(argv[i], "--pull")) {
      std::vector<double> vertices = {2000, 20000};
      int repeats = 3;
      for (int j = i + 1; j + 1 < argc; ++j) {
        if (!std::strcmp(argv[j], "--vertices")) {
          vertices.clear();
          for (char* tok = std::strtok(argv[j + 1], ","); tok; tok = std::strtok(nullptr, ",")) vertices.push_back(std::atof(tok));
        }
        if (!std::strcmp(argv[j], "--repeats")) repeats = std::max(1, std::atoi(argv[j + 1]));
      }
      if (!std::strcmp(argv[i], "--pull")) return pull_table(vertices, repeats);
      if (!std::strcmp(argv[i], "--cut"))
        return edit_table([] { return std::make_unique<ops::CutOperation>(Polyline2{{-12.0, -3.0}, {12.0, -3.0}}, View{}); },
                          vertices, repeats);
      // An ear on top of the circle (radius about 9.6 cm): 4 cm of base, 5 cm tall.
      Polyline2 ear;
      for (int k = 0; k <= 40; ++k) {
        const double t = k / 40.0;
        ear.emplace_back(-2.0 + 4.0 * t - 0.6 * std::sin(6.2831853 * t) * std::sin(3.14159265 * t),
                         7.6 + 5.0 * std::pow(std::sin(3.14159265 * t), 0.7));
      }
      edit_table([ear] { return std::make_unique<ops::PartOperation>(ear, View{}, ops::PartKind::Thin, "ear"); },
                 vertices, repeats);
      return candidates_table(vertices, repeats);
    }
    if (!std::strcmp(argv[i], "--iteration")) {
      double edge = 0.088;
      int repeats = 5;
      for (int j = i + 1; j + 1 < argc; ++j) {
        if (!std::strcmp(argv[j], "--edge-length")) edge = std::atof(argv[j + 1]);
        if (!std::strcmp(argv[j], "--repeats")) repeats = std::max(1, std::atoi(argv[j + 1]));
      }
      return iteration_table(edge, repeats);
    }
    if (!std::strcmp(argv[i], "--stuffed")) {
      int max_vertices = 25000;
      for (int j = i + 1; j + 1 < argc; ++j)
        if (!std::strcmp(argv[j], "--max-vertices")) max_vertices = std::atoi(argv[j + 1]);
      const char* only = nullptr;
      for (int j = i + 1; j + 1 < argc; ++j)
        if (!std::strcmp(argv[j], "--solver")) only = argv[j + 1];
      return stuffed_table(max_vertices, only);
    }
  }
  std::string csv_path;
  std::vector<int> threads = {1, 2};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv_path = argv[++i];
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads.clear();
      for (char* tok = std::strtok(argv[++i], ","); tok; tok = std::strtok(nullptr, ",")) threads.push_back(std::atoi(tok));
    } else {
      std::fprintf(stderr,
                   "usage: plushie_bench [--quick] [--csv FILE] [--threads 1,2,...]\n"
                   "       plushie_bench --create DESIGN.json|hand-drawn [--edge-lengths 0.27,0.15,0.084 | --vertices 2000,30000,250000]\n"
                   "                     [--coarse-vertices N] [--log]\n"
                   "       plushie_bench --stuffed [--max-vertices N] [--solver admm|paper-cycle|tension-field]\n"
                   "       plushie_bench --iteration [--edge-length E] [--repeats N]\n"
                   "       plushie_bench --cut [--vertices 2000,20000] [--repeats N]\n"
                   "       plushie_bench --part [--vertices 2000,20000] [--repeats N]\n"
                   "       plushie_bench --pull [--vertices 2000,20000] [--repeats N]\n");
      return 2;
    }
  }
  // Edge lengths chosen so the pillows have about 2k, 20k and 200k vertices.
  const std::vector<Scene> scenes = {{"pillow-2k", 0.88}, {"pillow-20k", 0.28}, {"pillow-200k", 0.088}};
  std::FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
  if (csv) std::fprintf(csv, "scene,threads,vertices,edges,cycle_ms,ns_per_edge_sweep,create_ms,create_cycles,fit_iterations,converged\n");
  std::printf("%-12s %7s %8s %8s %10s %14s %11s %9s %5s %s\n", "scene", "threads", "vertices", "edges", "cycle ms",
              "ns/edge/sweep", "create ms", "cycles", "fits", "converged");
  for (const Scene& sc : scenes) {
    for (int t : threads) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, t);
      // Cycle timing on an inflated (not fitted) pillow.
      // The pillow create starts from: cut 1 / 0.763 larger than the stroke (CreateParams::inflated_size).
      Model m = flat_pillow(circle(10.0 / 0.763, 400), sc.edge_length / 0.763);
      PaperCycleSolver solver;
      solver.reset(m.mesh);
      solver.run(m.mesh, 200);  // get off the flat start
      std::vector<double> samples;
      const int reps = m.mesh.num_vertices() > 100000 ? 5 : 30;
      for (int r = 0; r < reps; ++r) {
        const auto t0 = Clock::now();
        solver.cycle(m.mesh);
        samples.push_back(ms_since(t0));
      }
      std::sort(samples.begin(), samples.end());
      const double cycle_ms = samples[samples.size() / 2];
      const double ns_edge = cycle_ms * 1e6 / (double(m.mesh.num_edges()) * solver.params().stretch_iterations);

      double create_ms = NAN;
      int64_t cycles = 0;
      int fits = 0;
      bool converged = false;
      if (!(quick && m.mesh.num_vertices() > 100000)) {
        Model doc;
        doc.edge_length = sc.edge_length;
        ops::CreateOperation create(circle(10.0, 400), View{});
        const auto t0 = Clock::now();
        const OpReport rep = run_operation(doc, create, {});
        create_ms = ms_since(t0);
        cycles = rep.cycles;
        fits = rep.iterations;
        converged = rep.converged;
      }
      std::printf("%-12s %7d %8d %8d %10.3f %14.2f %11.0f %9lld %5d %s\n", sc.name, t, m.mesh.num_vertices(),
                  m.mesh.num_edges(), cycle_ms, ns_edge, create_ms, static_cast<long long>(cycles), fits,
                  std::isnan(create_ms) ? "skipped" : (converged ? "yes" : "no"));
      std::fflush(stdout);
      if (csv)
        std::fprintf(csv, "%s,%d,%d,%d,%.4f,%.3f,%.1f,%lld,%d,%d\n", sc.name, t, m.mesh.num_vertices(), m.mesh.num_edges(),
                     cycle_ms, ns_edge, create_ms, static_cast<long long>(cycles), fits, converged ? 1 : 0);
    }
  }
  if (csv) std::fclose(csv);
  return 0;
}
