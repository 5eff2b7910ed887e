// Three-column forward and back substitution over a CHOLMOD supernodal factor (supernodal_solve.hpp).
//
// Reads:  the factor (super, pi, px, s, x, Perm) or its values rounded to float (rounded_, and reversed_,
//         the same values with the supernodes in reverse order, for the back substitution), b (n x 3), or
//         w_ as the caller filled it (rhs_in_factor_order())
// Writes: w_ (the permuted right-hand side, solved in place), per subtree its own slice of buffer_, x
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
// fixed order, and a row split across threads or panels gets its sums in the same order either way. (The result differs from CHOLMOD's own solve in the last bits: other summation order.)
#include "engine/sim/supernodal_solve.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cstdint>
#include <queue>

#include "engine/core/parallel.hpp"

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
  View(const cholmod_factor* L, const T* values)
      : super(static_cast<const int*>(L->super)), pi(static_cast<const int*>(L->pi)),
        px(static_cast<const int*>(L->px)), s(static_cast<const int*>(L->s)), x(values) {}
};

// One supernode's right-hand sides as three contiguous arrays (x, y, z): the inner loops then run over
// contiguous memory (and vectorize) instead of over scattered rows of w.
struct Rows3 {
  std::vector<double> store;
  double* c[3] = {nullptr, nullptr, nullptr};
  explicit Rows3(int n) : store(3 * static_cast<size_t>(std::max(n, 1))) {
    const size_t m = store.size() / 3;
    c[0] = store.data();
    c[1] = c[0] + m;
    c[2] = c[1] + m;
  }
};

// The diagonal block's forward solve: z[d][0, ncols) <- L11^-1 z[d].
template <class T>
inline void diagonal_forward(const T* Lx, int ncols, int nsrow, double* const z[3]) {
  double* __restrict z0 = z[0];
  double* __restrict z1 = z[1];
  double* __restrict z2 = z[2];
  for (int j = 0; j < ncols; ++j) {
    const T* col = Lx + static_cast<size_t>(j) * nsrow;
    const double d = static_cast<double>(col[j]);
    const double a0 = z0[j] /= d, a1 = z1[j] /= d, a2 = z2[j] /= d;
    for (int i = j + 1; i < ncols; ++i) {
      const double l = col[i];
      z0[i] -= l * a0;
      z1[i] -= l * a1;
      z2[i] -= l * a2;
    }
  }
}

// s[d][i - begin] = sum_j L(i, j) z[d][j] over the supernode's columns j, for its rows i in [begin, end)
// below the diagonal block. Columns four at a time, the same grouping for every row whatever the range.
template <class T>
inline void below_products(const T* Lx, int ncols, int nsrow, int begin, int end, const double* const z[3],
                           double* const s[3]) {
  const int len = end - begin;
  double* __restrict s0 = s[0];
  double* __restrict s1 = s[1];
  double* __restrict s2 = s[2];
  std::fill_n(s0, len, 0.0);
  std::fill_n(s1, len, 0.0);
  std::fill_n(s2, len, 0.0);
  int j = 0;
  for (; j + 4 <= ncols; j += 4) {
    const T* __restrict c0 = Lx + static_cast<size_t>(j) * nsrow + begin;
    const T* __restrict c1 = c0 + nsrow;
    const T* __restrict c2 = c1 + nsrow;
    const T* __restrict c3 = c2 + nsrow;
    const double x0 = z[0][j], x1 = z[0][j + 1], x2 = z[0][j + 2], x3 = z[0][j + 3];
    const double y0 = z[1][j], y1 = z[1][j + 1], y2 = z[1][j + 2], y3 = z[1][j + 3];
    const double w0 = z[2][j], w1 = z[2][j + 1], w2 = z[2][j + 2], w3 = z[2][j + 3];
    for (int i = 0; i < len; ++i) {
      const double l0 = c0[i], l1 = c1[i], l2 = c2[i], l3 = c3[i];
      s0[i] += (l0 * x0 + l1 * x1) + (l2 * x2 + l3 * x3);
      s1[i] += (l0 * y0 + l1 * y1) + (l2 * y2 + l3 * y3);
      s2[i] += (l0 * w0 + l1 * w1) + (l2 * w2 + l3 * w3);
    }
  }
  for (; j < ncols; ++j) {
    const T* __restrict c0 = Lx + static_cast<size_t>(j) * nsrow + begin;
    const double x0 = z[0][j], y0 = z[1][j], w0 = z[2][j];
    for (int i = 0; i < len; ++i) {
      const double l0 = c0[i];
      s0[i] += l0 * x0;
      s1[i] += l0 * y0;
      s2[i] += l0 * w0;
    }
  }
}

