// The substitutions' kernels (supernodal_solve.cpp), included by it twice: for the baseline instruction
// set and once more for AVX2 (GCC's `#pragma GCC target("avx2")`, clang's attribute pragma), each time
// inside its own namespace (so that the two compilations never merge). Without FMA: the two give the same
// bits.
//
// Reads and writes what supernodal_solve.cpp's header says; why the result does not depend on the thread
// count is said there too.

// V4's loads (from doubles, or from floats widened) and its lanes' sum, in a fixed order; defined here so
// that each compilation of the kernels has its own, for its own instruction set.
__attribute__((always_inline)) inline V4 load4(const double* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
__attribute__((always_inline)) inline V4 load4(const float* p) {
  float __attribute__((vector_size(16))) f;
  std::memcpy(&f, p, sizeof f);
  return __builtin_convertvector(f, V4);
}
__attribute__((always_inline)) inline double lane_sum(V4 v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// The diagonal block's forward solve: z[d][0, ncols) <- L11^-1 z[d].
// inv: the block's inverse diagonal (a multiplication instead of a division on each column's critical path).
template <class T>
inline void diagonal_forward(const T* Lx, int ncols, int nsrow, const double* inv, double* const z[3]) {
  double* __restrict z0 = z[0];
  double* __restrict z1 = z[1];
  double* __restrict z2 = z[2];
  for (int j = 0; j < ncols; ++j) {
    const T* col = Lx + static_cast<size_t>(j) * nsrow;
    const double d = inv[j];
    const double a0 = z0[j] *= d, a1 = z1[j] *= d, a2 = z2[j] *= d;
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
// Trapezoid: column j is zero above row j (an inverted block, begin = 0), which the sums skip.
template <bool Trapezoid = false, class T>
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
    for (int i = Trapezoid ? j : 0; i < len; ++i) {
      const double l0 = c0[i], l1 = c1[i], l2 = c2[i], l3 = c3[i];
      s0[i] += (l0 * x0 + l1 * x1) + (l2 * x2 + l3 * x3);
      s1[i] += (l0 * y0 + l1 * y1) + (l2 * y2 + l3 * y3);
      s2[i] += (l0 * w0 + l1 * w1) + (l2 * w2 + l3 * w3);
    }
  }
  for (; j < ncols; ++j) {
    const T* __restrict c0 = Lx + static_cast<size_t>(j) * nsrow + begin;
    const double x0 = z[0][j], y0 = z[1][j], w0 = z[2][j];
    for (int i = Trapezoid ? j : 0; i < len; ++i) {
      const double l0 = c0[i];
      s0[i] += l0 * x0;
      s1[i] += l0 * y0;
      s2[i] += l0 * w0;
    }
  }
}

// a[d][j] = sum over the rows i in [i0, i1) of L(i, j) g[d][i] (plus a[d][j] first, with Accumulate),
// for columns j in [jbegin, jend). Each sum runs in four lanes (the rows i0 + 4m + lane), added up lane by
// lane and then the last (i1 - i0) mod 4 rows in order: a fixed order whatever the range, with sums in
// flight instead of one chain of additions per column (the back substitution's critical path).
// row_dots for the C columns from j on (C = 2, or 1 for an odd count's last): the same sums in the same
// order for each column either way.
template <int C, bool Accumulate, class T>
inline void row_dots_columns(const T* Lx, int nsrow, int i0, int quad_end, int i1, int j, const double* __restrict g0,
                             const double* __restrict g1, const double* __restrict g2, double* const a[3]) {
  const T* __restrict c[C];
  for (int k = 0; k < C; ++k) c[k] = Lx + static_cast<size_t>(j + k) * nsrow;
  V4 x[C]{}, y[C]{}, w[C]{};
  for (int i = i0; i < quad_end; i += 4) {
    const V4 h0 = load4(g0 + i), h1 = load4(g1 + i), h2 = load4(g2 + i);
    for (int k = 0; k < C; ++k) {
      const V4 l = load4(c[k] + i);
      x[k] += l * h0;
      y[k] += l * h1;
      w[k] += l * h2;
    }
  }
  double sums[3][C];
  for (int k = 0; k < C; ++k) {
    sums[0][k] = lane_sum(x[k]);
    sums[1][k] = lane_sum(y[k]);
    sums[2][k] = lane_sum(w[k]);
    if (Accumulate)
      for (int d = 0; d < 3; ++d) sums[d][k] = a[d][j + k] + sums[d][k];
  }
  for (int i = quad_end; i < i1; ++i)
    for (int k = 0; k < C; ++k) {
      const double l = c[k][i];
      sums[0][k] += l * g0[i];
      sums[1][k] += l * g1[i];
      sums[2][k] += l * g2[i];
    }
  for (int k = 0; k < C; ++k)
    for (int d = 0; d < 3; ++d) a[d][j + k] = sums[d][k];
}

template <bool Accumulate, class T>
inline void row_dots(const T* Lx, int nsrow, int i0, int i1, int jbegin, int jend, const double* const g[3],
                     double* const a[3]) {
  const int quad_end = i0 + (i1 - i0) / 4 * 4;
  int j = jbegin;
  for (; j + 2 <= jend; j += 2) row_dots_columns<2, Accumulate>(Lx, nsrow, i0, quad_end, i1, j, g[0], g[1], g[2], a);
  if (j < jend) row_dots_columns<1, Accumulate>(Lx, nsrow, i0, quad_end, i1, j, g[0], g[1], g[2], a);
}

// a[d][j] = sum over the rows i below the diagonal block of L(i, j) g[d][i], for columns j in
// [jbegin, jend) (row_dots over the rows [ncols, nsrow)).
template <class T>
inline void below_dots(const T* Lx, int ncols, int nsrow, int jbegin, int jend, const double* const g[3],
                       double* const a[3]) {
  row_dots<false>(Lx, nsrow, ncols, nsrow, jbegin, jend, g, a);
}

// Row j of a back solve: its three values, less the sums a over the rows after it, times 1 / L(j, j).
inline void solve_row(double inverse_diagonal, double a0, double a1, double a2, double* row) {
  row[0] = (row[0] - a0) * inverse_diagonal;
  row[1] = (row[1] - a1) * inverse_diagonal;
  row[2] = (row[2] - a2) * inverse_diagonal;
}

// The diagonal block's back solve: w's rows k1 .. k1 + ncols - 1, last to first, given the sums a over
// the rows below.
template <class T>
inline void diagonal_backward(const T* Lx, int ncols, int nsrow, const double* inv, const double* const a[3],
                              double* wk) {
  for (int j = ncols - 1; j >= 0; --j) {
    const T* col = Lx + static_cast<size_t>(j) * nsrow;
    double a0 = a[0][j], a1 = a[1][j], a2 = a[2][j];
    for (int i = j + 1; i < ncols; ++i) {
      const double l = col[i];
      a0 += l * wk[3 * i];
      a1 += l * wk[3 * i + 1];
      a2 += l * wk[3 * i + 2];
    }
    solve_row(inv[j], a0, a1, a2, wk + 3 * j);
  }
}

// The diagonal blocks of the largest supernodes (the top separators, up to 1,500 columns at 200k
// vertices) hold a third of the top's values: solved in panels of kPanel columns, each panel's triangle
// on one thread and its update of the rows below it (forward) or the sums it needs from them (backward)
// on every thread. The forward pass subtracts in the same order as diagonal_forward (ascending columns
// for every row), so it gives the same bits; the backward pass sums each column's rows above its panel
// in four lanes (row_dots) and then those within it from the last up: the panels depend on the block's
// width only, and each column is summed by one thread, so its result does not depend on the thread count
// either.
constexpr int kPanel = 128;
// A wide supernode whose diagonal block is solved in panels.
template <class T>
inline bool paneled(const View<T>& L, int k) { return L.super[k + 1] - L.super[k] >= 2 * kPanel; }

template <class T>
void diagonal_forward_panels(const T* Lx, int ncols, int nsrow, const double* inv, double* const z[3]) {
  double* __restrict z0 = z[0];
  double* __restrict z1 = z[1];
  double* __restrict z2 = z[2];
  for (int p0 = 0; p0 < ncols; p0 += kPanel) {
    const int p1 = std::min(p0 + kPanel, ncols);
    double* const panel[3] = {z0 + p0, z1 + p0, z2 + p0};
    diagonal_forward(Lx + static_cast<size_t>(p0) * nsrow + p0, p1 - p0, nsrow, inv + p0, panel);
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

// solved: room for the block's rows solved so far, as three contiguous arrays (for row_dots).
template <class T>
void diagonal_backward_panels(const T* Lx, int ncols, int nsrow, const double* inv, double* const a[3], double* wk,
                              double* const solved[3]) {
  for (int p1 = ncols; p1 > 0; p1 -= kPanel) {
    const int p0 = std::max(0, p1 - kPanel);
    if (p1 < ncols)
      par::parallel_for(p0, p1, 16, [&](const par::Range& range) {
        row_dots<true>(Lx, nsrow, p1, ncols, range.begin(), range.end(), solved, a);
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
      solve_row(inv[j], a0, a1, a2, wk + 3 * j);
    }
    for (int j = p0; j < p1; ++j)
      for (int d = 0; d < 3; ++d) solved[d][j] = wk[3 * j + d];
  }
}

// Supernode k of the factor: its first column, its columns and rows, its values and row indices.
template <class T>
struct Supernode {
  int k1, ncols, nsrow;
  const T* Lx;
  const int* rows;
  const double* inv;
  bool inverted;  // Lx holds [L11^-1; L21 L11^-1] (inverted_block)
  Supernode(const View<T>& L, int k)
      : k1(L.super[k]), ncols(L.super[k + 1] - L.super[k]), nsrow(L.pi[k + 1] - L.pi[k]), Lx(L.x + L.px[k]),
        rows(L.s + L.pi[k]), inv(L.inv + L.super[k]), inverted(L.inverted && inverted_block(ncols, nsrow)) {}
};

// n consecutive rows of w (x, y, z interleaved) into three contiguous arrays, and back.
inline void load_rows(const double* wk, int n, double* const to[3]) {
  for (int j = 0; j < n; ++j)
    for (int d = 0; d < 3; ++d) to[d][j] = wk[3 * j + d];
}
inline void store_rows(const double* const from[3], int n, double* wk) {
  for (int j = 0; j < n; ++j)
    for (int d = 0; d < 3; ++d) wk[3 * j + d] = from[d][j];
}

// The diagonal block's forward step: w's rows k1 .. k1 + ncols - 1 solved (in panels for a wide block),
// their values also left in the first ncols entries of r.
template <class T>
inline void forward_diagonal(const Supernode<T>& sn, double* w, Rows3& r, bool panels = false) {
  double* wk = w + 3 * static_cast<size_t>(sn.k1);
  load_rows(wk, sn.ncols, r.c);
  if (panels) diagonal_forward_panels(sn.Lx, sn.ncols, sn.nsrow, sn.inv, r.c);
  else diagonal_forward(sn.Lx, sn.ncols, sn.nsrow, sn.inv, r.c);
  store_rows(r.c, sn.ncols, wk);
}

// The backward step's input: the rows below the diagonal block, from w into r's entries ncols .. nsrow - 1.
template <class T>
inline void gather_below(const Supernode<T>& sn, const double* w, Rows3& r) {
  for (int i = sn.ncols; i < sn.nsrow; ++i)
    for (int d = 0; d < 3; ++d) r.c[d][i] = w[3 * static_cast<size_t>(sn.rows[i]) + d];
}

// Forward elimination of supernode k: w's own columns solved, the sums for the rows below subtracted from
// w (rows at or after col_end added to top[top_index[row]] instead, to subtract later). r has room for
// twice the rows of any supernode (an inverted block's input beside its products).
template <class T>
inline void forward(const View<T>& L, int k, double* w, int32_t col_end, const int32_t* top_index, double* top,
                    Rows3& r) {
  const Supernode<T> sn(L, k);
  if (sn.inverted) {
    // One product with no chain of dependent steps: r's rows [0, nsrow) = F b, with b, the block's rows
    // of w, in r's rows from nsrow on; F's first ncols rows give the solved rows, the others the updates.
    double* wk = w + 3 * static_cast<size_t>(sn.k1);
    double* const b[3] = {r.c[0] + sn.nsrow, r.c[1] + sn.nsrow, r.c[2] + sn.nsrow};
    load_rows(wk, sn.ncols, b);
    below_products<true>(sn.Lx, sn.ncols, sn.nsrow, 0, sn.nsrow, b, r.c);
    store_rows(r.c, sn.ncols, wk);
  } else {
    forward_diagonal(sn, w, r);
    double* const s[3] = {r.c[0] + sn.ncols, r.c[1] + sn.ncols, r.c[2] + sn.ncols};
    below_products(sn.Lx, sn.ncols, sn.nsrow, sn.ncols, sn.nsrow, r.c, s);
  }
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
  if (sn.inverted) {
    // x = F^T g with g = (the block's rows of w, minus the rows below): one set of dot products, into
    // r's rows from nsrow on.
    double* wk = w + 3 * static_cast<size_t>(sn.k1);
    load_rows(wk, sn.ncols, r.c);
    for (int i = sn.ncols; i < sn.nsrow; ++i)
      for (int d = 0; d < 3; ++d) r.c[d][i] = -w[3 * static_cast<size_t>(sn.rows[i]) + d];
    double* const x[3] = {r.c[0] + sn.nsrow, r.c[1] + sn.nsrow, r.c[2] + sn.nsrow};
    // Column j of F is zero above row j: each pair of columns from its first row, rounded down to four.
    for (int j = 0; j < sn.ncols; j += 2)
      row_dots<false>(sn.Lx, sn.nsrow, j / 4 * 4, sn.nsrow, j, std::min(j + 2, sn.ncols), r.c, x);
    store_rows(x, sn.ncols, wk);
    return;
  }
  gather_below(sn, w, r);
  below_dots(sn.Lx, sn.ncols, sn.nsrow, 0, sn.ncols, r.c, r.c);
  diagonal_backward(sn.Lx, sn.ncols, sn.nsrow, sn.inv, r.c, w + 3 * static_cast<size_t>(sn.k1));
}

// forward() of a large supernode whose rows all lie in w, with the rows below its diagonal block in
// parallel blocks (each row's sum the same as forward() gives).
template <class T>
void forward_wide(const View<T>& L, int k, double* w, Rows3& r) {
  const Supernode<T> sn(L, k);
  forward_diagonal(sn, w, r, paneled(L, k));
  // Each block's sums in r's second half, at its own rows' offsets (disjoint, and past the solved rows).
  par::parallel_for(sn.ncols, sn.nsrow, 512, [&](const par::Range& range) {
    const size_t at = static_cast<size_t>(sn.nsrow) + range.begin();
    double* const sums[3] = {r.c[0] + at, r.c[1] + at, r.c[2] + at};
    below_products(sn.Lx, sn.ncols, sn.nsrow, range.begin(), range.end(), r.c, sums);
    for (int i = range.begin(); i != range.end(); ++i)
      for (int d = 0; d < 3; ++d) w[3 * static_cast<size_t>(sn.rows[i]) + d] -= sums[d][i - range.begin()];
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
  double* wk = w + 3 * static_cast<size_t>(sn.k1);
  if (paneled(L, k)) {
    double* const solved[3] = {r.c[0] + sn.nsrow, r.c[1] + sn.nsrow, r.c[2] + sn.nsrow};  // r's second half
    diagonal_backward_panels(sn.Lx, sn.ncols, sn.nsrow, sn.inv, r.c, wk, solved);
  } else {
    diagonal_backward(sn.Lx, sn.ncols, sn.nsrow, sn.inv, r.c, wk);
  }
}

// A top supernode worth splitting across threads.
inline bool wide(const int* super, const int* pi, int k) {
  return static_cast<int64_t>(super[k + 1] - super[k]) * (pi[k + 1] - pi[k]) >= kWideValues;
}
template <class T>
inline bool wide(const View<T>& L, int k) { return wide(L.super, L.pi, k); }

// The forward and back substitutions of w in place, with the plan's split of the tree (analyze()).
template <class V>
void substitute(const Plan& p, const V& v, const V& vb, double* w, double* buffer) {
  const int32_t tasks = p.tasks;
  const size_t slice = 3 * static_cast<size_t>(p.top_columns);
  par::parallel_for(0, tasks, 1, [&](const par::Range& r) {
    Rows3 scratch(2 * p.max_rows + 4);
    for (int32_t t = r.begin(); t != r.end(); ++t) {
      double* top = buffer + t * slice;
      std::fill_n(top, slice, 0.0);
      for (int32_t k = p.task_first[t]; k <= p.task_last[t]; ++k)
        forward(v, k, w, p.task_col_end[t], p.top_index, top, scratch);
    }
  });
  for (int32_t t = 0; t < tasks; ++t) {
    const double* top = buffer + t * slice;
    for (int32_t k : p.top)
      for (int c = v.super[k]; c < v.super[k + 1]; ++c) {
        const size_t i = 3 * static_cast<size_t>(p.top_index[c]);
        for (int d = 0; d < 3; ++d) w[3 * static_cast<size_t>(c) + d] -= top[i + d];
      }
  }
  // The top supernodes see only top rows below them (ancestors of a top supernode are top).
  Rows3 scratch(2 * p.max_rows + 4);
  for (int32_t k : p.top) {
    if (wide(v, k)) forward_wide(v, k, w, scratch);
    else forward(v, k, w, p.n, p.top_index, nullptr, scratch);
  }
  for (auto it = p.top.rbegin(); it != p.top.rend(); ++it) {
    if (wide(v, *it)) backward_wide(vb, *it, w, scratch);
    else backward(vb, *it, w, scratch);
  }
  par::parallel_for(0, tasks, 1, [&](const par::Range& r) {
    Rows3 task_scratch(2 * p.max_rows + 4);
    for (int32_t t = r.begin(); t != r.end(); ++t)
      for (int32_t k = p.task_last[t]; k >= p.task_first[t]; --k) backward(vb, k, w, task_scratch);
  });
}
