// L-BFGS driver for the tension-field energy. Its vector operations are serial loops in a fixed order
// and the energy and gradient come from tension_field.cpp, which is thread-count independent, so every
// iterate is bit-identical for any number of threads.
#include "engine/sim/energy_solver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "engine/core/error.hpp"

namespace plushie {

namespace {

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

void EnergySolver::reset(SimMesh& mesh, bool /*warm: L-BFGS always resumes from the current shape*/) {
  mesh.face_origin.clear();  // it keeps no per-face state to carry over a remesh
  rest_.build(mesh);
  double total_area = 0.0;
  for (double a : rest_.area) total_area += a;
  // Size R: a pillow of two discs of radius a has total area 2 pi a^2. Membrane tension under pressure p
  // is about p R / 2, and the penalty's stress is k x overstretch, so k = p R / (2 residual).
  const double size = std::sqrt(total_area / (2.0 * std::numbers::pi));
  tf_.pressure = 1.0;
  tf_.stretch_max = 1.0 + params_.stretch_tolerance;
  tf_.stiffness = tf_.pressure * size / (2.0 * params_.penalty_residual);
  step_cap_ = 0.5 * mesh.mean_rest_length();
  x_.resize(static_cast<size_t>(mesh.num_vertices()) * 3);
  for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
    x_[3 * v] = mesh.x[v];
    x_[3 * v + 1] = mesh.y[v];
    x_[3 * v + 2] = mesh.z[v];
  }
  energy_ = tension_field_energy(mesh, rest_, tf_, x_, g_, face_grad_);
  s_hist_.clear();
  y_hist_.clear();
  rho_hist_.clear();
  status_ = {};
  status_.residual = residual_of(g_);
}

double EnergySolver::residual_of(const std::vector<double>& g) const {
  // Root mean square over the cloth of each vertex's force imbalance relative to its pressure load.
  double num = 0.0, den = 0.0;
  for (size_t v = 0; v < rest_.vertex_area.size(); ++v) {
    const double load = tf_.pressure * rest_.vertex_area[v];
    num += g[3 * v] * g[3 * v] + g[3 * v + 1] * g[3 * v + 1] + g[3 * v + 2] * g[3 * v + 2];
    den += load * load;
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

double EnergySolver::residual(const SimMesh& mesh) {
  std::vector<double> x(static_cast<size_t>(mesh.num_vertices()) * 3), g;
  for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
    x[3 * v] = mesh.x[v];
    x[3 * v + 1] = mesh.y[v];
    x[3 * v + 2] = mesh.z[v];
  }
  tension_field_energy(mesh, rest_, tf_, x, g, face_grad_);
  return residual_of(g);
}

void EnergySolver::write_back(SimMesh& mesh) const {
  for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
    mesh.x[v] = static_cast<float>(x_[3 * v]);
    mesh.y[v] = static_cast<float>(x_[3 * v + 1]);
    mesh.z[v] = static_cast<float>(x_[3 * v + 2]);
  }
}

SimStatus EnergySolver::run(SimMesh& mesh, int64_t budget) {
  if (x_.size() != static_cast<size_t>(mesh.num_vertices()) * 3) reset(mesh);
  const size_t n = x_.size();
  std::vector<double> d(n), x_new(n), g_new(n), alpha_hist;
  for (int64_t it = 0; it < budget && !status_.converged && !status_.exhausted; ++it) {
    if (status_.residual < params_.residual_tolerance) {
      status_.converged = true;
      break;
    }
    // Two-loop recursion: d = -H g.
    for (size_t i = 0; i < n; ++i) d[i] = -g_[i];
    const size_t m = s_hist_.size();
    alpha_hist.assign(m, 0.0);
    for (size_t j = m; j-- > 0;) {
      alpha_hist[j] = rho_hist_[j] * dot(s_hist_[j], d);
      for (size_t i = 0; i < n; ++i) d[i] -= alpha_hist[j] * y_hist_[j][i];
    }
    if (m > 0) {
      const double gamma = dot(s_hist_[m - 1], y_hist_[m - 1]) / dot(y_hist_[m - 1], y_hist_[m - 1]);
      for (double& di : d) di *= gamma;
    }
    for (size_t j = 0; j < m; ++j) {
      const double beta = rho_hist_[j] * dot(y_hist_[j], d);
      for (size_t i = 0; i < n; ++i) d[i] += (alpha_hist[j] - beta) * s_hist_[j][i];
    }
    double slope = dot(g_, d);
    if (!(slope < 0)) {  // not a descent direction: restart from steepest descent
      s_hist_.clear();
      y_hist_.clear();
      rho_hist_.clear();
      for (size_t i = 0; i < n; ++i) d[i] = -g_[i];
      slope = dot(g_, d);
    }
    // Never move a vertex by more than half an edge in one step (the energy is only piecewise smooth and
    // -pV is unbounded while the cloth is slack).
    double dmax = 0.0;
    for (size_t v = 0; v < n / 3; ++v)
      dmax = std::max(dmax, std::sqrt(d[3 * v] * d[3 * v] + d[3 * v + 1] * d[3 * v + 1] + d[3 * v + 2] * d[3 * v + 2]));
    double step = dmax > step_cap_ ? step_cap_ / dmax : 1.0;
    // Backtracking line search (Armijo).
    double e_new = 0.0;
    bool accepted = false;
    for (int tries = 0; tries < 40; ++tries, step *= 0.5) {
      for (size_t i = 0; i < n; ++i) x_new[i] = x_[i] + step * d[i];
      e_new = tension_field_energy(mesh, rest_, tf_, x_new, g_new, face_grad_);
      if (std::isfinite(e_new) && e_new <= energy_ + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
    }
    if (!std::isfinite(e_new)) throw NumericalError("the energy solver produced a non-finite energy");
    if (!accepted) {
      // No decrease along d even for tiny steps: the history is stale; drop it and try steepest descent.
      if (s_hist_.empty()) {
        status_.exhausted = true;
        break;
      }
      s_hist_.clear();
      y_hist_.clear();
      rho_hist_.clear();
      continue;
    }
    std::vector<double> s(n), y(n);
    for (size_t i = 0; i < n; ++i) {
      s[i] = x_new[i] - x_[i];
      y[i] = g_new[i] - g_[i];
    }
    const double sy = dot(s, y);
    if (sy > 1e-12 * std::sqrt(dot(s, s) * dot(y, y))) {
      if (s_hist_.size() == static_cast<size_t>(params_.memory)) {
        s_hist_.erase(s_hist_.begin());
        y_hist_.erase(y_hist_.begin());
        rho_hist_.erase(rho_hist_.begin());
      }
      s_hist_.push_back(std::move(s));
      y_hist_.push_back(std::move(y));
      rho_hist_.push_back(1.0 / sy);
    }
    x_.swap(x_new);
    g_.swap(g_new);
    energy_ = e_new;
    ++status_.cycles;
    status_.residual = residual_of(g_);
    status_.exhausted = status_.cycles >= params_.max_iterations;
  }
  if (status_.residual < params_.residual_tolerance) status_.converged = true;
  write_back(mesh);
  status_.max_stretch = max_principal_stretch(mesh, rest_, x_) - 1.0;
  return status_;
}

}  // namespace plushie
