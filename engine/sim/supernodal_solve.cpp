// Three-column forward and back substitution over a CHOLMOD supernodal factor (supernodal_solve.hpp).
//
// Reads:  the factor (super, pi, px, s, x, Perm), b (n x 3)
// Writes: w_ (the permuted right-hand side, solved in place), per subtree its own slice of buffer_, x
//
// The supernodes are numbered in postorder, so a subtree of the elimination tree is a contiguous range
// and every ancestor of it comes later. analyze() splits the tree into subtrees, each at most 1/16 of the
// factor, and the "top" supernodes above them. Forward: each subtree, as one task, eliminates its
// supernodes in order; its updates of its own columns go to w_, its updates of top columns (rows of
// ancestors outside it) to its own slice of buffer_. The slices are then subtracted from w_ in subtree
// order, and the top supernodes are eliminated on one thread. Backward: the top supernodes first, then
// each subtree reads only its own columns and the top's, and writes only its own.
//
// Why the result does not depend on the thread count: the split depends only on the factor's structure,
// each task does the same arithmetic in the same order wherever it runs, and the slices are combined in
// a fixed order. (The result differs from CHOLMOD's own solve in the last bits: other summation order.)
#include "engine/sim/supernodal_solve.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cstdint>
#include <queue>

#include "engine/core/parallel.hpp"

