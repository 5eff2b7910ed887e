// Three-column forward and back substitution over a CHOLMOD supernodal factor (supernodal_solve.hpp).
//
// Reads:  the factor (super, pi, px, s, x, Perm) or its values rounded to float (rounded_, the narrow
//         supernodes' blocks inverted, and reversed_, the same values with the supernodes in reverse
//         order, for the back substitution), the inverse diagonal (inverse_diagonal_, from the doubles),
//         b (n x 3), or w_ as the caller filled it (rhs_in_factor_order())
// Writes: w_ (the permuted right-hand side, solved in place), per subtree its own slice of buffer_, x
//
// The kernels (supernodal_kernels.inl) are compiled for the baseline instruction set and for AVX2, chosen
// at run time; without FMA and with every vector operation lane by lane, the two give the same bits.
//
// The supernodes are numbered in postorder, so a subtree of the elimination tree is a contiguous range
// and every ancestor of it comes later. analyze() splits the tree into subtrees, each at most 1/16 of the
// factor, and the "top" supernodes above them. Forward: each subtree, as one task, eliminates its
// supernodes in order; its updates of its own columns go to w_, its updates of top columns (rows of
// ancestors outside it) to its own slice of buffer_. The slices are then subtracted from w_ in subtree
// order, and the top supernodes are eliminated one after another, a large one's rows split across
// threads and its diagonal block solved in panels (each panel's triangle on one thread, its update of the
// block's other rows on all). Backward: the top supernodes first, then each subtree reads only its own
// columns and the top's, and writes only its own.
//
// Why the result does not depend on the thread count: the split depends only on the factor's structure,
// each task does the same arithmetic in the same order wherever it runs, the slices are combined in a
// fixed order, and a row split across threads or panels gets its sums in the same order either way (the
// result differs from CHOLMOD's own solve in the last bits: another summation order).
#include "engine/sim/supernodal_solve.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <queue>

#include "engine/core/parallel.hpp"

// The AVX2 kernels: the same code under GCC's target pragma, or clang's attribute pragma, which gives
// every function of the kernels the same target (not the headers' functions they call, which stay
// baseline; the kernels call nothing of theirs that computes).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PLUSHIE_AVX2_SUBSTITUTION 1
#endif