// a[d][j] = sum over the rows i below the diagonal block of L(i, j) g[d][i], for columns j in
// [jbegin, jend). Four columns at a time, each still summed over its rows in order (the same result
// whatever the range): twelve sums in flight instead of three.
template <class T>
inline void below_dots(const T* Lx, int ncols, int nsrow, int jbegin, int jend, const double* const g[3],
                       double* const a[3]) {
  const double* __restrict g0 = g[0];
  const double* __restrict g1 = g[1];
  const double* __restrict g2 = g[2];
  int j = jbegin;
  for (; j + 4 <= jend; j += 4) {
    const T* __restrict c0 = Lx + static_cast<size_t>(j) * nsrow;
    const T* __restrict c1 = c0 + nsrow;
    const T* __restrict c2 = c1 + nsrow;
    const T* __restrict c3 = c2 + nsrow;
    double x0 = 0, x1 = 0, x2 = 0, x3 = 0, y0 = 0, y1 = 0, y2 = 0, y3 = 0, w0 = 0, w1 = 0, w2 = 0, w3 = 0;
    for (int i = ncols; i < nsrow; ++i) {
      const double l0 = c0[i], l1 = c1[i], l2 = c2[i], l3 = c3[i];
      const double h0 = g0[i], h1 = g1[i], h2 = g2[i];
      x0 += l0 * h0;
      x1 += l1 * h0;
      x2 += l2 * h0;
      x3 += l3 * h0;
      y0 += l0 * h1;
      y1 += l1 * h1;
      y2 += l2 * h1;
      y3 += l3 * h1;
      w0 += l0 * h2;
      w1 += l1 * h2;
      w2 += l2 * h2;
      w3 += l3 * h2;
    }
    const double sums[3][4] = {{x0, x1, x2, x3}, {y0, y1, y2, y3}, {w0, w1, w2, w3}};
    for (int d = 0; d < 3; ++d)
      for (int q = 0; q < 4; ++q) a[d][j + q] = sums[d][q];
  }
  for (; j < jend; ++j) {
    const T* __restrict col = Lx + static_cast<size_t>(j) * nsrow;
    double a0 = 0.0, a1 = 0.0, a2 = 0.0;
    for (int i = ncols; i < nsrow; ++i) {
      const double l = col[i];
      a0 += l * g0[i];
      a1 += l * g1[i];
      a2 += l * g2[i];
    }
    a[0][j] = a0;
    a[1][j] = a1;
    a[2][j] = a2;
  }
}

// Row j of a back solve: its three values, less the sums a over the rows after it, divided by L(j, j).
template <class T>
inline void solve_row(T diagonal, double a0, double a1, double a2, double* row) {
  const double d = static_cast<double>(diagonal);
  row[0] = (row[0] - a0) / d;
  row[1] = (row[1] - a1) / d;
  row[2] = (row[2] - a2) / d;
}

// The diagonal block's back solve: w's rows k1 .. k1 + ncols - 1, last to first, given the sums a over
// the rows below.
template <class T>
inline void diagonal_backward(const T* Lx, int ncols, int nsrow, const double* const a[3], double* wk) {
  for (int j = ncols - 1; j >= 0; --j) {
    const T* col = Lx + static_cast<size_t>(j) * nsrow;
    double a0 = a[0][j], a1 = a[1][j], a2 = a[2][j];
    for (int i = j + 1; i < ncols; ++i) {
      const double l = col[i];
      a0 += l * wk[3 * i];
      a1 += l * wk[3 * i + 1];
      a2 += l * wk[3 * i + 2];
    }
    solve_row(col[j], a0, a1, a2, wk + 3 * j);
  }
}