namespace plushie {

namespace {

struct View {
  const int* super;
  const int* pi;
  const int* px;
  const int* s;
  const double* x;
  explicit View(const cholmod_factor* L)
      : super(static_cast<const int*>(L->super)), pi(static_cast<const int*>(L->pi)),
        px(static_cast<const int*>(L->px)), s(static_cast<const int*>(L->s)), x(static_cast<const double*>(L->x)) {}
};

// Forward elimination of supernode k: w's own columns solved, updates of rows below subtracted (rows at or
// after col_end into top[top_index[row]] instead, as sums to subtract later).
inline void forward(const View& L, int k, double* w, int32_t col_end, const int32_t* top_index, double* top) {
  const int k1 = L.super[k], ncols = L.super[k + 1] - k1;
  const int psi = L.pi[k], nsrow = L.pi[k + 1] - psi;
  const double* Lx = L.x + L.px[k];
  const int* rows = L.s + psi;
  // The first row at or after col_end (rows are ascending).
  const int split = static_cast<int>(std::lower_bound(rows + ncols, rows + nsrow, col_end) - rows);
  for (int j = 0; j < ncols; ++j) {
    const double* col = Lx + static_cast<size_t>(j) * nsrow;
    double* zj = w + 3 * static_cast<size_t>(k1 + j);
    const double d = col[j];
    zj[0] /= d;
    zj[1] /= d;
    zj[2] /= d;
    const double z0 = zj[0], z1 = zj[1], z2 = zj[2];
    for (int i = j + 1; i < split; ++i) {
      double* t = w + 3 * static_cast<size_t>(rows[i]);
      t[0] -= col[i] * z0;
      t[1] -= col[i] * z1;
      t[2] -= col[i] * z2;
    }
    for (int i = split; i < nsrow; ++i) {
      double* t = top + 3 * static_cast<size_t>(top_index[rows[i]]);
      t[0] += col[i] * z0;
      t[1] += col[i] * z1;
      t[2] += col[i] * z2;
    }
  }
}

// Supernode k's columns of w, last to first, each from its rows below it up to row `end` (exclusive) and
// a sum over the rows from `end` on given per column in `below` (nullptr: there are none).
inline void back_columns(const View& L, int k, int end, const double* below, double* w) {
  const int k1 = L.super[k], ncols = L.super[k + 1] - k1;
  const int psi = L.pi[k], nsrow = L.pi[k + 1] - psi;
  const double* Lx = L.x + L.px[k];
  const int* rows = L.s + psi;
  for (int j = ncols - 1; j >= 0; --j) {
    const double* col = Lx + static_cast<size_t>(j) * nsrow;
    double a0 = below ? below[3 * j] : 0.0, a1 = below ? below[3 * j + 1] : 0.0, a2 = below ? below[3 * j + 2] : 0.0;
    for (int i = j + 1; i < end; ++i) {
      const double* t = w + 3 * static_cast<size_t>(rows[i]);
      a0 += col[i] * t[0];
      a1 += col[i] * t[1];
      a2 += col[i] * t[2];
    }
    double* zj = w + 3 * static_cast<size_t>(k1 + j);
    const double d = col[j];
    zj[0] = (zj[0] - a0) / d;
    zj[1] = (zj[1] - a1) / d;
    zj[2] = (zj[2] - a2) / d;
  }
}

// Back substitution of supernode k: its columns of w from the rows below, already final.
inline void backward(const View& L, int k, double* w) { back_columns(L, k, L.pi[k + 1] - L.pi[k], nullptr, w); }

// forward() of a large supernode whose rows all lie in w, with the rows below its diagonal block in
// parallel blocks (each row's updates in the same column order as forward()).
void forward_wide(const View& L, int k, double* w) {
  const int k1 = L.super[k], ncols = L.super[k + 1] - k1;
  const int psi = L.pi[k], nsrow = L.pi[k + 1] - psi;
  const double* Lx = L.x + L.px[k];
  const int* rows = L.s + psi;
  for (int j = 0; j < ncols; ++j) {
    const double* col = Lx + static_cast<size_t>(j) * nsrow;
    double* zj = w + 3 * static_cast<size_t>(k1 + j);
    const double d = col[j];
    zj[0] /= d;
    zj[1] /= d;
    zj[2] /= d;
    for (int i = j + 1; i < ncols; ++i) {
      double* t = w + 3 * static_cast<size_t>(rows[i]);
      t[0] -= col[i] * zj[0];
      t[1] -= col[i] * zj[1];
      t[2] -= col[i] * zj[2];
    }
  }
  par::parallel_for(ncols, nsrow, 512, [&](const par::Range& r) {
    for (int j = 0; j < ncols; ++j) {
      const double* col = Lx + static_cast<size_t>(j) * nsrow;
      const double* zj = w + 3 * static_cast<size_t>(k1 + j);
      const double z0 = zj[0], z1 = zj[1], z2 = zj[2];
      for (int i = r.begin(); i != r.end(); ++i) {
        double* t = w + 3 * static_cast<size_t>(rows[i]);
        t[0] -= col[i] * z0;
        t[1] -= col[i] * z1;
        t[2] -= col[i] * z2;
      }
    }
  });
}

// backward() of a large supernode: the rows below its diagonal block summed per column in parallel, then
// the diagonal block.
void backward_wide(const View& L, int k, double* w, std::vector<double>& below) {
  const int k1 = L.super[k], ncols = L.super[k + 1] - k1;
  const int psi = L.pi[k], nsrow = L.pi[k + 1] - psi;
  const double* Lx = L.x + L.px[k];
  const int* rows = L.s + psi;
  below.assign(3 * static_cast<size_t>(ncols), 0.0);
  par::parallel_for(0, ncols, 16, [&](const par::Range& r) {
    for (int j = r.begin(); j != r.end(); ++j) {
      const double* col = Lx + static_cast<size_t>(j) * nsrow;
      double a0 = 0, a1 = 0, a2 = 0;
      for (int i = ncols; i < nsrow; ++i) {
        const double* t = w + 3 * static_cast<size_t>(rows[i]);
        a0 += col[i] * t[0];
        a1 += col[i] * t[1];
        a2 += col[i] * t[2];
      }
      below[3 * j] = a0;
      below[3 * j + 1] = a1;
      below[3 * j + 2] = a2;
    }
  });
  back_columns(L, k, ncols, below.data(), w);
}

// A top supernode worth splitting across threads.
inline bool wide(const int* super, const int* pi, int k) {
  return static_cast<int64_t>(super[k + 1] - super[k]) * (pi[k + 1] - pi[k]) >= 32768;
}
inline bool wide(const View& L, int k) { return wide(L.super, L.pi, k); }

}  // namespace

bool SupernodalSolve::analyze(const cholmod_factor* L) {
  ready_ = false;
  if (!L || !L->is_super || !L->is_ll || L->itype != CHOLMOD_INT || L->xtype != CHOLMOD_REAL ||
      L->dtype != CHOLMOD_DOUBLE || !L->super || !L->pi || !L->px || !L->s || !L->Perm)
    return false;
  const View v(L);
  n_ = static_cast<int32_t>(L->n);
  const int ns = static_cast<int>(L->nsuper);
  std::vector<int32_t> col_super(n_);
  for (int k = 0; k < ns; ++k)
    for (int c = v.super[k]; c < v.super[k + 1]; ++c) col_super[c] = k;
  // The supernodal tree: the parent of k holds k's first row below its own columns.
  std::vector<int32_t> parent(ns, -1), size(ns, 1);
  std::vector<double> work(ns, 0.0);
  double total = 0.0;
  for (int k = 0; k < ns; ++k) {
    const int ncols = v.super[k + 1] - v.super[k], nsrow = v.pi[k + 1] - v.pi[k];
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
  double top_work = 0.0;
  for (int k = 0; k < ns; ++k)
    if (is_top[k]) {
      top_.push_back(k);
      wide_top_ += wide(v, k);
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
  const View v(L);
  const int* perm = static_cast<const int*>(L->Perm);
  const size_t n = static_cast<size_t>(n_);
  double* w = w_.data();
  par::parallel_for(0, n_, 16384, [&](const par::Range& r) {
    for (int32_t k = r.begin(); k != r.end(); ++k)
      for (int d = 0; d < 3; ++d) w[3 * static_cast<size_t>(k) + d] = b[perm[k] + d * n];
  });
  const int32_t tasks = static_cast<int32_t>(task_first_.size());
  const size_t slice = 3 * static_cast<size_t>(top_columns_);
  par::parallel_for(0, tasks, 1, [&](const par::Range& r) {
    for (int32_t t = r.begin(); t != r.end(); ++t) {
      double* top = buffer_.data() + t * slice;
      std::fill_n(top, slice, 0.0);
      for (int32_t k = task_first_[t]; k <= task_last_[t]; ++k) forward(v, k, w, task_col_end_[t], top_index_.data(), top);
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
  for (int32_t k : top_) {
    if (wide(v, k)) forward_wide(v, k, w);
    else forward(v, k, w, n_, top_index_.data(), nullptr);
  }
  for (auto it = top_.rbegin(); it != top_.rend(); ++it) {
    if (wide(v, *it)) backward_wide(v, *it, w, below_);
    else backward(v, *it, w);
  }
  par::parallel_for(0, tasks, 1, [&](const par::Range& r) {
    for (int32_t t = r.begin(); t != r.end(); ++t)
      for (int32_t k = task_last_[t]; k >= task_first_[t]; --k) backward(v, k, w);
  });
  par::parallel_for(0, n_, 16384, [&](const par::Range& r) {
    for (int32_t k = r.begin(); k != r.end(); ++k)
      for (int d = 0; d < 3; ++d) x[perm[k] + d * n] = w[3 * static_cast<size_t>(k) + d];
  });
}

}  // namespace plushie