namespace plushie {

namespace {

// The factor's structure with its values as T: CHOLMOD's doubles, or their rounded float copy.
template <class T>
struct View {
  const int* super;
  const int* pi;
  const int* px;
  const int* s;
  const T* x;
  const double* inv;  // per column: 1 / L(c, c)
  bool inverted;      // the blocks that inverted_block() selects hold [L11^-1; L21 L11^-1]
  View(const cholmod_factor* L, const T* values, const double* inverse_diagonal, bool inverted_blocks = false)
      : super(static_cast<const int*>(L->super)), pi(static_cast<const int*>(L->pi)),
        px(static_cast<const int*>(L->px)), s(static_cast<const int*>(L->s)), x(values), inv(inverse_diagonal),
        inverted(inverted_blocks) {}
};

// The supernodes whose rounded copy is stored inverted, F = [L11^-1; L21 L11^-1] in place of [L11; L21]:
// the forward step is then b -> F b and the backward one g -> F^T g, products with no chain of dependent
// steps. The narrow ones: they hold most of the subtrees' values, and their diagonal blocks' solves took
// 40% of the forward pass (the 200k pillow, one thread). Never one split across threads (wide()).
constexpr int kInvertedColumns = 32;
constexpr int64_t kWideValues = 32768;  // wide(): a top supernode with this many values or more
inline bool inverted_block(int ncols, int nsrow) {
  return ncols <= kInvertedColumns && static_cast<int64_t>(ncols) * nsrow < kWideValues;
}

// Four doubles in one value: GCC's vector extension, two SSE2 registers on the baseline instruction set
// and one AVX register where the caller's target has it; every operation acts lane by lane, as on doubles.
// Its loads and sums are the kernels' own (supernodal_kernels.inl), always inlined, so that no V4 crosses
// a call: GCC's warning about the ABI of AVX values passed without AVX (-Wpsabi, at every baseline call)
// is off for this file.
#pragma GCC diagnostic ignored "-Wpsabi"
using V4 = double __attribute__((vector_size(32)));

// One supernode's right-hand sides as three contiguous arrays (x, y, z): the inner loops then run over
// contiguous memory (and vectorize) instead of over scattered rows of w. Not cleared: every kernel
// writes the entries it reads (a substitution makes one per subtree task and pass, 75 KB each at 200k).
struct Rows3 {
  std::unique_ptr<double[]> store;
  double* c[3] = {nullptr, nullptr, nullptr};
  explicit Rows3(int n) {
    const size_t m = static_cast<size_t>(std::max(n, 1));
    store.reset(new double[3 * m]);
    c[0] = store.get();
    c[1] = c[0] + m;
    c[2] = c[1] + m;
  }
};

// What substitute() needs of analyze()'s split (SupernodalSolve's members).
struct Plan {
  int32_t tasks;
  const int32_t* task_first;
  const int32_t* task_last;
  const int32_t* task_col_end;
  const std::vector<int32_t>& top;
  const int32_t* top_index;
  int32_t top_columns;
  int32_t max_rows;
  int32_t n;
};

}  // namespace

namespace {
namespace base {
#include "engine/sim/supernodal_kernels.inl"
}  // namespace base
}  // namespace

#if defined(PLUSHIE_AVX2_SUBSTITUTION)
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
namespace {
namespace avx2 {
#include "engine/sim/supernodal_kernels.inl"
}  // namespace avx2
}  // namespace
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif

namespace {
#if defined(PLUSHIE_AVX2_SUBSTITUTION)
bool has_avx2() {
  __builtin_cpu_init();  // tests ask while static objects are constructed, maybe before libgcc's own init
  return __builtin_cpu_supports("avx2");
}
#else
bool has_avx2() { return false; }
#endif
}  // namespace

SupernodalSolve::SupernodalSolve() : wide_lanes_(has_avx2()) {}

bool SupernodalSolve::wide_lanes_available() { return has_avx2(); }

void SupernodalSolve::set_wide_lanes(bool on) { wide_lanes_ = on && has_avx2(); }

bool SupernodalSolve::analyze(const cholmod_factor* L) {
  ready_ = false;
  if (!L || !L->is_super || !L->is_ll || L->itype != CHOLMOD_INT || L->xtype != CHOLMOD_REAL ||
      L->dtype != CHOLMOD_DOUBLE || !L->super || !L->pi || !L->px || !L->s || !L->Perm)
    return false;
  const View<double> v(L, static_cast<const double*>(L->x), nullptr);
  n_ = static_cast<int32_t>(L->n);
  const int ns = static_cast<int>(L->nsuper);
  max_rows_ = 0;
  std::vector<int32_t> col_super(n_);
  for (int k = 0; k < ns; ++k)
    for (int c = v.super[k]; c < v.super[k + 1]; ++c) col_super[c] = k;
  // The supernodal tree: the parent of k holds k's first row below its own columns.
  std::vector<int32_t> parent(ns, -1), size(ns, 1);
  std::vector<double> work(ns, 0.0);
  double total = 0.0;
  inverted_blocks_ = 0;
  for (int k = 0; k < ns; ++k) {
    const int ncols = v.super[k + 1] - v.super[k], nsrow = v.pi[k + 1] - v.pi[k];
    max_rows_ = std::max(max_rows_, nsrow);
    inverted_blocks_ += inverted_block(ncols, nsrow);
    work[k] += static_cast<double>(ncols) * nsrow;
    total += static_cast<double>(ncols) * nsrow;
    if (nsrow > ncols) {
      parent[k] = col_super[v.s[v.pi[k] + ncols]];
      if (parent[k] <= k) return false;  // not postordered
    }
  }
  for (int k = 0; k < ns; ++k)
    if (parent[k] >= 0) {
      size[parent[k]] += size[k];
      work[parent[k]] += work[k];
    }
  // Postorder: every subtree is the contiguous range [k - size + 1, k].
  std::vector<int32_t> next_start(ns);
  for (int k = 0; k < ns; ++k) next_start[k] = k - size[k] + 1;
  {
    std::vector<int32_t> expect(ns);
    for (int k = 0; k < ns; ++k) expect[k] = next_start[k];
    for (int k = 0; k < ns; ++k) {
      if (parent[k] < 0) continue;
      if (next_start[k] != expect[parent[k]]) return false;
      expect[parent[k]] = k + 1;
    }
    for (int k = 0; k < ns; ++k)
      if (expect[k] != k) return false;
  }
  std::vector<std::vector<int32_t>> children(ns);
  std::vector<int32_t> roots;
  for (int k = 0; k < ns; ++k) (parent[k] < 0 ? roots : children[parent[k]]).push_back(k);

  // Split the largest subtree at its root until none is above 1/32 of the factor.
  auto heavier = [&](int32_t a, int32_t b) { return work[a] < work[b] || (work[a] == work[b] && a > b); };
  std::priority_queue<int32_t, std::vector<int32_t>, decltype(heavier)> heap(heavier);
  for (int32_t r : roots) heap.push(r);
  std::vector<uint8_t> is_top(ns, 0);
  while (!heap.empty() && work[heap.top()] > total / 16.0) {
    const int32_t k = heap.top();
    heap.pop();
    is_top[k] = 1;
    for (int32_t c : children[k]) heap.push(c);
  }
  std::vector<int32_t> task_roots;
  while (!heap.empty()) {
    task_roots.push_back(heap.top());
    heap.pop();
  }
  std::sort(task_roots.begin(), task_roots.end());
  task_first_.clear();
  task_last_.clear();
  task_col_end_.clear();
  for (int32_t r : task_roots) {
    task_first_.push_back(r - size[r] + 1);
    task_last_.push_back(r);
    task_col_end_.push_back(v.super[r + 1]);
  }
  top_.clear();
  top_index_.assign(n_, -1);
  top_columns_ = 0;
  wide_top_ = 0;
  paneled_top_ = 0;
  double top_work = 0.0;
  for (int k = 0; k < ns; ++k)
    if (is_top[k]) {
      top_.push_back(k);
      wide_top_ += base::wide(v, k);
      paneled_top_ += base::wide(v, k) && base::paneled(v, k);
      top_work += static_cast<double>(v.super[k + 1] - v.super[k]) * (v.pi[k + 1] - v.pi[k]);
      for (int c = v.super[k]; c < v.super[k + 1]; ++c) top_index_[c] = top_columns_++;
    }
  top_fraction_ = total > 0 ? top_work / total : 0.0;
  w_.assign(3 * static_cast<size_t>(n_), 0.0);
  buffer_.assign(task_first_.size() * 3 * static_cast<size_t>(top_columns_), 0.0);
  ready_ = true;
  return true;
}

void SupernodalSolve::solve(const cholmod_factor* L, const double* b, double* x) {
  invert_diagonal(L);
  permute_in(L, b);
  solve_in_place(L, false);
  permute_out(L, x);
}

void SupernodalSolve::solve_rounded(const cholmod_factor* L, const double* b, double* x) {
  permute_in(L, b);
  solve_in_place(L, true);
  permute_out(L, x);
}

void SupernodalSolve::permute_in(const cholmod_factor* L, const double* b) {
  const int* perm = static_cast<const int*>(L->Perm);
  const size_t n = static_cast<size_t>(n_);
  double* w = w_.data();
  par::parallel_for(0, n_, 16384, [&](const par::Range& r) {
    for (int32_t k = r.begin(); k != r.end(); ++k)
      for (int d = 0; d < 3; ++d) w[3 * static_cast<size_t>(k) + d] = b[perm[k] + d * n];
  });
}

void SupernodalSolve::permute_out(const cholmod_factor* L, double* x) const {
  const int* perm = static_cast<const int*>(L->Perm);
  const size_t n = static_cast<size_t>(n_);
  const double* w = w_.data();
  par::parallel_for(0, n_, 16384, [&](const par::Range& r) {
    for (int32_t k = r.begin(); k != r.end(); ++k)
      for (int d = 0; d < 3; ++d) x[perm[k] + d * n] = w[3 * static_cast<size_t>(k) + d];
  });
}

void SupernodalSolve::solve_in_place(const cholmod_factor* L, bool rounded) {
  if (!rounded) {
    const View<double> v(L, static_cast<const double*>(L->x), inverse_diagonal_.data());
    substitute(v, v);
    return;
  }
  View<float> back(L, reversed_.data(), inverse_diagonal_.data(), true);
  back.px = reversed_px_.data();
  substitute(View<float>(L, rounded_.data(), inverse_diagonal_.data(), true), back);
}

void SupernodalSolve::invert_diagonal(const cholmod_factor* L) {
  const View<double> v(L, static_cast<const double*>(L->x), nullptr);
  inverse_diagonal_.resize(n_);
  par::parallel_for(0, static_cast<int32_t>(L->nsuper), 256, [&](const par::Range& r) {
    for (int32_t k = r.begin(); k != r.end(); ++k) {
      const int nsrow = v.pi[k + 1] - v.pi[k];
      const double* Lx = v.x + v.px[k];
      for (int j = 0; j < v.super[k + 1] - v.super[k]; ++j)
        inverse_diagonal_[v.super[k] + j] = 1.0 / Lx[static_cast<size_t>(j) * nsrow + j];
    }
  });
}

void SupernodalSolve::read_values(const cholmod_factor* L, bool rounded) {
  invert_diagonal(L);
  if (rounded) round_values(L);
}

void SupernodalSolve::round_values(const cholmod_factor* L) {
  const View<double> v(L, static_cast<const double*>(L->x), nullptr);
  rounded_.resize(L->xsize);
  par::parallel_for(0, static_cast<int32_t>(L->nsuper), 64, [&](const par::Range& r) {
    std::vector<double> g;
    for (int32_t k = r.begin(); k != r.end(); ++k) {
      const int ncols = v.super[k + 1] - v.super[k], nsrow = v.pi[k + 1] - v.pi[k];
      const double* B = v.x + v.px[k];
      float* out = rounded_.data() + v.px[k];
      if (!inverted_block(ncols, nsrow)) {
        for (size_t i = 0; i < static_cast<size_t>(ncols) * nsrow; ++i) out[i] = static_cast<float>(B[i]);
        continue;
      }
      // G = L11^-1 (lower triangular, column-major), then F = [G; L21 G], its upper triangle zero. Its
      // diagonal is the inverse diagonal; below it a division rounds once where a product with the
      // reciprocal would round twice.
      g.assign(static_cast<size_t>(ncols) * ncols, 0.0);
      const double* inverse = inverse_diagonal_.data() + v.super[k];
      for (int c = 0; c < ncols; ++c) {
        double* gc = g.data() + static_cast<size_t>(c) * ncols;
        gc[c] = inverse[c];
        for (int i = c + 1; i < ncols; ++i) {
          double sum = 0.0;
          for (int l = c; l < i; ++l) sum += B[static_cast<size_t>(l) * nsrow + i] * gc[l];
          gc[i] = -sum / B[static_cast<size_t>(i) * nsrow + i];
        }
      }
      for (int j = 0; j < ncols; ++j) {
        const double* gj = g.data() + static_cast<size_t>(j) * ncols;
        float* fj = out + static_cast<size_t>(j) * nsrow;
        for (int i = 0; i < ncols; ++i) fj[i] = static_cast<float>(gj[i]);
        for (int i = ncols; i < nsrow; ++i) {
          double sum = 0.0;
          for (int l = j; l < ncols; ++l) sum += B[static_cast<size_t>(l) * nsrow + i] * gj[l];
          fj[i] = static_cast<float>(sum);
        }
      }
    }
  });
  // The back substitution's copy: the supernodes last to first, so that it reads ascending addresses,
  // the direction the hardware prefetcher follows (the 200k pillow's subtrees: 6.3-6.4 ms instead of
  // 9.5-10.4 per back substitution; prefetching the next supernode in software gave 5%).
  const int ns = static_cast<int>(L->nsuper);
  const int* px = static_cast<const int*>(L->px);
  reversed_px_.resize(ns + 1);
  for (int k = 0; k <= ns; ++k) reversed_px_[k] = k < ns ? px[ns] - px[k + 1] : px[ns];
  reversed_.resize(static_cast<size_t>(px[ns]));
  par::parallel_for(0, ns, 256, [&](const par::Range& r) {
    for (int32_t k = r.begin(); k != r.end(); ++k)
      std::copy(rounded_.data() + px[k], rounded_.data() + px[k + 1], reversed_.data() + reversed_px_[k]);
  });
}

template <class V>
void SupernodalSolve::substitute(const V& v, const V& vb) {
  const Plan plan{static_cast<int32_t>(task_first_.size()), task_first_.data(), task_last_.data(), task_col_end_.data(),
                  top_, top_index_.data(), top_columns_, max_rows_, n_};
#if defined(PLUSHIE_AVX2_SUBSTITUTION)
  if (wide_lanes_) {
    avx2::substitute(plan, v, vb, w_.data(), buffer_.data());
    return;
  }
#endif
  base::substitute(plan, v, vb, w_.data(), buffer_.data());
}

}  // namespace plushie
