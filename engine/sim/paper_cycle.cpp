// Driver of the paper cycle. Reads and writes the SimMesh positions through the kernels in pressure.cpp
// and stretch.cpp; its own reductions (drift, stretch) are maxima, which are exact and order-independent,
// so every decision it takes is the same for every thread count.
#include "engine/sim/paper_cycle.hpp"


#include <algorithm>
#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/sim/pressure.hpp"
#include "engine/sim/stretch.hpp"

namespace plushie {

void PaperCycleSolver::reset(SimMesh& mesh, bool warm) {
  ws_.resize(mesh);
  // The last pulls belong to the vertices of the topology they were made on.
  const bool same_vertices = mesh.face_origin.empty() && static_cast<int32_t>(pull_x_.size()) == mesh.num_vertices();
  mesh.face_origin.clear();
  if (warm && same_vertices) {
    for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
      if (mesh.pinned[v]) continue;
      mesh.x[v] += pull_x_[v];
      mesh.y[v] += pull_y_[v];
      mesh.z[v] += pull_z_[v];
    }
  }
  pull_x_.clear();
  pull_y_.clear();
  pull_z_.clear();
  alpha_ = static_cast<float>(params_.pressure_step * mesh.mean_rest_length());
  status_ = {};
  cycle_converged_ = false;
  snapshot(mesh);
}

void PaperCycleSolver::cycle(SimMesh& mesh) {
  compute_face_geometry(mesh, ws_);
  apply_pressure(mesh, ws_, alpha_);
  compute_edge_weights(mesh, ws_);
  const float beta = static_cast<float>(params_.beta);
  for (int k = 0; k < params_.stretch_iterations; ++k) {
    if (params_.gauss_seidel) stretch_sweep(mesh, ws_, beta);
    else stretch_iteration(mesh, ws_, beta);
  }
  ++status_.cycles;
}

void PaperCycleSolver::snapshot(const SimMesh& mesh) {
  sx_ = mesh.x;
  sy_ = mesh.y;
  sz_ = mesh.z;
  since_snapshot_ = 0;
}

double PaperCycleSolver::max_drift(const SimMesh& m) const {
  return par::deterministic_reduce(
      0, m.num_vertices(), kVertexGrain, 0.0,
      [&](const par::Range& r, double best) {
        for (int32_t v = r.begin(); v != r.end(); ++v) {
          const double d = std::hypot(double(m.x[v]) - sx_[v], double(m.y[v]) - sy_[v], double(m.z[v]) - sz_[v]);
          best = std::isnan(d) ? INFINITY : std::max(best, d);
        }
        return best;
      },
      [](double a, double b) { return std::max(a, b); });
}

void PaperCycleSolver::project(SimMesh& mesh, int64_t budget) {
  const float beta = static_cast<float>(params_.projection_beta);
  // Sweeps in groups of ten (counted as one cycle). They weight stretched edges equally, so the face
  // areas and edge weights of the cycle are not needed here.
  for (int64_t i = 0; i < budget; ++i) {
    status_.max_stretch = mesh.max_stretch();
    if (status_.max_stretch <= params_.stretch_limit) {
      status_.converged = true;
      return;
    }
    if (status_.projection_sweeps >= params_.max_projection_sweeps) {
      status_.exhausted = true;
      return;
    }
    for (int k = 0; k < 10; ++k) stretch_sweep(mesh, ws_, beta, /*stretched_only=*/true);
    status_.projection_sweeps += 10;
    ++status_.cycles;
  }
}

SimStatus PaperCycleSolver::run(SimMesh& mesh, int64_t budget) {
  if (static_cast<int32_t>(ws_.vertex_wsum.size()) != mesh.num_vertices()) reset(mesh);
  int64_t used = 0;
  for (; used < budget && !cycle_converged_ && !status_.exhausted; ++used) {
    cycle(mesh);
    if (++since_snapshot_ < params_.window) continue;
    const double drift = max_drift(mesh) / (since_snapshot_ * static_cast<double>(alpha_));
    if (!std::isfinite(drift) || !mesh.all_finite())
      throw NumericalError("the simulation produced non-finite positions after " + std::to_string(status_.cycles) +
                           " cycles");
    status_.drift = drift;
    cycle_converged_ = drift < params_.drift_tolerance;
    status_.exhausted = !cycle_converged_ && status_.cycles >= params_.max_cycles;
    snapshot(mesh);
  }
  if (cycle_converged_ && !status_.converged && !status_.exhausted) {
    if (pull_x_.empty()) {
      pull_x_ = mesh.x;
      pull_y_ = mesh.y;
      pull_z_ = mesh.z;
    }
    project(mesh, budget - used);
    if (status_.converged || status_.exhausted) {
      for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
        pull_x_[v] -= mesh.x[v];
        pull_y_[v] -= mesh.y[v];
        pull_z_[v] -= mesh.z[v];
      }
    }
    if (!mesh.all_finite()) throw NumericalError("the stretch projection produced non-finite positions");
  }
  return status_;
}

}  // namespace plushie