// The diagonal blocks of the largest supernodes (the top separators, up to 1,500 columns at 200k
// vertices) hold a third of the top's values: solved in panels of kPanel columns, each panel's triangle
// on one thread and its update of the rows below it (forward) or the sums it needs from them (backward)
// on every thread. The forward pass subtracts in the same order as diagonal_forward (ascending columns
// for every row), so it gives the same bits; the backward pass sums each column's rows from the last
// up, whatever the panels, so its result does not depend on the thread count either.
constexpr int kPanel = 128;
// A wide supernode whose diagonal block is solved in panels.
template <class T>
inline bool paneled(const View<T>& L, int k) { return L.super[k + 1] - L.super[k] >= 2 * kPanel; }

template <class T>
void diagonal_forward_panels(const T* Lx, int ncols, int nsrow, double* const z[3]) {
  double* __restrict z0 = z[0];
  double* __restrict z1 = z[1];
  double* __restrict z2 = z[2];
  for (int p0 = 0; p0 < ncols; p0 += kPanel) {
    const int p1 = std::min(p0 + kPanel, ncols);
    for (int j = p0; j < p1; ++j) {
      const T* col = Lx + static_cast<size_t>(j) * nsrow;
      const double d = static_cast<double>(col[j]);
      const double a0 = z0[j] /= d, a1 = z1[j] /= d, a2 = z2[j] /= d;
      for (int i = j + 1; i < p1; ++i) {
        const double l = col[i];
        z0[i] -= l * a0;
        z1[i] -= l * a1;
        z2[i] -= l * a2;
      }
    }
    if (p1 == ncols) break;
    par::parallel_for(p1, ncols, 256, [&](const par::Range& range) {
      for (int j = p0; j < p1; ++j) {
        const T* col = Lx + static_cast<size_t>(j) * nsrow;
        const double a0 = z0[j], a1 = z1[j], a2 = z2[j];
        for (int i = range.begin(); i != range.end(); ++i) {
          const double l = col[i];
          z0[i] -= l * a0;
          z1[i] -= l * a1;
          z2[i] -= l * a2;
        }
      }
    });
  }
}

template <class T>
void diagonal_backward_panels(const T* Lx, int ncols, int nsrow, double* const a[3], double* wk) {
  for (int p1 = ncols; p1 > 0; p1 -= kPanel) {
    const int p0 = std::max(0, p1 - kPanel);
    if (p1 < ncols)
      par::parallel_for(p0, p1, 16, [&](const par::Range& range) {
        for (int j = range.begin(); j != range.end(); ++j) {
          const T* col = Lx + static_cast<size_t>(j) * nsrow;
          double a0 = a[0][j], a1 = a[1][j], a2 = a[2][j];
          for (int i = ncols - 1; i >= p1; --i) {
            const double l = col[i];
            a0 += l * wk[3 * i];
            a1 += l * wk[3 * i + 1];
            a2 += l * wk[3 * i + 2];
          }
          a[0][j] = a0;
          a[1][j] = a1;
          a[2][j] = a2;
        }
      });
    for (int j = p1 - 1; j >= p0; --j) {
      const T* col = Lx + static_cast<size_t>(j) * nsrow;
      double a0 = a[0][j], a1 = a[1][j], a2 = a[2][j];
      for (int i = p1 - 1; i > j; --i) {
        const double l = col[i];
        a0 += l * wk[3 * i];
        a1 += l * wk[3 * i + 1];
        a2 += l * wk[3 * i + 2];
      }
      solve_row(col[j], a0, a1, a2, wk + 3 * j);
    }
  }
}

// Supernode k of the factor: its first column, its columns and rows, its values and row indices.
template <class T>
struct Supernode {
  int k1, ncols, nsrow;
  const T* Lx;
  const int* rows;
  Supernode(const View<T>& L, int k)
      : k1(L.super[k]), ncols(L.super[k + 1] - L.super[k]), nsrow(L.pi[k + 1] - L.pi[k]), Lx(L.x + L.px[k]),
        rows(L.s + L.pi[k]) {}
};

// The diagonal block's forward step: w's rows k1 .. k1 + ncols - 1 solved, their values also left in the
// first ncols entries of r.
template <class T>
inline void forward_diagonal(const Supernode<T>& sn, double* w, Rows3& r) {
  double* wk = w + 3 * static_cast<size_t>(sn.k1);
  for (int j = 0; j < sn.ncols; ++j)
    for (int d = 0; d < 3; ++d) r.c[d][j] = wk[3 * j + d];
  diagonal_forward(sn.Lx, sn.ncols, sn.nsrow, r.c);
  for (int j = 0; j < sn.ncols; ++j)
    for (int d = 0; d < 3; ++d) wk[3 * j + d] = r.c[d][j];
}

