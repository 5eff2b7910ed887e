// The ADMM solver's linear system: K = rho sum_t A_t D_t^T D_t + rho mu M + Kb over the free rows, its
// pattern and values, the seams' bending stiffness Kb, CHOLMOD's factorization and the x-update's solve
// (CHOLMOD's own, or the project's substitutions on its supernodal factor, supernodal_solve.hpp).
//
// Reads:  tri, pinned, vf_offset/vf_face, the rest gradients b and areas; seam, ve_offset/ve_edge and the
//         edges' rest lengths (the seams' bending); the right-hand side in rhs3 or the substitutions' buffer
// Writes: K's pattern and values (each free column its own), the coupling lists, bend_*; x (each free
//         vertex its own row) after a solve
// Why the result does not depend on the thread count: each column of K is summed by one thread, in the
//         fixed order column_contributions() gives; the factorization is CHOLMOD's serial code (a serial
//         BLAS, called from one thread under CholmodGuard); the substitutions split the work by the
//         factor's structure only; the shortfall's sums go through par::deterministic_reduce.
#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/core/cholmod_threads.hpp"
#include "engine/core/error.hpp"
#include "engine/sim/admm_impl.hpp"

namespace plushie {

template <class Each>
void AdmmSolver::Impl::column_contributions(const SimMesh& m, int32_t v, Each&& each) const {
  for (int32_t j = m.vf_offset[v]; j < m.vf_offset[v + 1]; ++j) {
    const int32_t f = m.vf_face[j];
    const auto& t = m.tri[f];
    const int k = corner_of(t, v);
    for (int i = 0; i < 3; ++i) each(row[t[i]], face_value(f, k, i), t[i]);
  }
  each(row[v], rho * mu * rest.vertex_area[v], v);
  for (int32_t j = bend_offset[v]; j < bend_offset[v + 1]; ++j) each(row[bend_vertex[j]], bend_coef[j], bend_vertex[j]);
}

void AdmmSolver::Impl::build_pattern(const SimMesh& m) {
  const int32_t n = static_cast<int32_t>(free_vertices.size());
  // Per column: its sorted, distinct free rows, and its number of contributions.
  std::vector<int32_t> count(n + 1, 0);
  std::vector<int64_t> contributions(n + 1, 0);
  par::parallel_for(0, n, kVertexGrain, [&](const par::Range& r) {
    std::vector<int32_t> rows;
    for (int32_t c = r.begin(); c != r.end(); ++c) {
      rows.clear();
      int64_t k = 0;
      column_contributions(m, free_vertices[c], [&](int32_t rw, double, int32_t) {
        ++k;
        if (rw >= 0) rows.push_back(rw);
      });
      std::sort(rows.begin(), rows.end());
      count[c + 1] = static_cast<int32_t>(std::unique(rows.begin(), rows.end()) - rows.begin());
      contributions[c + 1] = k;
    }
  });
  for (int32_t c = 0; c < n; ++c) {
    count[c + 1] += count[c];
    contributions[c + 1] += contributions[c];
  }
  K = Eigen::SparseMatrix<double>(n, n);
  K.resizeNonZeros(count[n]);
  std::copy(count.begin(), count.end(), K.outerIndexPtr());
  dest_offset = std::move(contributions);
  dest.resize(static_cast<size_t>(dest_offset[n]));
  int* inner = K.innerIndexPtr();
  par::parallel_for(0, n, kVertexGrain, [&](const par::Range& r) {
    std::vector<int32_t> rows;
    for (int32_t c = r.begin(); c != r.end(); ++c) {
      rows.clear();
      column_contributions(m, free_vertices[c], [&](int32_t rw, double, int32_t) {
        if (rw >= 0) rows.push_back(rw);
      });
      std::sort(rows.begin(), rows.end());
      rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
      std::copy(rows.begin(), rows.end(), inner + count[c]);
      int64_t k = dest_offset[c];
      column_contributions(m, free_vertices[c], [&](int32_t rw, double, int32_t) {
        dest[k++] = rw < 0 ? -1 : count[c] + static_cast<int32_t>(std::lower_bound(rows.begin(), rows.end(), rw) - rows.begin());
      });
    }
  });
  patterned_tri = m.tri;
  patterned_pinned = m.pinned;
  patterned_bend_offset = bend_offset;
  patterned_bend_vertex = bend_vertex;
}

void AdmmSolver::Impl::fill_values(const SimMesh& m) {
  const int32_t n = static_cast<int32_t>(free_vertices.size());
  double* val = K.valuePtr();
  const int* outer = K.outerIndexPtr();
  par::parallel_for(0, n, kVertexGrain, [&](const par::Range& r) {
    for (int32_t c = r.begin(); c != r.end(); ++c) {
      std::fill(val + outer[c], val + outer[c + 1], 0.0);
      int64_t k = dest_offset[c];
      column_contributions(m, free_vertices[c], [&](int32_t, double value, int32_t) {
        const int32_t d = dest[k++];
        if (d >= 0) val[d] += value;
      });
    }
  });
  // The couplings of free rows to pinned vertices (for the right-hand side), where there are pins.
  coupling_val.clear();
  coupling_row.clear();
  coupling_vertex.clear();
  if (static_cast<int32_t>(free_vertices.size()) == nv) return;
  for (int32_t c = 0; c < n; ++c)
    column_contributions(m, free_vertices[c], [&](int32_t rw, double value, int32_t vertex) {
      if (rw < 0) add_coupling(value, c, vertex);
    });
}

// The seams' bending energy kb/2 sum_v w_v |kappa_v|^2 over every vertex v with exactly two seam edges
// (to a and b; ends and junctions of seams have none): kappa_v = ((x_a - x_v) / l_a + (x_b - x_v) / l_b) /
// w_v, w_v = (l_a + l_b) / 2 with the rest lengths, the discrete curvature of the seam line. Quadratic with
// a constant Hessian, so it joins the system matrix and costs nothing per iteration.
void AdmmSolver::Impl::seam_bending(const SimMesh& m, double kb) {
  bend_offset.assign(nv + 1, 0);
  bend_vertex.clear();
  bend_coef.clear();
  if (!(kb > 0) || static_cast<int32_t>(m.seam.size()) != m.num_edges()) return;
  // The seam vertices with their two seam neighbours: each adds a 3x3 block to the rows of all three.
  struct Bend {
    int32_t id[3];
    double c[3];
    double scale;
  };
  std::vector<Bend> bends;
  for (int32_t v = 0; v < nv; ++v) {
    int32_t nb[2], ed[2], count = 0;
    for (int32_t k = m.ve_offset[v]; k < m.ve_offset[v + 1]; ++k) {
      const int32_t e = m.ve_edge[k] >> 1;
      if (!m.seam[e]) continue;
      if (count < 2) {
        nb[count] = m.other_end(m.ve_edge[k]);
        ed[count] = e;
      }
      ++count;
    }
    if (count != 2) continue;
    const double la = m.rest[ed[0]], lb = m.rest[ed[1]];
    if (!(la > 0 && lb > 0)) continue;
    bends.push_back({{nb[0], v, nb[1]}, {1.0 / la, -(1.0 / la + 1.0 / lb), 1.0 / lb}, kb * 2.0 / (la + lb)});
  }
  for (const Bend& bd : bends)
    for (int i = 0; i < 3; ++i) bend_offset[bd.id[i] + 1] += 3;
  for (int32_t v = 0; v < nv; ++v) bend_offset[v + 1] += bend_offset[v];
  bend_vertex.resize(bend_offset[nv]);
  bend_coef.resize(bend_offset[nv]);
  std::vector<int32_t> next(bend_offset.begin(), bend_offset.end() - 1);
  for (const Bend& bd : bends)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int32_t k = next[bd.id[i]]++;
        bend_vertex[k] = bd.id[j];
        bend_coef[k] = bd.scale * bd.c[i] * bd.c[j];
      }
}

