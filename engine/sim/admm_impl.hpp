#pragma once
// AdmmSolver's state, shared by the solver's compilation units (internal to engine/sim):
//   admm_solver.cpp     the reset and the iteration loop (x-update, face pass, gather, dual update,
//                       stopping rule, residual balancing)
//   admm_system.cpp     the system matrix K: its pattern, values, the seams' bending, the factorization
//                       and the x-update's solve
//   admm_transfer.cpp   the stress carried across a remesh (per-face maps from the old faces' state)
//   admm_face_pass.cpp  the face pass at 2, 4 or 8 lanes (admm_faces_w4.cpp, admm_faces_w8.cpp)
// Only the first two include Eigen's sparse and CHOLMOD headers.
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/huge_pages.hpp"
#include "engine/core/parallel.hpp"
#include "engine/sim/admm_face_pass.hpp"
#include "engine/sim/admm_solver.hpp"
#include "engine/sim/supernodal_solve.hpp"
#include "engine/sim/tension_field.hpp"
#include "engine/sim/workspace.hpp"

namespace plushie {

struct AdmmSolver::Impl {
  int32_t nv = 0, nf = 0;
  TriangleRest rest;
  HugeVector<double> b;        // per face 6: dF/dx_c column j, index 2c + j
  HugeVector<double> z, u;     // per face 6: column 0 xyz, column 1 xyz
  // Large arrays on huge pages (engine/core/huge_pages.hpp).
  // per face 9, per corner k at 3k: the face's share of the next right-hand side (xyz), and in the other
  // array of the force imbalance (written only on iterations that check convergence). Two arrays, so
  // that the other iterations write and read only the first.
  HugeVector<double> rhs_out, force_out;
  HugeVector<int32_t> slot;    // per vf_face entry j of vertex v: the offset 9 f + 3 k of v's corner
  std::vector<double> x;       // #V x 3
  std::vector<std::array<int32_t, 3>> tri;  // the faces x and u were last reset for (to carry u over a remesh)
  std::vector<int32_t> row;    // free vertex -> matrix row, -1 when pinned
  std::vector<int32_t> free_vertices;
  std::vector<double> coupling_val;  // K entries between a free row and a pinned vertex (right-hand side)
  std::vector<int32_t> coupling_row, coupling_vertex;
  // The x-update solves for the correction of x from the residual b - K x (the supernodal factor, whose
  // substitutions may read it rounded), or for x from b (small meshes: CHOLMOD's simplicial factor).
  bool residual_form = false;
  int face_lanes = 2;  // faces at once in the face pass: 2 (SSE2), 4 (AVX2) or 8 (AVX-512)
  std::vector<int> analyzed_outer, analyzed_inner;  // the pattern the symbolic factorization is for
  // The seams' bending stiffness Kb (part of the system matrix) row by row, for the force imbalance.
  std::vector<int32_t> bend_offset, bend_vertex;
  std::vector<double> bend_coef;
  // CHOLMOD's supernodal Cholesky: at 200k vertices it factors in well under half of Eigen's
  // SimplicialLDLT's time (docs/performance.md).
  struct Cholesky : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> {
    const cholmod_factor* factor() const { return m_cholmodFactor; }
  };
  Cholesky chol;
  // The substitutions on every core instead of CHOLMOD's one-thread solve (supernodal_solve.hpp); CHOLMOD's
  // solve only if its factor is not in the form that reads.
  SupernodalSolve substitution;
  Eigen::MatrixXd rhs3, sol3;  // free rows x 3 coordinates (the simplicial path)
  // The supernodal path writes the right-hand side straight into the substitutions' buffer, in the
  // factor's order, and adds the correction to x from there (no permuted copies): per free row its
  // offset 3 k there, per factor row k the offset of its vertex in x.
  std::vector<int32_t> factor_offset, x_offset;
  std::vector<double> rhs_kept;  // the right-hand side kept for the rounded factor's check
  void place_factor_rows();
  double rho = 1.0, mu = 0.0, pressure = 1.0, smax = 1.0, alpha = 1.0;
  double load2 = 0.0;  // sum over vertices of (p a_v)^2
  double force_residual = 0.0;

  // F of face f at positions x, as two columns.
  void deformation(const SimMesh& m, int32_t f, double f0[3], double f1[3]) const {
    const auto& t = m.tri[f];
    const double* bf = &b[6 * static_cast<size_t>(f)];
    for (int d = 0; d < 3; ++d) {
      f0[d] = bf[0] * x[3 * t[0] + d] + bf[2] * x[3 * t[1] + d] + bf[4] * x[3 * t[2] + d];
      f1[d] = bf[1] * x[3 * t[0] + d] + bf[3] * x[3 * t[1] + d] + bf[5] * x[3 * t[2] + d];
    }
  }

  // One pass over faces at the current x (admm_face_pass.hpp): optionally the z and u updates, then each
  // face's corner contributions to the next x-update's right-hand side (pressure + rho A D^T (z - u)), or
  // with residual_form to its residual at x (less rho A D^T F(x)), and to the force imbalance (pressure -
  // rho A D^T u). Returns the primal sums.
  FaceSums face_pass(const SimMesh& m, bool update_multipliers, bool with_force);