// The backward step's input: the rows below the diagonal block, from w into r's entries ncols .. nsrow - 1.
template <class T>
inline void gather_below(const Supernode<T>& sn, const double* w, Rows3& r) {
  for (int i = sn.ncols; i < sn.nsrow; ++i)
    for (int d = 0; d < 3; ++d) r.c[d][i] = w[3 * static_cast<size_t>(sn.rows[i]) + d];
}

// Forward elimination of supernode k: w's own columns solved, the sums for the rows below subtracted from
// w (rows at or after col_end added to top[top_index[row]] instead, to subtract later).
template <class T>
inline void forward(const View<T>& L, int k, double* w, int32_t col_end, const int32_t* top_index, double* top,
                    Rows3& r) {
  const Supernode<T> sn(L, k);
  forward_diagonal(sn, w, r);
  double* const s[3] = {r.c[0] + sn.ncols, r.c[1] + sn.ncols, r.c[2] + sn.ncols};
  below_products(sn.Lx, sn.ncols, sn.nsrow, sn.ncols, sn.nsrow, r.c, s);
  // The first row at or after col_end (rows are ascending).
  const int split =
      static_cast<int>(std::lower_bound(sn.rows + sn.ncols, sn.rows + sn.nsrow, col_end) - sn.rows);
  for (int i = sn.ncols; i < split; ++i)
    for (int d = 0; d < 3; ++d) w[3 * static_cast<size_t>(sn.rows[i]) + d] -= r.c[d][i];
  for (int i = split; i < sn.nsrow; ++i)
    for (int d = 0; d < 3; ++d) top[3 * static_cast<size_t>(top_index[sn.rows[i]]) + d] += r.c[d][i];
}

// Back substitution of supernode k: its columns of w from the rows below, already final.
template <class T>
inline void backward(const View<T>& L, int k, double* w, Rows3& r) {
  const Supernode<T> sn(L, k);
  gather_below(sn, w, r);
  below_dots(sn.Lx, sn.ncols, sn.nsrow, 0, sn.ncols, r.c, r.c);
  diagonal_backward(sn.Lx, sn.ncols, sn.nsrow, r.c, w + 3 * static_cast<size_t>(sn.k1));
}

// forward() of a large supernode whose rows all lie in w, with the rows below its diagonal block in
// parallel blocks (each row's sum the same as forward() gives).
template <class T>
void forward_wide(const View<T>& L, int k, double* w, Rows3& r) {
  const Supernode<T> sn(L, k);
  double* wk = w + 3 * static_cast<size_t>(sn.k1);
  for (int j = 0; j < sn.ncols; ++j)
    for (int d = 0; d < 3; ++d) r.c[d][j] = wk[3 * j + d];
  if (paneled(L, k)) diagonal_forward_panels(sn.Lx, sn.ncols, sn.nsrow, r.c);
  else diagonal_forward(sn.Lx, sn.ncols, sn.nsrow, r.c);
  for (int j = 0; j < sn.ncols; ++j)
    for (int d = 0; d < 3; ++d) wk[3 * j + d] = r.c[d][j];
  par::parallel_for(sn.ncols, sn.nsrow, 512, [&](const par::Range& range) {
    Rows3 sums(static_cast<int>(range.size()));
    below_products(sn.Lx, sn.ncols, sn.nsrow, range.begin(), range.end(), r.c, sums.c);
    for (int i = range.begin(); i != range.end(); ++i)
      for (int d = 0; d < 3; ++d) w[3 * static_cast<size_t>(sn.rows[i]) + d] -= sums.c[d][i - range.begin()];
  });
}

// backward() of a large supernode: the sums over the rows below its diagonal block, per column, in
// parallel.
template <class T>
void backward_wide(const View<T>& L, int k, double* w, Rows3& r) {
  const Supernode<T> sn(L, k);
  gather_below(sn, w, r);
  par::parallel_for(0, sn.ncols, 16, [&](const par::Range& range) {
    below_dots(sn.Lx, sn.ncols, sn.nsrow, range.begin(), range.end(), r.c, r.c);
  });
  if (paneled(L, k)) diagonal_backward_panels(sn.Lx, sn.ncols, sn.nsrow, r.c, w + 3 * static_cast<size_t>(sn.k1));
  else diagonal_backward(sn.Lx, sn.ncols, sn.nsrow, r.c, w + 3 * static_cast<size_t>(sn.k1));
}

