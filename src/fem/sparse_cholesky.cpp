#include "fem/sparse_cholesky.hpp"

#include "core/error.hpp"

#include <cholmod.h>
#include <dlfcn.h>

#include <chrono>
#include <cstring>

extern "C" void dgemm_(const char*, const char*, const int*, const int*, const int*, const double*,
                       const double*, const int*, const double*, const int*, const double*, double*,
                       const int*);

namespace pdamp::fem {

void symmetric_multiply(const SymmetricPattern& pattern, const double* values, const double* x, double* y) {
  for (std::int32_t i = 0; i < pattern.n; ++i) y[i] = 0.0;
  for (std::int32_t j = 0; j < pattern.n; ++j) {
    for (std::int32_t p = pattern.col_offsets[j]; p < pattern.col_offsets[j + 1]; ++p) {
      const std::int32_t i = pattern.row_indices[p];
      y[i] += values[p] * x[j];
      if (i != j) y[j] += values[p] * x[i];
    }
  }
}

struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_sparse matrix;  // header over the caller's arrays
  cholmod_factor* factor = nullptr;
  cholmod_dense* rhs = nullptr;
  cholmod_dense* solution = nullptr;
  cholmod_dense* work_y = nullptr;
  cholmod_dense* work_e = nullptr;
};

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

SparseCholesky::SparseCholesky(const SymmetricPattern& pattern, const CholeskyOptions& options)
    : pattern_(pattern), impl_(std::make_unique<Impl>()) {
  const auto start = std::chrono::steady_clock::now();
  factorization_threads_ = options.factorization_threads > 0 ? options.factorization_threads : blas_threads();
  set_blas_threads(1);
  cholmod_common& c = impl_->common;
  cholmod_start(&c);
  c.supernodal = CHOLMOD_SUPERNODAL;
  c.final_ll = 1;
  c.nmethods = options.n_orderings;
  c.print = 0;

  cholmod_sparse& A = impl_->matrix;
  std::memset(&A, 0, sizeof(A));
  A.nrow = A.ncol = pattern.n;
  A.nzmax = pattern.row_indices.size();
  A.p = const_cast<std::int32_t*>(pattern.col_offsets.data());
  A.i = const_cast<std::int32_t*>(pattern.row_indices.data());
  A.x = nullptr;
  A.stype = -1;  // lower triangle
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_PATTERN;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  impl_->factor = cholmod_analyze(&A, &c);
  PDAMP_REQUIRE(impl_->factor != nullptr && c.status == CHOLMOD_OK,
                "CHOLMOD analysis failed (status {}) for a matrix of order {}", c.status, pattern.n);
  impl_->rhs = cholmod_allocate_dense(pattern.n, 1, pattern.n, CHOLMOD_REAL, &c);
  analyse_seconds_ = seconds_since(start);
}

SparseCholesky::~SparseCholesky() {
  cholmod_common& c = impl_->common;
  cholmod_free_factor(&impl_->factor, &c);
  cholmod_free_dense(&impl_->rhs, &c);
  cholmod_free_dense(&impl_->solution, &c);
  cholmod_free_dense(&impl_->work_y, &c);
  cholmod_free_dense(&impl_->work_e, &c);
  cholmod_finish(&c);
}

void SparseCholesky::factorize(const double* values) {
  const auto start = std::chrono::steady_clock::now();
  cholmod_common& c = impl_->common;
  cholmod_sparse& A = impl_->matrix;
  A.x = const_cast<double*>(values);
  A.xtype = CHOLMOD_REAL;
  set_blas_threads(factorization_threads_);
  const int ok = cholmod_factorize(&A, impl_->factor, &c);
  set_blas_threads(1);
  A.xtype = CHOLMOD_PATTERN;
  A.x = nullptr;
  factorized_ = ok && c.status == CHOLMOD_OK;
  PDAMP_REQUIRE(factorized_,
                "CHOLMOD factorisation failed (status {}): the matrix is not positive definite (first "
                "failing column {} of {}); a structure without enough Dirichlet conditions, or an "
                "inverted element?",
                c.status, impl_->factor->minor, pattern_.n);
  factorize_seconds_ = seconds_since(start);
}

void SparseCholesky::solve(const double* b, double* x) {
  PDAMP_REQUIRE(factorized_, "SparseCholesky::solve called before a successful factorisation");
  cholmod_common& c = impl_->common;
  std::memcpy(impl_->rhs->x, b, sizeof(double) * pattern_.n);
  const int ok = cholmod_solve2(CHOLMOD_A, impl_->factor, impl_->rhs, nullptr, &impl_->solution, nullptr,
                                &impl_->work_y, &impl_->work_e, &c);
  PDAMP_REQUIRE(ok, "CHOLMOD solve failed (status {})", c.status);
  std::memcpy(x, impl_->solution->x, sizeof(double) * pattern_.n);
}

std::int64_t SparseCholesky::factor_nonzeros() const {
  const cholmod_factor* L = impl_->factor;
  if (L->is_super) return static_cast<std::int64_t>(L->xsize);
  return static_cast<std::int64_t>(L->nzmax);
}

double SparseCholesky::factor_flops() const {
  return impl_->common.fl;
}

std::string SparseCholesky::ordering_name() const {
  switch (impl_->factor->ordering) {
    case CHOLMOD_NATURAL:
      return "natural";
    case CHOLMOD_GIVEN:
      return "given";
    case CHOLMOD_AMD:
      return "AMD";
    case CHOLMOD_METIS:
      return "METIS";
    case CHOLMOD_NESDIS:
      return "NESDIS";
    case CHOLMOD_COLAMD:
      return "COLAMD";
    case CHOLMOD_POSTORDERED:
      return "postordered";
    default:
      return "unknown";
  }
}

BlasInfo blas_info() {
  BlasInfo info;
  Dl_info dl{};
  if (dladdr(reinterpret_cast<void*>(&dgemm_), &dl) != 0 && dl.dli_fname) info.library = dl.dli_fname;
  using ConfigFn = char* (*)();
  using ThreadsFn = int (*)();
  const auto config = reinterpret_cast<ConfigFn>(dlsym(RTLD_DEFAULT, "openblas_get_config"));
  const auto threads = reinterpret_cast<ThreadsFn>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  // dgemm_ must come from the same object as OpenBLAS's own entry points, not merely coexist with them.
  if (config && threads) {
    Dl_info dl_config{};
    if (dladdr(reinterpret_cast<void*>(config), &dl_config) != 0 && dl_config.dli_fbase == dl.dli_fbase) {
      info.is_openblas = true;
      info.openblas_config = config();
      info.n_threads = threads();
    }
  }
  return info;
}

int blas_threads() {
  using GetFn = int (*)();
  if (const auto get = reinterpret_cast<GetFn>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"))) return get();
  return 1;
}

void set_blas_threads(int n_threads) {
  using SetFn = void (*)(int);
  if (const auto set = reinterpret_cast<SetFn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    set(n_threads);
}

}  // namespace pdamp::fem