  // Gathers the corner values into rhs3 (free rows): the x-update's right-hand side b, or with
  // residual_form (into the substitutions' buffer, in the factor's order) its residual b - K x (less the
  // seams' bending force Kb x, which is part of K; the pull rho mu M x is in both b and K x and cancels);
  // with_force: also returns the RMS force imbalance / load (else 0).
  double gather(const SimMesh& m, bool with_force);

  // The system matrix K = rho sum_t A_t D_t^T D_t + rho mu M + Kb over the free rows, and the couplings
  // to pinned vertices (for the right-hand side b; the residual form sees every corner). Its pattern (per
  // free column: the vertex, its free neighbours, its seam-bending partners) changes only with the triangles, the pins and the seams' bending entries; build_pattern()
  // also records, for each column, where each of its contributions lands, so that fill_values() sums
  // every column on its own (in parallel, in a fixed order) at each reset.
  Eigen::SparseMatrix<double> K;
  std::vector<int64_t> dest_offset;  // per free column: its first slot in dest
  HugeVector<int32_t> dest;          // per contribution, in fill order: its index in K's values
  std::vector<std::array<int32_t, 3>> patterned_tri;
  std::vector<uint8_t> patterned_pinned;
  std::vector<int32_t> patterned_bend_offset, patterned_bend_vertex;
  double face_value(int32_t f, int i, int j) const {
    const double* bf = &b[6 * static_cast<size_t>(f)];
    return rho * rest.area[f] * (bf[2 * i] * bf[2 * j] + bf[2 * i + 1] * bf[2 * j + 1]);
  }
  static int corner_of(const std::array<int32_t, 3>& t, int32_t v) { return t[0] == v ? 0 : (t[1] == v ? 1 : 2); }
  void add_coupling(double val, int32_t r, int32_t vertex) {
    coupling_val.push_back(val);
    coupling_row.push_back(r);
    coupling_vertex.push_back(vertex);
  }
  // Calls each(row or -1, value, vertex) for every contribution to free vertex v's column, in fill order:
  // its faces' entries, the mass term, the seams' bending (admm_system.cpp).
  template <class Each>
  void column_contributions(const SimMesh& m, int32_t v, Each&& each) const;
  // True when K's pattern and dest still hold for this mesh and its seams' bending entries.
  bool pattern_holds(const SimMesh& m) const {
    return K.rows() == static_cast<Eigen::Index>(free_vertices.size()) && !dest_offset.empty() &&
           patterned_tri == m.tri && patterned_pinned == m.pinned && patterned_bend_offset == bend_offset &&
           patterned_bend_vertex == bend_vertex;
  }
  void build_pattern(const SimMesh& m);
  void fill_values(const SimMesh& m);

  // Fills bend_offset, bend_vertex, bend_coef: the seams' bending stiffness Kb row by row (kb its scale).
  void seam_bending(const SimMesh& m, double kb);

  // |r - K dx| / |r| for r and dx in the factor's order: how far the rounded factor's correction falls short.
  double correction_shortfall(const double* r, const double* dx) const;
  bool use_rounded = false;     // the substitutions read the rounded factor
  bool check_rounded = false;   // the next solve checks that the rounded factor contracts the correction
  double shortfall_limit = 0.1;

  // x += K^-1 r with residual_form (r, the residual of the x-update's system at the current x, in the
  // substitutions' buffer), else x = K^-1 b (b = rhs3).
  void solve();

  // The penalty's scale relative to AdmmParams::rho_scale: rho_soft once the stress lags the stretch
  // (the iteration's residual balancing), back to 1 for good if the softer one diverges.
  double rho_factor = 1.0;
  bool rho_balanced = false;       // this reset's balancing check has fired
  bool rho_soft_failed = false;    // the softer penalty swung since the last cold reset: not again
  bool stress_lagged = false;      // this equilibrium met the balancing rule (on a small mesh too)
  double best_force = INFINITY;    // the lowest force imbalance of this equilibrium (the plateau rule) ...
  int64_t best_at = 0;             // ... and the iteration it was reached
  double rho_soft_residual = 0.0;  // the force residual when it was softened
  double rho_soft_stretch = 0.0;   // and the stretch residual (0: taken at the next check)
  // The numeric factorization of K's values (the caller holds a CholmodGuard).
  void factorize();
  void scale_multipliers(double scale) {
    par::parallel_for(0, nf, kFaceGrain, [&](const par::Range& r) {
      for (size_t k = 6 * static_cast<size_t>(r.begin()); k != 6 * static_cast<size_t>(r.end()); ++k) u[k] *= scale;
    });
  }
  // Changes rho to new_rho: refactors K (same pattern) and rescales u so that the stress rho u stays.
  void set_rho(const SimMesh& m, double new_rho);
  // Factors K for this reset (its symbolic analysis only when the pattern changed) and reads the factor
  // for the substitutions; returns whether the iteration solves in residual form (the supernodal factor).
  // n: the free rows; in_place: K's pattern held since the last reset.
  bool factor_system(const AdmmParams& params, int32_t n, bool in_place, bool supernodal);
};

}  // namespace plushie