void AdmmSolver::Impl::place_factor_rows() {
  const int* perm = static_cast<const int*>(chol.factor()->Perm);
  const int32_t n = static_cast<int32_t>(free_vertices.size());
  factor_offset.resize(n);
  x_offset.resize(n);
  par::parallel_for(0, n, kVertexGrain, [&](const par::Range& r) {
    for (int32_t k = r.begin(); k != r.end(); ++k) {
      factor_offset[perm[k]] = 3 * k;
      x_offset[k] = 3 * free_vertices[perm[k]];
    }
  });
}

double AdmmSolver::Impl::correction_shortfall(const double* r, const double* dx) const {
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const double* val = K.valuePtr();
  const auto sums = par::deterministic_reduce(
      0, static_cast<int32_t>(K.cols()), kVertexGrain, std::pair<double, double>{0.0, 0.0},
      [&](const par::Range& rg, std::pair<double, double> acc) {
        for (int32_t i = rg.begin(); i != rg.end(); ++i)
          for (int d = 0; d < 3; ++d) {
            const double ri = r[factor_offset[i] + d];
            double a = ri;
            for (int p = outer[i]; p < outer[i + 1]; ++p) a -= val[p] * dx[factor_offset[inner[p]] + d];
            acc.first += a * a;
            acc.second += ri * ri;
          }
        return acc;
      },
      [](std::pair<double, double> a, std::pair<double, double> b) {
        return std::pair<double, double>{a.first + b.first, a.second + b.second};
      });
  return sums.second > 0 ? std::sqrt(sums.first / sums.second) : 0.0;
}

