// ADMM for the stuffed shape under a hard per-triangle stretch limit (admm_solver.hpp).
//
// Reads:  tri, rest (through TriangleRest), vf_offset/vf_face, pinned, x/y/z at reset; seam, ve_offset/
//         ve_edge and the edges' rest lengths for the seams' bending stiffness (at reset)
// Writes: per face its own slots of z, u (6 values each), rhs_out and force_out (9 each: each corner's
//         share of the x-update's residual and of the force imbalance); per free vertex its own row of
//         rhs3 (or of the substitutions' buffer, in the factor's order) and of x and, at reset, its own
//         column of K's values and pattern; x/y/z of the mesh after run()
//
// Why the result does not depend on the thread count: every face writes only its own slots and every
// vertex gathers its faces' corner values in ascending CSR order; sums over faces go through
// par::deterministic_reduce over a fixed split; the sparse factorization (CHOLMOD with a serial BLAS,
// called from one thread) is serial code that sees the same numbers, and the substitutions
// (supernodal_solve.cpp) split the work by the factor's structure only.
#include "engine/sim/admm_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
// The AVX2 and AVX-512 face passes need GCC's target pragma (clang, which builds the fuzzers, ignores it).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define PLUSHIE_AVX2_LANES 1
#include <immintrin.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <utility>

#include "engine/core/cholmod_threads.hpp"
#include "engine/core/error.hpp"
#include "engine/core/huge_pages.hpp"
#include "engine/core/parallel.hpp"
#include "engine/sim/stretch_projection.hpp"
#include "engine/sim/supernodal_solve.hpp"
#include "engine/sim/tension_field.hpp"
#include "engine/sim/workspace.hpp"

namespace plushie {

// The face pass four faces at a time where the processor has AVX2 (chosen at run time): the same
// lane-generic code (admm_faces.inl) compiled once more for it, in its own namespace. Without FMA, so that
// every face gets the same bits as with two lanes or one.
#if defined(PLUSHIE_AVX2_LANES)
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {

using Vec4 = double __attribute__((vector_size(32)));

template <class V>
struct Lanes : plushie::Lanes<V> {};  // one face at a time: the baseline's

template <>
struct Lanes<Vec4> {
  using Mask = decltype(Vec4{} > Vec4{});
  static constexpr int n = 4;
  static Vec4 splat(double v) { return Vec4{v, v, v, v}; }
  static Vec4 load(const double* p, std::size_t stride) { return Vec4{p[0], p[stride], p[2 * stride], p[3 * stride]}; }
  static Vec4 gather(const double* const p[4]) { return Vec4{*p[0], *p[1], *p[2], *p[3]}; }
  static void store(double* p, std::size_t stride, Vec4 v) {
    p[0] = v[0];
    p[stride] = v[1];
    p[2 * stride] = v[2];
    p[3 * stride] = v[3];
  }
  static double get(Vec4 v, int i) { return v[i]; }
  static Vec4 sqrt(Vec4 v) { return _mm256_sqrt_pd(v); }
  static Vec4 max0(Vec4 v) { return _mm256_max_pd(v, Vec4{0.0, 0.0, 0.0, 0.0}); }
  static Vec4 select(Mask m, Vec4 a, Vec4 b) {
    return reinterpret_cast<Vec4>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(b) & ~m));
  }
};

#include "engine/sim/admm_faces.inl"

}  // namespace avx2
#pragma GCC pop_options

