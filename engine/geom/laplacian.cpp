#include "engine/geom/laplacian.hpp"

#include "engine/core/cholmod_threads.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>

namespace plushie {

namespace {
// Free vertices from which the factor is supernodal.
constexpr Eigen::Index kSupernodalFrom = 5000;
}  // namespace

struct LaplacianRelaxer::Impl {
  int32_t n = 0;
  std::vector<int32_t> free_index;   // vertex -> column among free vertices, -1 if fixed
  std::vector<int32_t> fixed_index;  // vertex -> column among fixed vertices, -1 if free
  Eigen::SparseMatrix<double> LtB;   // L_I^T L_B  (#free x #fixed)
  // Factors L_I^T L_I. CHOLMOD's supernodal Cholesky for large patches: at 100k vertices a patch's
  // bi-Laplacian took 2.8 s with Eigen's SimplicialLDLT, a fifth of a 200k-vertex create. Small ones take
  // CHOLMOD's simplicial factor, which calls no BLAS and so needs no lock (cholmod_threads.hpp): two
  // operations at once (a part's two candidates) do not wait for each other.
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>> solver;
  bool supernodal = false;
};

LaplacianRelaxer::LaplacianRelaxer(int32_t n, const std::vector<std::array<int32_t, 3>>& triangles,
                                   const std::vector<uint8_t>& fixed)
    : impl_(std::make_unique<Impl>()) {
  impl_->n = n;
  std::vector<std::vector<int32_t>> nbr(n);
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      nbr[t[k]].push_back(t[(k + 1) % 3]);
      nbr[t[k]].push_back(t[(k + 2) % 3]);
    }
  int32_t nf = 0, nb = 0;
  impl_->free_index.assign(n, -1);
  impl_->fixed_index.assign(n, -1);
  for (int32_t v = 0; v < n; ++v) {
    std::sort(nbr[v].begin(), nbr[v].end());
    nbr[v].erase(std::unique(nbr[v].begin(), nbr[v].end()), nbr[v].end());
    if (fixed[v]) impl_->fixed_index[v] = nb++;
    else impl_->free_index[v] = nf++;
  }
  // Rows of L: (L v)_i = v_i - (1/|N_i|) sum_j v_j, split into free and fixed columns.
  std::vector<Eigen::Triplet<double>> ti, tb;
  for (int32_t i = 0; i < n; ++i) {
    if (nbr[i].empty()) continue;
    const double w = 1.0 / static_cast<double>(nbr[i].size());
    auto put = [&](int32_t v, double c) {
      if (impl_->free_index[v] >= 0) ti.emplace_back(i, impl_->free_index[v], c);
      else tb.emplace_back(i, impl_->fixed_index[v], c);
    };
    put(i, 1.0);
    for (int32_t j : nbr[i]) put(j, -w);
  }
  Eigen::SparseMatrix<double> LI(n, nf), LB(n, nb);
  LI.setFromTriplets(ti.begin(), ti.end());
  LB.setFromTriplets(tb.begin(), tb.end());
  if (nf == 0) return;
  Eigen::SparseMatrix<double> M = LI.transpose() * LI;
  impl_->LtB = LI.transpose() * LB;
  impl_->supernodal = nf >= kSupernodalFrom;
  impl_->solver.setMode(impl_->supernodal ? Eigen::CholmodSupernodalLLt : Eigen::CholmodSimplicialLLt);
  {
    const CholmodGuard guard(impl_->supernodal);
    impl_->solver.compute(M);
  }
  if (impl_->solver.info() != Eigen::Success) throw std::runtime_error("LaplacianRelaxer: factorization failed");
}

LaplacianRelaxer::~LaplacianRelaxer() = default;
LaplacianRelaxer::LaplacianRelaxer(LaplacianRelaxer&&) noexcept = default;
LaplacianRelaxer& LaplacianRelaxer::operator=(LaplacianRelaxer&&) noexcept = default;

void LaplacianRelaxer::relax(const std::vector<Eigen::Vector2d>& before, std::vector<Eigen::Vector2d>& uv) const {
  const Impl& m = *impl_;
  const Eigen::Index nf = m.LtB.rows();
  if (nf == 0) return;
  Eigen::MatrixX2d fixed_pos(m.LtB.cols(), 2);
  for (int32_t v = 0; v < m.n; ++v)
    if (m.fixed_index[v] >= 0) fixed_pos.row(m.fixed_index[v]) = (uv[v] - before[v]).transpose();
  const Eigen::MatrixX2d rhs = -(m.LtB * fixed_pos);
  Eigen::MatrixX2d sol;
  {
    const CholmodGuard guard(m.supernodal);
    sol = m.solver.solve(rhs);
  }
  for (int32_t v = 0; v < m.n; ++v)
    if (m.free_index[v] >= 0) uv[v] = before[v] + sol.row(m.free_index[v]).transpose();
}

}  // namespace plushie