void AdmmSolver::Impl::factorize() {
  chol.factorize(K);
  if (chol.info() != Eigen::Success)
    throw NumericalError("the ADMM solver could not factor the cloth's Laplacian (degenerate rest triangles?)");
}

bool AdmmSolver::Impl::factor_system(const AdmmParams& params, int32_t n, bool in_place, bool supernodal) {
  if (n == 0) {  // everything pinned: nothing to factor or solve
    use_rounded = check_rounded = false;
    return false;
  }
  // CHOLMOD's calls, under its lock when supernodal (reading the factor afterwards needs none). The sparsity pattern
  // (and so the fill-reducing ordering) changes only with the topology or the pins; a fit step that
  // changes rest lengths needs only the numeric factorization.
  const bool analyzed = [&] {
    const CholmodGuard guard(supernodal || (chol.factor() && chol.factor()->is_super));
    bool fresh = false;
    if (!in_place) {
      std::vector<int> outer(K.outerIndexPtr(), K.outerIndexPtr() + n + 1);
      std::vector<int> inner(K.innerIndexPtr(), K.innerIndexPtr() + K.nonZeros());
      fresh = outer != analyzed_outer || inner != analyzed_inner;
      if (fresh) {
        // AMD alone: CHOLMOD's default also tries METIS when AMD's fill looks high, which on large
        // pillows costs more than it saves (docs/history.md).
        chol.cholmod().nmethods = 1;
        chol.cholmod().method[0].ordering = CHOLMOD_AMD;
        // A small matrix's supernodes are too small for BLAS calls and threads to pay: the simplicial
        // factor and CHOLMOD's own solve (AdmmParams::supernodal_from).
        chol.cholmod().supernodal = supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
        chol.analyzePattern(K);
        analyzed_outer = std::move(outer);
        analyzed_inner = std::move(inner);
      }
    }
    factorize();
    return fresh;
  }();
  // The numeric factorization keeps the supernodal structure; read it once per analysis (the
  // numeric values exist only after the first factorization).
  if (analyzed || !substitution.ready()) substitution.analyze(chol.factor());
  use_rounded = check_rounded = params.rounded_factor && substitution.ready();
  const bool residual = substitution.ready();
  if (residual) place_factor_rows();
  shortfall_limit = params.rounded_shortfall_limit;
  if (residual) substitution.read_values(chol.factor(), use_rounded);
  return residual;
}

void AdmmSolver::Impl::solve() {
  if (free_vertices.empty()) return;  // everything pinned
  if (residual_form) {
    double* w = substitution.rhs_in_factor_order();
    const size_t n3 = 3 * free_vertices.size();
    const bool check = use_rounded && check_rounded;
    if (check) rhs_kept.assign(w, w + n3);
    substitution.solve_in_place(chol.factor(), use_rounded);
    if (check) {
      check_rounded = false;
      // A contraction of 0.1 per iteration or better costs no extra iterations (the pillows' is far
      // better, docs/solver.md); worse, the doubles take over until the next factorization.
      if (correction_shortfall(rhs_kept.data(), w) > shortfall_limit) {
        use_rounded = false;
        std::copy(rhs_kept.begin(), rhs_kept.end(), w);
        substitution.solve_in_place(chol.factor(), false);
      }
    }
    par::parallel_for(0, static_cast<int32_t>(free_vertices.size()), kVertexGrain, [&](const par::Range& r) {
      for (int32_t k = r.begin(); k != r.end(); ++k)
        for (int d = 0; d < 3; ++d) x[x_offset[k] + d] += w[3 * static_cast<size_t>(k) + d];
    });
    return;
  }
  // One call with the three coordinates as columns.
  {
    const CholmodGuard guard(chol.factor()->is_super);
    sol3 = chol.solve(rhs3);
  }
  par::parallel_for(0, static_cast<int32_t>(free_vertices.size()), kVertexGrain, [&](const par::Range& r) {
    for (int32_t i = r.begin(); i != r.end(); ++i)
      for (int d = 0; d < 3; ++d) x[3 * static_cast<size_t>(free_vertices[i]) + d] = sol3(i, d);
  });
}

void AdmmSolver::Impl::set_rho(const SimMesh& m, double new_rho) {
  scale_multipliers(rho / new_rho);
  rho = new_rho;
  fill_values(m);
  {
    const CholmodGuard guard(chol.factor()->is_super);
    factorize();
  }
  if (residual_form) substitution.read_values(chol.factor(), use_rounded);
  if (use_rounded) check_rounded = true;
  face_pass(m, false, true);
  force_residual = gather(m, true);
}

}  // namespace plushie