// Eight faces at a time where it has AVX-512: half the instructions of four and twice the registers (no
// spills), the same time per square root and division. AVX-512 has fused multiply-adds, which would
// change the bits: this file is compiled with -ffp-contract=off (engine/CMakeLists.txt).
#pragma GCC push_options
#pragma GCC target("avx512f")
namespace avx512 {

using Vec8 = double __attribute__((vector_size(64)));

template <class V>
struct Lanes : plushie::Lanes<V> {};

template <>
struct Lanes<Vec8> {
  using Mask = decltype(Vec8{} > Vec8{});
  static constexpr int n = 8;
  static Vec8 splat(double v) { return Vec8{v, v, v, v, v, v, v, v}; }
  static Vec8 load(const double* p, std::size_t s) {
    return Vec8{p[0], p[s], p[2 * s], p[3 * s], p[4 * s], p[5 * s], p[6 * s], p[7 * s]};
  }
  static Vec8 gather(const double* const p[8]) { return Vec8{*p[0], *p[1], *p[2], *p[3], *p[4], *p[5], *p[6], *p[7]}; }
  static void store(double* p, std::size_t s, Vec8 v) {
    for (int i = 0; i < 8; ++i) p[i * s] = v[i];
  }
  static double get(Vec8 v, int i) { return v[i]; }
  // The builtins with a defined pass-through (the intrinsics' own is an uninitialized vector).
  static Vec8 sqrt(Vec8 v) { return __builtin_ia32_sqrtpd512_mask(v, Vec8{}, static_cast<__mmask8>(-1), _MM_FROUND_CUR_DIRECTION); }
  static Vec8 max0(Vec8 v) { return __builtin_ia32_maxpd512_mask(v, Vec8{}, Vec8{}, static_cast<__mmask8>(-1), _MM_FROUND_CUR_DIRECTION); }
  static Vec8 select(Mask m, Vec8 a, Vec8 b) {
    return reinterpret_cast<Vec8>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(b) & ~m));
  }
};

#include "engine/sim/admm_faces.inl"

}  // namespace avx512
#pragma GCC pop_options
#endif

