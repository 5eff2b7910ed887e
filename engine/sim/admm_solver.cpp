// ADMM for the stuffed shape under a hard per-triangle stretch limit (admm_solver.hpp): the reset (rest
// shape, penalty, the system's factorization beside the first shape, the stress carried over a remesh)
// and the iteration loop (x-update, face pass, gather, stopping rule, residual balancing). The system
// matrix and the solve are in admm_system.cpp, the face pass in admm_face_pass.cpp (admm_impl.hpp lists
// the files).
//
// Reads:  tri, rest (through TriangleRest), vf_offset/vf_face, pinned, x/y/z at reset
// Writes: per face its own slots of z, u (6 values each), rhs_out and force_out (9 each: each corner's
//         share of the x-update's residual and of the force imbalance); per free vertex its own row of
//         rhs3 (or of the substitutions' buffer, in the factor's order) and of x; x/y/z of the mesh after
//         run()
//
// Why the result does not depend on the thread count: every face writes only its own slots and every
// vertex gathers its faces' corner values in ascending CSR order; sums over faces and vertices go through
// par::deterministic_reduce over a fixed split; the system's factorization and solve do not depend on it
// (admm_system.cpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/sim/admm_impl.hpp"
#include "engine/sim/admm_transfer.hpp"

namespace plushie {

namespace {

constexpr int64_t kCheckEvery = 4;  // iterations between checks of the stopping rule (run())

}  // namespace

FaceSums AdmmSolver::Impl::face_pass(const SimMesh& m, bool update_multipliers, bool with_force) {
  const FaceData fd{m.tri.data(), x.data(), rest.area.data(), b.data(), z.data(), u.data(), rhs_out.data(),
                    force_out.data(), alpha, smax, rho, pressure, residual_form};
  return plushie::face_pass(fd, nf, face_lanes, update_multipliers, with_force);
}

double AdmmSolver::Impl::gather(const SimMesh& m, bool with_force) {
  double* const rhs = residual_form ? substitution.rhs_in_factor_order() : nullptr;
  const double num = par::deterministic_reduce(
      0, nv, kVertexGrain, 0.0,
      [&](const par::Range& r, double acc) {
        for (int32_t v = r.begin(); v != r.end(); ++v) {
          if (row[v] < 0) continue;
          double g[3] = {0, 0, 0}, fo[3] = {0, 0, 0};
          for (int32_t j = m.vf_offset[v]; j < m.vf_offset[v + 1]; ++j) {
            const double* o = &rhs_out[static_cast<size_t>(slot[j])];
            g[0] += o[0];
            g[1] += o[1];
            g[2] += o[2];
            if (with_force) {
              const double* q = &force_out[static_cast<size_t>(slot[j])];
              fo[0] += q[0];
              fo[1] += q[1];
              fo[2] += q[2];
            }
          }
          if (residual_form) {
            for (int32_t j = bend_offset[v]; j < bend_offset[v + 1]; ++j)
              for (int d = 0; d < 3; ++d) {
                const double kx = bend_coef[j] * x[3 * bend_vertex[j] + d];
                g[d] -= kx;
                fo[d] -= kx;
              }
            double* b = rhs + factor_offset[row[v]];
            for (int d = 0; d < 3; ++d) b[d] = g[d];
          } else {
            if (with_force)
              for (int32_t j = bend_offset[v]; j < bend_offset[v + 1]; ++j)
                for (int d = 0; d < 3; ++d) fo[d] -= bend_coef[j] * x[3 * bend_vertex[j] + d];
            const double prox = rho * mu * rest.vertex_area[v];
            for (int d = 0; d < 3; ++d) rhs3(row[v], d) = g[d] + prox * x[3 * v + d];
          }
          if (with_force) acc += fo[0] * fo[0] + fo[1] * fo[1] + fo[2] * fo[2];
        }
        return acc;
      },
      [](double a, double s) { return a + s; });
  if (!residual_form)
    for (size_t k = 0; k < coupling_val.size(); ++k)
      for (int d = 0; d < 3; ++d) rhs3(coupling_row[k], d) -= coupling_val[k] * x[3 * coupling_vertex[k] + d];
  return load2 > 0 ? std::sqrt(num / load2) : 0.0;
}

bool AdmmSolver::uses_rounded_factor() const { return impl_->use_rounded && !impl_->check_rounded; }
int AdmmSolver::face_lanes() const { return impl_->face_lanes; }
int AdmmSolver::available_face_lanes() { return face_lanes_for(8); }
double AdmmSolver::rho_factor() const { return impl_->rho_factor; }
bool AdmmSolver::rho_swung() const { return impl_->rho_soft_failed; }
bool AdmmSolver::stress_lagged() const { return impl_->stress_lagged; }

AdmmSolver::AdmmSolver(AdmmParams params) : params_(params), impl_(std::make_unique<Impl>()) {}
AdmmSolver::~AdmmSolver() = default;

void AdmmSolver::reset(SimMesh& mesh, bool warm) {
  Impl& s = *impl_;
  // After a remesh (mesh.face_origin) the stress carries over to the new faces; without it a warm start
  // from the old shape rebuilds the stress from nothing (a third more iterations per step on a fine bear).
  // The maps are computed beside the factorization (first_shape below), from the old faces' state: x, tri
  // and u stay until then, and the old rest gradients are kept aside while b is rebuilt.
  // An operation's first reset has no state of the last one's: its stress comes from mesh.face_stress,
  // which the runner stored at the end of that operation (store_stress).
  const bool carries = warm && s.nf > 0 && mesh.face_origin.size() == mesh.tri.size() &&
                       s.tri.size() == static_cast<size_t>(s.nf) && s.u.size() == 6 * static_cast<size_t>(s.nf) &&
                       s.x.size() == 3 * static_cast<size_t>(s.nv) && s.b.size() == 6 * static_cast<size_t>(s.nf);
  const bool carries_stored = !carries && mesh.face_origin.size() == mesh.tri.size() && !mesh.face_stress.empty() &&
                              mesh.face_stress.size() % 9 == 0;
  std::vector<int32_t> stored_origin;
  std::vector<float> stored_stress;
  if (carries_stored) {
    stored_origin = mesh.face_origin;
    stored_stress = std::move(mesh.face_stress);
  }
  mesh.face_stress.clear();
  const bool same_topology = s.nv == mesh.num_vertices() && s.nf == mesh.num_faces() && mesh.face_origin.empty();
  std::vector<int32_t> origin;
  HugeVector<double> b_old;
  if (carries) {
    origin = std::move(mesh.face_origin);
    b_old.swap(s.b);
  }
  mesh.face_origin.clear();
  s.nv = mesh.num_vertices();
  s.nf = mesh.num_faces();
  s.rest.build(mesh);
  s.b.resize(6 * static_cast<size_t>(s.nf));
  par::parallel_for(0, s.nf, kFaceGrain, [&](const par::Range& r) {
    for (int32_t f = r.begin(); f != r.end(); ++f) {
      const double a00 = s.rest.inv00[f], a01 = s.rest.inv01[f], a10 = s.rest.inv10[f], a11 = s.rest.inv11[f];
      double* bf = &s.b[6 * static_cast<size_t>(f)];
      bf[0] = -(a00 + a10);
      bf[1] = -(a01 + a11);
      bf[2] = a00;
      bf[3] = a01;
      bf[4] = a10;
      bf[5] = a11;
    }
  });
  double total_area = 0.0;
  for (int32_t f = 0; f < s.nf; ++f) total_area += s.rest.area[f];
  // Size R: a pillow of two discs of radius a has total area 2 pi a^2; membrane tension about p R / 2.
  const double size = std::sqrt(total_area / (2.0 * std::numbers::pi));
  s.pressure = 1.0;
  s.smax = 1.0 + params_.stretch_tolerance;
  // Over-relaxation speeds the long way from a flat pattern; from a nearby equilibrium it overshoots
  // (a 1% larger pillow: 32 iterations with 1.5, 12 without).
  s.alpha = warm && same_topology ? 1.0 : params_.over_relaxation;
  s.face_lanes = face_lanes_for(params_.max_lanes);
  s.substitution.set_wide_lanes(params_.max_lanes >= 4);
  const double rho_unit = s.pressure * size / 2.0;
  // A weak pull towards the previous iterate: fixes the free translation (the Laplacian's null space).
  s.mu = 1e-4 / (size * size);
  s.load2 = 0.0;
  for (int32_t v = 0; v < s.nv; ++v) s.load2 += std::pow(s.pressure * s.rest.vertex_area[v], 2);

  s.row.assign(s.nv, -1);
  s.free_vertices.clear();
  for (int32_t v = 0; v < s.nv; ++v)
    if (!mesh.pinned[v]) {
      s.row[v] = static_cast<int32_t>(s.free_vertices.size());
      s.free_vertices.push_back(v);
    }
  const int32_t n = static_cast<int32_t>(s.free_vertices.size());
  // A softened penalty carries over to the next equilibrium of the same cloth (a fit step, a remesh): it
  // was needed there, and softening again would cost a second factorization. So does the verdict of a
  // mesh too small to soften (create's coarse level) onto a finer one. Multipliers that carry over (kept,
  // or mapped onto a new mesh) are rescaled to this reset's rho, so that the stress stays.
  if (!warm) s.rho_soft_failed = false;
  const double last_factor = s.rho_factor;
  // A matrix this large gets CHOLMOD's supernodal factor, which the substitutions read (residual form).
  const bool supernodal = n >= params_.supernodal_from;
  const bool large = supernodal && params_.rho_soft > 0 && params_.rho_soft < 1;
  if (!(warm && !s.rho_soft_failed && large)) s.rho_factor = 1.0;
  else if (!same_topology) s.rho_factor = s.stress_lagged ? params_.rho_soft : 1.0;
  s.stress_lagged = s.rho_factor != 1.0;  // a carried softer rho: this cloth lags
  const double u_scale = last_factor / s.rho_factor;
  s.rho_balanced = s.rho_factor != 1.0;
  s.rho = params_.rho_scale * s.rho_factor * rho_unit;
  // The system matrix. After a fit step (same triangles, pins and seam-bending entries) only its values
  // change: they are summed in place, column by column, through the slots found with the pattern.
  const double kb = params_.seam_bending * s.pressure * std::pow(size, 4);
  s.seam_bending(mesh, kb);
  const bool in_place = s.pattern_holds(mesh);
  if (!in_place) s.build_pattern(mesh);
  s.fill_values(mesh);
  // The factorization depends on the rest shape only, and CHOLMOD runs on one thread (its BLAS is
  // serial): a remesh's stress maps (from the old faces' state), the first shape's tables and its face
  // pass, which do not depend on it, run beside it, hidden behind the factorization. The face pass needs to know whether the iteration will solve in residual form:
  // the supernodal factor's, checked once it is read.
  const bool expect_residual_form = supernodal;
  bool residual_form = false;
  auto factor = [&] { residual_form = s.factor_system(params_, n, in_place, supernodal); };
  std::vector<double> carried;
  auto first_shape = [&] {
    if (carries) carried = stress_maps(origin, s.tri, s.x, s.u, b_old);
    double carried_scale = u_scale;
    if (carries_stored) {
      // Stored as the true stress (the scaled multipliers times their rho): scaled to this reset's rho.
      carried.assign(9 * static_cast<size_t>(s.nf), 0.0);
      const int64_t stored_faces = static_cast<int64_t>(stored_stress.size() / 9);
      for (int32_t f = 0; f < s.nf; ++f) {
        const int32_t g = stored_origin[f];
        if (g < 0 || g >= stored_faces) continue;
        for (int k = 0; k < 9; ++k) carried[9 * static_cast<size_t>(f) + k] = stored_stress[9 * static_cast<size_t>(g) + k];
      }
      carried_scale = 1.0 / s.rho;
    }
    s.x.resize(3 * static_cast<size_t>(s.nv));
    // The face pass writes every corner before the gather reads it: no need to clear them.
    s.rhs_out.resize(9 * static_cast<size_t>(s.nf));
    s.force_out.resize(9 * static_cast<size_t>(s.nf));
    s.slot.resize(mesh.vf_face.size());
    par::parallel_for(0, s.nv, kVertexGrain, [&](const par::Range& r) {
      for (int32_t v = r.begin(); v != r.end(); ++v) {
        s.x[3 * v] = mesh.x[v];
        s.x[3 * v + 1] = mesh.y[v];
        s.x[3 * v + 2] = mesh.z[v];
        for (int32_t j = mesh.vf_offset[v]; j < mesh.vf_offset[v + 1]; ++j) {
          const int32_t f = mesh.vf_face[j];
          s.slot[j] = 9 * f + 3 * Impl::corner_of(mesh.tri[f], v);
        }
      }
    });
    const bool keeps_multipliers = warm && same_topology && s.z.size() == 6 * static_cast<size_t>(s.nf);
    if (keeps_multipliers && u_scale != 1.0) s.scale_multipliers(u_scale);
    if (!keeps_multipliers) {
      // Cold start: z = F(x) projected; no stress yet, or the stress carried over a remesh.
      s.z.resize(6 * static_cast<size_t>(s.nf));
      s.u.resize(6 * static_cast<size_t>(s.nf));
      par::parallel_for(0, s.nf, kFaceGrain, [&](const par::Range& r) {
        for (int32_t f = r.begin(); f != r.end(); ++f) {
          double f0[3], f1[3];
          s.deformation(mesh, f, f0, f1);
          clamp_stretch(f0, f1, s.smax, &s.z[6 * static_cast<size_t>(f)], &s.z[6 * static_cast<size_t>(f) + 3]);
          double* uf = &s.u[6 * static_cast<size_t>(f)];
          if (carried.empty()) {
            std::fill_n(uf, 6, 0.0);
            continue;
          }
          carry_stress(&carried[9 * static_cast<size_t>(f)], f0, f1, carried_scale, uf);
        }
      });
    }
    s.tri = mesh.tri;
    s.residual_form = expect_residual_form;
    s.face_pass(mesh, false, true);
  };
  par::beside(factor, first_shape);
  if (residual_form != expect_residual_form) {  // no factor, or one that could not be read: CHOLMOD's solve
    s.residual_form = residual_form;
    s.face_pass(mesh, false, true);
  }
  // The simplicial path's right-hand side; the supernodal one writes into the substitutions' buffer.
  if (s.residual_form) s.rhs3.resize(0, 3);
  else s.rhs3.resize(n, 3);
  s.force_residual = s.gather(mesh, true);
  s.rho_soft_stretch = 0.0;  // a carried soft penalty is judged against this equilibrium's first check
  status_ = {};
  s.best_force = INFINITY;
  s.best_at = 0;
  phase_times_ = {};
  status_.residual = s.force_residual;
  stretch_residual_ = 0.0;
  tolerance_factor_ = 1.0;
  settle_until_ = -1;
}

void AdmmSolver::store_stress(SimMesh& mesh) const {
  const Impl& s = *impl_;
  mesh.face_stress.clear();
  if (s.nf != mesh.num_faces() || s.tri != mesh.tri || s.u.size() != 6 * static_cast<size_t>(s.nf)) return;
  std::vector<int32_t> same(static_cast<size_t>(s.nf));
  std::iota(same.begin(), same.end(), 0);
  // The x the multipliers were last updated with, which mesh.x is (rounded to floats).
  const std::vector<double> maps = stress_maps(same, s.tri, s.x, s.u, s.b);
  mesh.face_stress.resize(maps.size());
  for (size_t k = 0; k < maps.size(); ++k) mesh.face_stress[k] = static_cast<float>(s.rho * maps[k]);
}

void AdmmSolver::settle() {
  tolerance_factor_ = params_.settle_tolerance;
  settle_until_ = status_.cycles + params_.settle_iterations;
  status_.converged = false;
  status_.exhausted = false;
}

void AdmmSolver::balance_rho(SimMesh& mesh) {
  // Residual balancing (Boyd et al. 2011, 3.4.1), once per equilibrium: where the stress lags far behind
  // the stretch (the force imbalance, in units of its tolerance, over rho_balance times the stretch
  // residual in its own), the penalty holds the cloth back more than the limit needs, the case of the
  // wrinkled cloth at a star's crotches; a softer one lets it settle sooner. Only where an iteration is
  // dear (the supernodal path), since each change is a factorization.
  Impl& s = *impl_;
  if (status_.converged || !(params_.rho_soft > 0 && params_.rho_soft < 1)) return;
  if (!s.rho_balanced) {
    if (s.rho_soft_failed || status_.cycles < params_.rho_balance_after) return;
    const double qf = s.force_residual / params_.residual_tolerance;
    const double qs = stretch_residual_ / params_.stretch_residual_tolerance;
    if (!(qf > 1.0 && qf > params_.rho_balance * qs)) return;
    s.rho_balanced = true;
    s.stress_lagged = true;
    if (!s.residual_form) return;  // a small mesh: only noted, for the finer mesh a remesh may bring
    s.rho_soft_residual = s.force_residual;
    s.rho_soft_stretch = stretch_residual_;
    s.rho_factor = params_.rho_soft;
    s.set_rho(mesh, s.rho * params_.rho_soft);
    return;
  }
  if (s.rho_factor == 1.0) return;
  if (s.rho_soft_stretch == 0.0) {  // carried over from the last equilibrium: this one's first check
    s.rho_soft_residual = s.force_residual;
    s.rho_soft_stretch = stretch_residual_;
    return;
  }
  // Too soft for this shape: the stretch (or the imbalance) grows where it should fall, a smooth mode
  // swinging under the linearized pressure (a taut pillow). Back to the stable penalty, for this
  // cloth's later equilibria too.
  if (!(stretch_residual_ <= 2.0 * s.rho_soft_stretch && s.force_residual <= 2.0 * s.rho_soft_residual)) {
    s.rho_soft_failed = true;
    s.set_rho(mesh, s.rho / s.rho_factor);
    s.rho_factor = 1.0;
  }
}

SimStatus AdmmSolver::run(SimMesh& mesh, int64_t budget) {
  Impl& s = *impl_;
  if (s.nv != mesh.num_vertices() || s.nf != mesh.num_faces()) reset(mesh);
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  for (int64_t it = 0; it < budget && !status_.converged && !status_.exhausted; ++it) {
    const auto t0 = Clock::now();
    s.solve();
    ++status_.cycles;
    // The force imbalance costs a third of the face pass and the gather: measured every kCheckEvery
    // iterations only (counted from the reset, so the stopping iteration does not depend on the budgets).
    const bool check = status_.cycles % kCheckEvery == 0;
    const auto t1 = Clock::now();
    const FaceSums sums = s.face_pass(mesh, true, check);
    const auto t2 = Clock::now();
    const double fr = s.gather(mesh, check);
    const auto t3 = Clock::now();
    ++phase_times_.iterations;
    phase_times_.solve_ms += ms(t0, t1);
    phase_times_.faces_ms += ms(t1, t2);
    phase_times_.gather_ms += ms(t2, t3);
    stretch_residual_ = sums.area > 0 ? std::sqrt(sums.primal / sums.area) : 0.0;
    if (!std::isfinite(stretch_residual_) || !std::isfinite(s.x[0]))
      throw NumericalError("the ADMM solver produced non-finite positions");
    status_.exhausted = status_.cycles >= params_.max_iterations;
    if (!check) continue;
    s.force_residual = fr;
    status_.residual = s.force_residual;
    if (!std::isfinite(s.force_residual)) throw NumericalError("the ADMM solver produced non-finite positions");
    const bool within = s.force_residual < params_.residual_tolerance && stretch_residual_ < params_.stretch_residual_tolerance;
    // Settling stops at its tighter rule or its bound, but never outside the plain rule.
    const bool settled = settle_until_ < 0 || status_.cycles >= settle_until_ ||
                         (s.force_residual < tolerance_factor_ * params_.residual_tolerance &&
                          stretch_residual_ < tolerance_factor_ * params_.stretch_residual_tolerance);
    status_.converged = within && settled;
    if (settle_until_ < 0 && params_.plateau_iterations > 0) {
      if (s.force_residual < 0.98 * s.best_force) {
        s.best_force = s.force_residual;
        s.best_at = status_.cycles;
      } else if (s.force_residual < params_.plateau_tolerance * params_.residual_tolerance &&
                 stretch_residual_ < params_.stretch_residual_tolerance && status_.cycles - s.best_at >= params_.plateau_iterations) {
        status_.converged = true;
      }
    }
    status_.exhausted = !status_.converged && status_.exhausted;
    if (settle_until_ < 0) balance_rho(mesh);  // the verdict is the equilibrium's, not the settling's
  }
  for (int32_t v = 0; v < s.nv; ++v) {
    mesh.x[v] = static_cast<float>(s.x[3 * v]);
    mesh.y[v] = static_cast<float>(s.x[3 * v + 1]);
    mesh.z[v] = static_cast<float>(s.x[3 * v + 2]);
  }
  // A pass over every face: only for the result, not for the shapes a caller watches on the way.
  if (status_.converged || status_.exhausted) status_.max_stretch = max_principal_stretch(mesh, s.rest, s.x) - 1.0;
  return status_;
}

}  // namespace plushie