// A top supernode worth splitting across threads.
inline bool wide(const int* super, const int* pi, int k) {
  return static_cast<int64_t>(super[k + 1] - super[k]) * (pi[k + 1] - pi[k]) >= 32768;
}
template <class T>
inline bool wide(const View<T>& L, int k) { return wide(L.super, L.pi, k); }

}  // namespace

bool SupernodalSolve::analyze(const cholmod_factor* L) {
  ready_ = false;
  if (!L || !L->is_super || !L->is_ll || L->itype != CHOLMOD_INT || L->xtype != CHOLMOD_REAL ||
      L->dtype != CHOLMOD_DOUBLE || !L->super || !L->pi || !L->px || !L->s || !L->Perm)
    return false;
  const View<double> v(L, static_cast<const double*>(L->x));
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
  for (int k = 0; k < ns; ++k) {
    const int ncols = v.super[k + 1] - v.super[k], nsrow = v.pi[k + 1] - v.pi[k];
    max_rows_ = std::max(max_rows_, nsrow);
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
      wide_top_ += wide(v, k);
      paneled_top_ += wide(v, k) && paneled(v, k);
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
    const View<double> v(L, static_cast<const double*>(L->x));
    substitute(v, v);
    return;
  }
  View<float> back(L, reversed_.data());
  back.px = reversed_px_.data();
  substitute(View<float>(L, rounded_.data()), back);
}

void SupernodalSolve::round_values(const cholmod_factor* L) {
  const double* lx = static_cast<const double*>(L->x);
  rounded_.resize(L->xsize);
  par::parallel_for(0, static_cast<int32_t>((L->xsize + 65535) / 65536), 1, [&](const par::Range& r) {
    for (int32_t c = r.begin(); c != r.end(); ++c)
      for (size_t i = 65536 * static_cast<size_t>(c); i < std::min<size_t>(L->xsize, 65536 * (c + size_t{1})); ++i)
        rounded_[i] = static_cast<float>(lx[i]);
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
  double* w = w_.data();
  const int32_t tasks = static_cast<int32_t>(task_first_.size());
  const size_t slice = 3 * static_cast<size_t>(top_columns_);
  par::parallel_for(0, tasks, 1, [&](const par::Range& r) {
    Rows3 scratch(max_rows_);
    for (int32_t t = r.begin(); t != r.end(); ++t) {
      double* top = buffer_.data() + t * slice;
      std::fill_n(top, slice, 0.0);
      for (int32_t k = task_first_[t]; k <= task_last_[t]; ++k)
        forward(v, k, w, task_col_end_[t], top_index_.data(), top, scratch);
    }
  });
  for (int32_t t = 0; t < tasks; ++t) {
    const double* top = buffer_.data() + t * slice;
    for (int32_t k : top_)
      for (int c = v.super[k]; c < v.super[k + 1]; ++c) {
        const size_t i = 3 * static_cast<size_t>(top_index_[c]);
        for (int d = 0; d < 3; ++d) w[3 * static_cast<size_t>(c) + d] -= top[i + d];
      }
  }
  // The top supernodes see only top rows below them (ancestors of a top supernode are top).
  Rows3 scratch(max_rows_);
  for (int32_t k : top_) {
    if (wide(v, k)) forward_wide(v, k, w, scratch);
    else forward(v, k, w, n_, top_index_.data(), nullptr, scratch);
  }
  for (auto it = top_.rbegin(); it != top_.rend(); ++it) {
    if (wide(v, *it)) backward_wide(vb, *it, w, scratch);
    else backward(vb, *it, w, scratch);
  }
  par::parallel_for(0, tasks, 1, [&](const par::Range& r) {
    Rows3 task_scratch(max_rows_);
    for (int32_t t = r.begin(); t != r.end(); ++t)
      for (int32_t k = task_last_[t]; k >= task_first_[t]; --k) backward(vb, k, w, task_scratch);
  });
}

}  // namespace plushie