namespace {

#if defined(PLUSHIE_AVX2_LANES)
// The most faces at once that the processor allows, up to `limit` (8, 4 or 2).
int face_lanes_for(int limit) {
  __builtin_cpu_init();  // tests ask while static objects are constructed, maybe before libgcc's own init
  if (limit >= 8 && __builtin_cpu_supports("avx512f")) return 8;
  if (limit >= 4 && __builtin_cpu_supports("avx2")) return 4;
  return 2;
}
void face_range_lanes(int lanes, const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers,
                      bool with_force, FaceSums& acc) {
  if (lanes == 8) avx512::face_range<avx512::Vec8>(fd, begin, end, update_multipliers, with_force, acc);
  else if (lanes == 4) avx2::face_range<avx2::Vec4>(fd, begin, end, update_multipliers, with_force, acc);
  else face_range<Vec2>(fd, begin, end, update_multipliers, with_force, acc);
}
#else
int face_lanes_for(int) { return 2; }
void face_range_lanes(int, const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force,
                      FaceSums& acc) {
  face_range<Vec2>(fd, begin, end, update_multipliers, with_force, acc);
}
#endif

constexpr int64_t kCheckEvery = 4;
// The face pass does enough per face (a projection, a cross product) for two threads to pay from 4k faces
// (the 2k pillow: 31 ms instead of 34); the engine's lighter kernels keep kFaceGrain.
constexpr int32_t kAdmmFaceGrain = 2048;

using Sums = FaceSums;

}  // namespace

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
  // CHOLMOD's supernodal Cholesky: against Eigen's SimplicialLDLT at 200k vertices the factorization takes
  // 0.78 s instead of 2.1 s (docs/performance.md).
  struct Cholesky : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> {
    const cholmod_factor* factor() const { return m_cholmodFactor; }
  };
  Cholesky chol;
  // The substitutions on every core instead of CHOLMOD's one-thread solve (supernodal_solve.hpp): 37 ms
  // instead of 55 per iteration at 200k vertices on 2 threads. CHOLMOD's solve only if its factor is not
  // in the form that reads.
  SupernodalSolve substitution;
  Eigen::MatrixXd rhs3, sol3;  // free rows x 3 coordinates (the simplicial path)
  // The supernodal path writes the right-hand side straight into the substitutions' buffer, in the
  // factor's order, and adds the correction to x from there (no permuted copies: 1 ms of a 200k
  // iteration): per free row its offset 3 k there, per factor row k the offset of its vertex in x.
  std::vector<int32_t> factor_offset, x_offset;
  std::vector<double> rhs_kept;  // the right-hand side kept for the rounded factor's check
  void place_factor_rows() {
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

  // For each face of a new topology, the map M with u = M F on the face of the old topology it lies on
  // (9 per face, row-major; zero where it lies on none): the scaled stress as a map of 3D tangent vectors,
  // so it does not depend on either face's rest frame. u = M F then carries it onto the new face's F.
  // b_old: the rest gradients of the faces x, tri and u are for (the reset rebuilds b for the new faces
  // beside this).
  std::vector<double> stress_maps(const std::vector<int32_t>& origin, const HugeVector<double>& b_old) const {
    const int32_t nf_old = static_cast<int32_t>(tri.size());
    std::vector<double> maps(9 * origin.size(), 0.0);
    par::parallel_for(0, static_cast<int32_t>(origin.size()), kFaceGrain, [&](const par::Range& r) {
      for (int32_t f = r.begin(); f != r.end(); ++f) {
        const int32_t g = origin[f];
        if (g < 0 || g >= nf_old) continue;
        const auto& t = tri[g];
        const double* bg = &b_old[6 * static_cast<size_t>(g)];
        Eigen::Matrix<double, 3, 2> F, U;
        for (int d = 0; d < 3; ++d) {
          F(d, 0) = bg[0] * x[3 * t[0] + d] + bg[2] * x[3 * t[1] + d] + bg[4] * x[3 * t[2] + d];
          F(d, 1) = bg[1] * x[3 * t[0] + d] + bg[3] * x[3 * t[1] + d] + bg[5] * x[3 * t[2] + d];
          U(d, 0) = u[6 * static_cast<size_t>(g) + d];
          U(d, 1) = u[6 * static_cast<size_t>(g) + 3 + d];
        }
        const Eigen::Matrix2d G = F.transpose() * F;
        const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
        if (!(det > 1e-12 * G.trace() * G.trace())) continue;  // a collapsed face carries nothing
        Eigen::Matrix2d Ginv;
        Ginv << G(1, 1) / det, -G(0, 1) / det, -G(1, 0) / det, G(0, 0) / det;
        const Eigen::Matrix3d M = U * Ginv * F.transpose();
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(&maps[9 * static_cast<size_t>(f)]);
        out = M;
      }
    });
    return maps;
  }

  // One pass over faces at the current x: optionally the z and u updates, then each face's corner
  // contributions to the next x-update's right-hand side (pressure + rho A D^T (z - u)), or with
  // residual_form to its residual at x (less rho A D^T F(x)), and to the force imbalance (pressure -
  // rho A D^T u). Returns the primal sums. The pass is bound by its arithmetic (1.85 x faster on two
  // threads than on one), so it works on several faces at once (admm_faces.inl): the 200k pillow's pass
  // 12.0-12.7 ms one face at a time, 8.8-9.6 two (SSE2), 5.7-6.0 four (AVX2; plushie_bench --iteration),
  // 4.6-5.6 eight (AVX-512).
  Sums face_pass(const SimMesh& m, bool update_multipliers, bool with_force) {
    const FaceData fd{m.tri.data(), x.data(), rest.area.data(), b.data(), z.data(), u.data(), rhs_out.data(),
                      force_out.data(), alpha, smax, rho, pressure, residual_form};
    return par::deterministic_reduce(
        0, nf, kAdmmFaceGrain, Sums{},
        [&](const par::Range& r, Sums acc) {
          face_range_lanes(face_lanes, fd, r.begin(), r.end(), update_multipliers, with_force, acc);
          return acc;
        },
        [](Sums a, Sums s) {
          a.primal += s.primal;
          a.area += s.area;
          return a;
        });
  }

  // Gathers the corner values into rhs3 (free rows): the x-update's right-hand side b, or with
  // residual_form (into the substitutions' buffer, in the factor's order) its residual b - K x (less the
  // seams' bending force Kb x, which is part of K; the pull rho mu M x is in both b and K x and cancels);
  // with_force: also returns the RMS force imbalance / load (else 0).
  double gather(const SimMesh& m, bool with_force) {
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

  // The system matrix K = rho sum_t A_t D_t^T D_t + rho mu M + Kb over the free rows, and the couplings
  // to pinned vertices (for the right-hand side b; the residual form sees every corner). Its pattern (per free column: the vertex, its free neighbours, its seam-bending
  // partners) changes only with the triangles, the pins and the seams' bending entries; build_pattern()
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
  // its faces' entries, the mass term, the seams' bending.
  template <class Each>
  void column_contributions(const SimMesh& m, int32_t v, Each&& each) const {
    for (int32_t j = m.vf_offset[v]; j < m.vf_offset[v + 1]; ++j) {
      const int32_t f = m.vf_face[j];
      const auto& t = m.tri[f];
      const int k = corner_of(t, v);
      for (int i = 0; i < 3; ++i) each(row[t[i]], face_value(f, k, i), t[i]);
    }
    each(row[v], rho * mu * rest.vertex_area[v], v);
    for (int32_t j = bend_offset[v]; j < bend_offset[v + 1]; ++j) each(row[bend_vertex[j]], bend_coef[j], bend_vertex[j]);
  }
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
  double correction_shortfall(const double* r, const double* dx) const {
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
  bool use_rounded = false;     // the substitutions read the rounded factor
  bool check_rounded = false;   // the next solve checks that the rounded factor contracts the correction
  double shortfall_limit = 0.1;

  // x += K^-1 r with residual_form (r, the residual of the x-update's system at the current x, in the
  // substitutions' buffer), else x = K^-1 b (b = rhs3).
  void solve() {
    if (free_vertices.empty()) return;  // everything pinned
    if (residual_form) {
      double* w = substitution.rhs_in_factor_order();
      const size_t n3 = 3 * free_vertices.size();
      const bool check = use_rounded && check_rounded;
      if (check) rhs_kept.assign(w, w + n3);
      substitution.solve_in_place(chol.factor(), use_rounded);
      if (check) {
        check_rounded = false;
        // A contraction of 0.1 per iteration or better costs no extra iterations (measured: 3e-5 on the
        // pillows from 2k to 200k vertices); worse, the doubles take over until the next factorization.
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
      const CholmodGuard guard;
      sol3 = chol.solve(rhs3);
    }
    par::parallel_for(0, static_cast<int32_t>(free_vertices.size()), kVertexGrain, [&](const par::Range& r) {
      for (int32_t i = r.begin(); i != r.end(); ++i)
        for (int d = 0; d < 3; ++d) x[3 * static_cast<size_t>(free_vertices[i]) + d] = sol3(i, d);
    });
  }

  // The penalty's scale relative to AdmmParams::rho_scale: rho_soft once the stress lags the stretch
  // (the iteration's residual balancing), back to 1 for good if the softer one diverges.
  double rho_factor = 1.0;
  bool rho_balanced = false;       // this reset's balancing check has fired
  bool rho_soft_failed = false;    // the softer penalty swung since the last cold reset: not again
  bool stress_lagged = false;      // this equilibrium met the balancing rule (on a small mesh too)
  double rho_soft_residual = 0.0;  // the force residual when it was softened
  double rho_soft_stretch = 0.0;   // and the stretch residual (0: taken at the next check)
  // The numeric factorization of K's values (the caller holds a CholmodGuard).
  void factorize() {
    chol.factorize(K);
    if (chol.info() != Eigen::Success)
      throw NumericalError("the ADMM solver could not factor the cloth's Laplacian (degenerate rest triangles?)");
  }
  void scale_multipliers(double scale) {
    par::parallel_for(0, nf, kFaceGrain, [&](const par::Range& r) {
      for (size_t k = 6 * static_cast<size_t>(r.begin()); k != 6 * static_cast<size_t>(r.end()); ++k) u[k] *= scale;
    });
  }
  // Changes rho to new_rho: refactors K (same pattern) and rescales u so that the stress rho u stays.
  void set_rho(const SimMesh& m, double new_rho) {
    scale_multipliers(rho / new_rho);
    rho = new_rho;
    fill_values(m);
    {
      const CholmodGuard guard;
      factorize();
    }
    if (residual_form) substitution.read_values(chol.factor(), use_rounded);
    if (use_rounded) check_rounded = true;
    face_pass(m, false, true);
    force_residual = gather(m, true);
  }
};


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
  // from the old shape rebuilds the stress from nothing (the 60k bear: 370 iterations per step, not 250).
  // The maps are computed beside the factorization (first_shape below), from the old faces' state: x, tri
  // and u stay until then, and the old rest gradients are kept aside while b is rebuilt.
  const bool carries = warm && mesh.face_origin.size() == mesh.tri.size() && s.tri.size() == static_cast<size_t>(s.nf) &&
                       s.u.size() == 6 * static_cast<size_t>(s.nf) && s.x.size() == 3 * static_cast<size_t>(s.nv) &&
                       s.b.size() == 6 * static_cast<size_t>(s.nf);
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
  const Eigen::SparseMatrix<double>& K = s.K;
  // The factorization depends on the rest shape only, and CHOLMOD runs on one thread (its BLAS is
  // serial): a remesh's stress maps (from the old faces' state), the first shape's tables and its face
  // pass, which do not depend on it, run beside it (the 200k star: 0.14-0.39 s, hidden behind 1.1-1.2 s
  // of factorization). The face pass needs to know whether the iteration will solve in residual form:
  // the supernodal factor's, checked once it is read.
  const bool expect_residual_form = supernodal;
  bool residual_form = false;
  auto factor = [&] {
    if (n == 0) {  // everything pinned: nothing to factor or solve
      s.use_rounded = s.check_rounded = false;
      return;
    }
    // CHOLMOD's calls, under its lock (reading the factor afterwards needs none). The sparsity pattern
    // (and so the fill-reducing ordering) changes only with the topology or the pins; a fit step that
    // changes rest lengths needs only the numeric factorization.
    const bool analyzed = [&] {
      const CholmodGuard guard;
      bool fresh = false;
      if (!in_place) {
        std::vector<int> outer(K.outerIndexPtr(), K.outerIndexPtr() + n + 1);
        std::vector<int> inner(K.innerIndexPtr(), K.innerIndexPtr() + K.nonZeros());
        fresh = outer != s.analyzed_outer || inner != s.analyzed_inner;
        if (fresh) {
          // AMD alone: CHOLMOD's default also tries METIS when AMD's fill looks high, which at 200k
          // vertices costs 1.2 s more than it saves.
          s.chol.cholmod().nmethods = 1;
          s.chol.cholmod().method[0].ordering = CHOLMOD_AMD;
          // A small matrix's supernodes are too small for BLAS calls and threads to pay: the simplicial
          // factor and CHOLMOD's own solve (2k vertices: the factorization 2 ms instead of 5, the whole
          // stuffed shape 31 ms instead of 39; no gain at 20k).
          s.chol.cholmod().supernodal = supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
          s.chol.analyzePattern(K);
          s.analyzed_outer = std::move(outer);
          s.analyzed_inner = std::move(inner);
        }
      }
      s.factorize();
      return fresh;
    }();
    // The numeric factorization keeps the supernodal structure; read it once per analysis (the
    // numeric values exist only after the first factorization).
    if (analyzed || !s.substitution.ready()) s.substitution.analyze(s.chol.factor());
    s.use_rounded = s.check_rounded = params_.rounded_factor && s.substitution.ready();
    residual_form = s.substitution.ready();
    if (residual_form) s.place_factor_rows();
    s.shortfall_limit = params_.rounded_shortfall_limit;
    if (residual_form) s.substitution.read_values(s.chol.factor(), s.use_rounded);
  };
  std::vector<double> carried;
  auto first_shape = [&] {
    if (carries) carried = s.stress_maps(origin, b_old);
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
          const double* M = &carried[9 * static_cast<size_t>(f)];
          for (int d = 0; d < 3; ++d) {
            uf[d] = M[3 * d] * f0[0] + M[3 * d + 1] * f0[1] + M[3 * d + 2] * f0[2];
            uf[3 + d] = M[3 * d] * f1[0] + M[3 * d + 1] * f1[1] + M[3 * d + 2] * f1[2];
          }
          if (u_scale != 1.0)
            for (int k = 0; k < 6; ++k) uf[k] *= u_scale;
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
  phase_times_ = {};
  status_.residual = s.force_residual;
  stretch_residual_ = 0.0;
  tolerance_factor_ = 1.0;
  settle_until_ = -1;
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
    const Sums sums = s.face_pass(mesh, true, check);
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
