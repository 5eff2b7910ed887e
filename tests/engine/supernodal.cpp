// The three-column supernodal substitution (engine/sim/supernodal_solve.hpp) against CHOLMOD's own solve,
// and its independence of the thread count; the same with the factor's values rounded to float.
#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <cmath>
#include <random>
#include <vector>

#include "engine/core/cholmod_threads.hpp"
#include "engine/sim/supernodal_solve.hpp"
#include "support/fixtures.hpp"
#include "support/skip.hpp"

using namespace plushie;

namespace {

struct Cholesky : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> {
  const cholmod_factor* factor() const { return m_cholmodFactor; }
};

// The graph Laplacian of a pillow's mesh with edge weights from its rest lengths, plus a small mass term:
// the shape of the ADMM system matrix.
Eigen::SparseMatrix<double> pillow_matrix(const SimMesh& m) {
  std::vector<Eigen::Triplet<double>> t;
  for (int32_t e = 0; e < m.num_edges(); ++e) {
    const double w = 1.0 / (m.rest[e] * m.rest[e]);
    t.emplace_back(m.edge_v0[e], m.edge_v1[e], -w);
    t.emplace_back(m.edge_v1[e], m.edge_v0[e], -w);
    t.emplace_back(m.edge_v0[e], m.edge_v0[e], w);
    t.emplace_back(m.edge_v1[e], m.edge_v1[e], w);
  }
  for (int32_t v = 0; v < m.num_vertices(); ++v) t.emplace_back(v, v, 1e-3);
  Eigen::SparseMatrix<double> K(m.num_vertices(), m.num_vertices());
  K.setFromTriplets(t.begin(), t.end());
  K.makeCompressed();
  return K;
}

// A factor of K as the engine makes it: serial OpenMP inside CHOLMOD (its parallel regions,
// uninstrumented, would be reported by ThreadSanitizer and take minutes there).
void factor(Cholesky& chol, const Eigen::SparseMatrix<double>& K) {
  const CholmodGuard guard(true);
  chol.compute(K);
  REQUIRE(chol.info() == Eigen::Success);
}

// A pillow of radius 10 cm at an edge length, its matrix and the matrix's factor.
struct PillowSystem {
  Model m;
  Eigen::SparseMatrix<double> K;
  Cholesky chol;
  explicit PillowSystem(double edge) : m(test::pillow(10.0, edge)), K(pillow_matrix(m.mesh)) { factor(chol, K); }
};

Eigen::MatrixXd random_rhs(Eigen::Index rows) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::MatrixXd b(rows, 3);
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = uni(rng);
  return b;
}

}  // namespace

TEST_CASE("the supernodal substitution solves what CHOLMOD solves, and the same for 1 and 2 threads" *
          doctest::test_suite("concurrent")) {
  // A few supernodes (all "top"); thousands in subtrees; then top supernodes split across threads too.
  for (const double edge : {2.5, 0.5, 0.2}) {
    CAPTURE(edge);
    const PillowSystem sys(edge);
    const Eigen::SparseMatrix<double>& K = sys.K;
    const Cholesky& chol = sys.chol;
    SupernodalSolve sub;
    REQUIRE(sub.analyze(chol.factor()));
    if (edge < 1.0) CHECK(sub.subtrees() >= 8);
    if (edge < 0.3) CHECK(sub.wide_top() >= 1);
    if (edge < 0.3) CHECK(sub.paneled_top() >= 1);
    if (edge < 1.0) CHECK(sub.inverted_blocks() >= 100);
    const Eigen::MatrixXd b = random_rhs(K.rows());
    const Eigen::MatrixXd reference = [&] {
      const CholmodGuard guard(true);
      return Eigen::MatrixXd(chol.solve(b));
    }();
    Eigen::MatrixXd x1(K.rows(), 3), x2(K.rows(), 3);
    tbb::task_arena(1).execute([&] { sub.solve(chol.factor(), b.data(), x1.data()); });
    tbb::task_arena(2).execute([&] { sub.solve(chol.factor(), b.data(), x2.data()); });
    CHECK((x1 - reference).norm() < 1e-10 * reference.norm());
    CHECK((K * x1 - b).norm() < 1e-9 * b.norm());
    CHECK(x1 == x2);
    // The factor's values rounded to float, the narrow supernodes' blocks inverted: a solution within
    // float rounding (not the doubles' one), and one step of refinement with it gains two digits or more.
    sub.read_values(chol.factor(), true);
    Eigen::MatrixXd r1(K.rows(), 3), r2(K.rows(), 3);
    tbb::task_arena(1).execute([&] { sub.solve_rounded(chol.factor(), b.data(), r1.data()); });
    tbb::task_arena(2).execute([&] { sub.solve_rounded(chol.factor(), b.data(), r2.data()); });
    CHECK(r1 == r2);
    const double err = (r1 - reference).norm() / reference.norm();
    CHECK(err > 1e-12);
    CHECK(err < 1e-3);
    const Eigen::MatrixXd residual = b - K * r1;
    Eigen::MatrixXd correction(K.rows(), 3);
    sub.solve_rounded(chol.factor(), residual.data(), correction.data());
    CHECK((r1 + correction - reference).norm() < 0.05 * err * reference.norm());  // measured 2e-5 to 5e-3
  }
}

TEST_CASE("the supernodal substitutions give the same bits with the AVX2 kernels as with the baseline's" *
          PLUSHIE_SKIP_UNLESS(SupernodalSolve::wide_lanes_available(), "this build or processor has no AVX2 substitutions")) {
  for (const double edge : {2.5, 0.5, 0.2}) {
    CAPTURE(edge);
    const PillowSystem sys(edge);
    const Eigen::SparseMatrix<double>& K = sys.K;
    const Cholesky& chol = sys.chol;
    const Eigen::MatrixXd b = random_rhs(K.rows());
    SupernodalSolve wide, narrow;
    narrow.set_wide_lanes(false);
    REQUIRE(wide.wide_lanes());
    REQUIRE(!narrow.wide_lanes());
    for (SupernodalSolve* s : {&wide, &narrow}) {
      REQUIRE(s->analyze(chol.factor()));
      s->read_values(chol.factor(), true);
    }
    Eigen::MatrixXd xw(K.rows(), 3), rw(K.rows(), 3), xn(K.rows(), 3), rn(K.rows(), 3);
    wide.solve(chol.factor(), b.data(), xw.data());
    wide.solve_rounded(chol.factor(), b.data(), rw.data());
    narrow.solve(chol.factor(), b.data(), xn.data());
    narrow.solve_rounded(chol.factor(), b.data(), rn.data());
    CHECK(xn == xw);
    CHECK(rn == rw);
    CHECK((K * xw - b).norm() < 1e-9 * b.norm());
  }
}
