#pragma once
// Sparse symmetric positive definite factorisation with CHOLMOD (supernodal LL^T, BLAS-bound) through
// its C API. The pattern is analysed once (fill-reducing ordering, symbolic factor); numeric
// factorisations and solves then reuse it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pdamp::fem {

/// Lower triangle of a symmetric n x n matrix in compressed sparse column form, rows sorted within a
/// column and the diagonal present (the "symmetric CSR" of the upper triangle, viewed by columns).
struct SymmetricPattern {
  std::int32_t n = 0;
  std::vector<std::int32_t> col_offsets;  ///< n + 1 entries
  std::vector<std::int32_t> row_indices;  ///< col_offsets[n] entries
  std::int64_t n_nonzeros() const { return static_cast<std::int64_t>(row_indices.size()); }
};

/// y = A x for A symmetric, stored as its lower triangle on `pattern` (serial reference product).
void symmetric_multiply(const SymmetricPattern& pattern, const double* values, const double* x, double* y);

struct CholeskyOptions {
  /// Fill-reducing orderings CHOLMOD tries (its Common->nmethods): 0 = its default (AMD, then METIS if
  /// AMD fills much), up to 9 = all; the ordering with the least fill is kept.
  int n_orderings = 0;
  /// OpenBLAS threads for the numeric factorisation (dense supernode updates); 0 = one. On more than one,
  /// OpenBLAS's threaded kernels make the factor differ by rounding from one factorisation to the next (two
  /// identical coupled runs on 2 threads parted by 1.5e-27 m after two steps), so that a run and its resume
  /// from a checkpoint, which factors again, would no longer agree to the bit; two threads gave no gain on
  /// the paper's mesh (docs/performance.md). Solves always run
  /// BLAS on one thread: the triangular solves are memory-bound, and OpenBLAS's spinning worker
  /// threads would otherwise compete with the OpenMP threads of the element loops for the cores
  /// (measured: 50x slower steps on 2 cores with both at 2 threads).
  int factorization_threads = 0;
  /// Solves with a single-precision copy of the factor (double accumulation) in pdamp's own
  /// supernodal triangular solve, split over OpenMP threads by subtrees of the elimination tree. Half
  /// the memory traffic of the double solve; the solution carries a relative error of ~1e-7 cond(A),
  /// so use it only where an outer iteration evaluates the residual exactly (modified Newton).
  bool mixed_precision_solve = false;
};

class SparseCholesky {
 public:
  /// Symbolic analysis of `pattern` (kept by reference: must outlive this object).
  explicit SparseCholesky(const SymmetricPattern& pattern, const CholeskyOptions& options = {});
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Numeric LL^T of the matrix with `values` on the pattern; throws pdamp::Error if it is not
  /// positive definite (naming the failing column).
  void factorize(const double* values);
  /// x = A^-1 b with the current factor (b and x of length n; they may alias).
  void solve(const double* b, double* x);
  /// Reference double-precision CHOLMOD solve, whatever the options.
  void solve_double(const double* b, double* x);
  bool mixed_precision() const { return mixed_precision_; }

  bool factorized() const { return factorized_; }
  std::int32_t n() const { return pattern_.n; }
  /// Nonzeros of L (supernodal, including the explicit zeros of the supernodes).
  std::int64_t factor_nonzeros() const;
  /// Floating-point operations of one numeric factorisation (CHOLMOD's estimate).
  double factor_flops() const;
  std::string ordering_name() const;
  double analyse_seconds() const { return analyse_seconds_; }
  double last_factorize_seconds() const { return factorize_seconds_; }

 private:
  struct Impl;
  const SymmetricPattern& pattern_;
  std::unique_ptr<Impl> impl_;
  bool factorized_ = false;
  bool mixed_precision_ = false;
  int factorization_threads_ = 1;
  double analyse_seconds_ = 0.0;
  double factorize_seconds_ = 0.0;
};

/// Which BLAS the process actually calls (Debian's libblas.so.3 alternative may point to the reference
/// BLAS): the shared object that provides dgemm_, and OpenBLAS's configuration if it is OpenBLAS.
struct BlasInfo {
  std::string library;  ///< file providing dgemm_
  bool is_openblas = false;
  std::string openblas_config;  ///< openblas_get_config(), empty if not OpenBLAS
  int n_threads = 1;            ///< openblas_get_num_threads(), 1 if not OpenBLAS
};
BlasInfo blas_info();
/// Sets OpenBLAS's thread count (no effect on another BLAS).
void set_blas_threads(int n_threads);
/// OpenBLAS's current thread count (1 for another BLAS).
int blas_threads();

}  // namespace pdamp::fem
