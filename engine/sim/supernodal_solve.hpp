#pragma once
// Forward and back substitution with a CHOLMOD supernodal LL^T factor, for the three coordinates as
// right-hand sides at once, with independent subtrees of the supernodal elimination tree in parallel
// (supernodal_solve.cpp). CHOLMOD's own solve runs on one thread through small BLAS calls; this one reads
// the same factor with plain loops and uses every core for the subtrees.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/huge_pages.hpp"

struct cholmod_factor_struct;

namespace plushie {

class SupernodalSolve {
 public:
  SupernodalSolve();
  // Reads the factor's structure (supernodes, their tree, the split into subtrees); call again after every
  // symbolic analysis. False when the factor is not a postordered supernodal LL^T factor, in which case
  // solve() must not be used.
  bool analyze(const cholmod_factor_struct* factor);
  bool ready() const { return ready_; }
  // After each numeric factorization, before solve_in_place(): reads what the substitutions use of the
  // factor's values (1 / its diagonal; with rounded, also its values rounded to float, half the memory
  // traffic, the narrow supernodes' blocks inverted). A rounded solve's solution is that of a matrix
  // near A (within float rounding of its values, or of the inverted blocks' L11^-1 and L21 L11^-1): a
  // caller that needs A's own solution refines it (AdmmSolver solves for the correction of its last
  // iterate, which makes the error vanish at the fixed point, and checks how far the first one falls
  // short).
  void read_values(const cholmod_factor_struct* factor, bool rounded);
  // The caller writes the right-hand side straight into this buffer in the factor's order (row k of the
  // three columns at 3k, 3k + 1, 3k + 2; k = Perm^-1 of its row), solve_in_place() solves it there with
  // the doubles or (read_values(factor, true) before) the rounded values, and the caller reads the
  // solution from it the same way.
  double* rhs_in_factor_order() { return w_.data(); }
  void solve_in_place(const cholmod_factor_struct* factor, bool rounded);
  // x = A^-1 b with A = P^T L L^T P, through permuted copies (for tests): solve() reads the factor's
  // values itself, solve_rounded() needs read_values(factor, true) first. b and x are n x 3, column major
  // with leading dimension n (Eigen's MatrixXd); x may not alias b.
  void solve(const cholmod_factor_struct* factor, const double* b, double* x);
  void solve_rounded(const cholmod_factor_struct* factor, const double* b, double* x);
  // The kernels compiled for AVX2 where the processor has it (the default), else for the baseline
  // instruction set: the same bits either way.
  void set_wide_lanes(bool on);
  bool wide_lanes() const { return wide_lanes_; }
  // Whether this build and processor have the AVX2 kernels at all.
  static bool wide_lanes_available();
  std::size_t factor_entries() const { return rounded_.size(); }

  int32_t subtrees() const { return static_cast<int32_t>(task_first_.size()); }
  double top_fraction() const { return top_fraction_; }  // share of the factor's entries outside the subtrees
  int32_t wide_top() const { return wide_top_; }          // top supernodes large enough to split across threads
  int32_t paneled_top() const { return paneled_top_; }    // ... whose diagonal blocks are solved in panels
  int32_t inverted_blocks() const { return inverted_blocks_; }  // supernodes stored inverted when rounded

 private:
  bool ready_ = false;
  bool wide_lanes_ = false;
  int32_t n_ = 0;
  std::vector<int32_t> task_first_, task_last_;  // supernode ranges, one per subtree, ascending
  std::vector<int32_t> task_col_end_;            // first column after the subtree's columns
  std::vector<int32_t> top_;                     // supernodes outside every subtree, ascending
  std::vector<int32_t> top_index_;               // per column: its slot among the top supernodes' columns, or -1
  int32_t top_columns_ = 0;
  int32_t wide_top_ = 0;
  int32_t paneled_top_ = 0;
  int32_t inverted_blocks_ = 0;
  double top_fraction_ = 0.0;
  std::vector<double> w_;                        // n x 3, row-major (x, y, z of one row together)
  int32_t max_rows_ = 0;                         // the most rows of one supernode
  std::vector<double> buffer_;                   // per subtree: its updates of the top columns (top_columns_ x 3)
  HugeVector<float> rounded_;                    // the factor's values as float (read_values)
  HugeVector<float> reversed_;                   // the same, the supernodes in reverse order (back substitution)
  std::vector<int> reversed_px_;                 // per supernode: its first value in reversed_
  std::vector<double> inverse_diagonal_;         // per column: 1 / L(c, c), from the double values
  void invert_diagonal(const cholmod_factor_struct* factor);
  void round_values(const cholmod_factor_struct* factor);  // reads inverse_diagonal_: after invert_diagonal
  void permute_in(const cholmod_factor_struct* factor, const double* b);
  void permute_out(const cholmod_factor_struct* factor, double* x) const;
  template <class View>
  void substitute(const View& forward, const View& backward);  // w_ in place
};

}  // namespace plushie
