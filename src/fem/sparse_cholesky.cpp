#include "fem/sparse_cholesky.hpp"

#include "core/error.hpp"

#include <cholmod.h>
#include <dlfcn.h>
#include <omp.h>

#include <algorithm>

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

/// The supernodal factor in single precision, and the subtree schedule of the parallel solve.
struct FloatSupernodalFactor {
  std::int32_t n = 0, n_super = 0;
  std::vector<std::int32_t> super, row_start, perm, rows;  // CHOLMOD's L->super, L->pi, L->Perm, L->s
  std::vector<std::int64_t> value_start;                   // L->px
  std::vector<float> values;
  // Schedule: subtrees (contiguous supernode ranges, postorder) per part, then the top supernodes.
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> part_ranges;
  std::vector<std::int32_t> top;    // ascending
  std::vector<char> in_top_column;  // per column: belongs to a top supernode
  mutable std::vector<std::vector<double>> part_y;
  mutable std::vector<double> y;

  void build_structure(const cholmod_factor* L, int n_parts);
  void load_values(const cholmod_factor* L);
  void solve(const double* b, double* x) const;
  void forward(std::int32_t s, double* y, double* scratch) const;
  void backward(std::int32_t s, double* y, double* scratch) const;
  mutable std::vector<std::vector<double>> scratch;  // per thread, max rows below a supernode's diagonal
};

void FloatSupernodalFactor::build_structure(const cholmod_factor* L, int n_parts) {
  n = static_cast<std::int32_t>(L->n);
  n_super = static_cast<std::int32_t>(L->nsuper);
  const auto* Lsuper = static_cast<const std::int32_t*>(L->super);
  const auto* Lpi = static_cast<const std::int32_t*>(L->pi);
  const auto* Lpx = static_cast<const std::int32_t*>(L->px);
  const auto* Ls = static_cast<const std::int32_t*>(L->s);
  const auto* Lperm = static_cast<const std::int32_t*>(L->Perm);
  super.assign(Lsuper, Lsuper + n_super + 1);
  row_start.assign(Lpi, Lpi + n_super + 1);
  value_start.assign(Lpx, Lpx + n_super + 1);
  rows.assign(Ls, Ls + row_start[n_super]);
  perm.assign(Lperm, Lperm + n);
  y.assign(n, 0.0);

  // Supernodal elimination tree: parent = supernode of the first off-diagonal row.
  std::vector<std::int32_t> super_of_column(n);
  for (std::int32_t s = 0; s < n_super; ++s)
    for (std::int32_t k = super[s]; k < super[s + 1]; ++k) super_of_column[k] = s;
  std::vector<std::int32_t> parent(n_super, -1), first(n_super);
  std::vector<double> weight(n_super);  // nonzeros of the subtree
  for (std::int32_t s = 0; s < n_super; ++s) {
    const std::int32_t nscol = super[s + 1] - super[s], nsrow = row_start[s + 1] - row_start[s];
    if (nsrow > nscol) parent[s] = super_of_column[rows[row_start[s] + nscol]];
    weight[s] = static_cast<double>(nsrow) * nscol;
    first[s] = s;
  }
  bool postordered = true;
  for (std::int32_t s = 0; s < n_super; ++s) {
    if (parent[s] >= 0) {
      postordered = postordered && parent[s] > s;
      if (!postordered) break;
      weight[parent[s]] += weight[s];
      first[parent[s]] = std::min(first[parent[s]], first[s]);
    }
  }
  // In a postorder every subtree is the contiguous range [first, root].
  for (std::int32_t s = 0; postordered && s < n_super; ++s)
    if (parent[s] >= 0 && first[s] < first[parent[s]]) postordered = false;
  std::vector<std::vector<std::int32_t>> children(n_super);
  for (std::int32_t s = 0; s < n_super; ++s)
    if (parent[s] >= 0) children[parent[s]].push_back(s);

  part_ranges.assign(std::max(1, n_parts), {});
  top.clear();
  std::vector<std::int32_t> candidates;
  for (std::int32_t s = 0; s < n_super; ++s)
    if (parent[s] < 0) candidates.push_back(s);
  double total = 0.0;
  for (const auto r : candidates) total += weight[r];
  if (!postordered || n_parts <= 1) {
    top.resize(n_super);
    for (std::int32_t s = 0; s < n_super; ++s) top[s] = s;
  } else {
    // Descend from the roots, moving the heaviest subtree's root to the serial top part, until no
    // subtree exceeds a fair share; then deal the subtrees out, heaviest first, to the lightest thread.
    const double share = total / n_parts;
    for (int guard = 0; guard < n_super; ++guard) {
      auto heaviest = std::max_element(candidates.begin(), candidates.end(),
                                       [&](auto a, auto b) { return weight[a] < weight[b]; });
      if (heaviest == candidates.end() || weight[*heaviest] <= 0.55 * share) break;
      const std::int32_t s = *heaviest;
      candidates.erase(heaviest);
      top.push_back(s);
      for (const auto c : children[s]) candidates.push_back(c);
    }
    std::sort(candidates.begin(), candidates.end(), [&](auto a, auto b) { return weight[a] > weight[b]; });
    std::vector<double> load(n_parts, 0.0);
    for (const auto r : candidates) {
      const int t = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
      load[t] += weight[r];
      part_ranges[t].push_back({first[r], r});
    }
    for (auto& ranges : part_ranges) std::sort(ranges.begin(), ranges.end());
    std::sort(top.begin(), top.end());
  }
  in_top_column.assign(n, 0);
  for (const auto s : top)
    for (std::int32_t k = super[s]; k < super[s + 1]; ++k) in_top_column[k] = 1;
  part_y.assign(part_ranges.size(), std::vector<double>(n, 0.0));
  std::int32_t max_below = 1;
  for (std::int32_t s = 0; s < n_super; ++s)
    max_below = std::max(max_below, row_start[s + 1] - row_start[s] - (super[s + 1] - super[s]));
  scratch.assign(part_ranges.size(), std::vector<double>(max_below));
}

void FloatSupernodalFactor::load_values(const cholmod_factor* L) {
  const auto* x = static_cast<const double*>(L->x);
  values.resize(L->xsize);
  for (std::size_t k = 0; k < values.size(); ++k) values[k] = static_cast<float>(x[k]);
}

void FloatSupernodalFactor::forward(std::int32_t s, double* yv, double* scratch) const {
  const std::int32_t k1 = super[s], nscol = super[s + 1] - k1;
  const std::int32_t nsrow = row_start[s + 1] - row_start[s], n_below = nsrow - nscol;
  const std::int32_t* r = rows.data() + row_start[s] + nscol;
  const float* Lx = values.data() + value_start[s];  // column-major nsrow x nscol
  double* yk = yv + k1;
  // Diagonal block L11 z = y (the rows below never feed back into it).
  for (std::int32_t j = 0; j < nscol; ++j) {
    const float* col = Lx + static_cast<std::int64_t>(j) * nsrow;
    const double w = yk[j] / col[j];
    yk[j] = w;
#pragma omp simd
    for (std::int32_t i = j + 1; i < nscol; ++i) yk[i] -= static_cast<double>(col[i]) * w;
  }
  // Below: scratch = L21 z, four columns per pass over the dense buffer, scattered once.
  for (std::int32_t i = 0; i < n_below; ++i) scratch[i] = 0.0;
  std::int32_t j = 0;
  for (; j + 4 <= nscol; j += 4) {
    const float* c0 = Lx + static_cast<std::int64_t>(j) * nsrow + nscol;
    const float* c1 = c0 + nsrow;
    const float* c2 = c1 + nsrow;
    const float* c3 = c2 + nsrow;
    const double w0 = yk[j], w1 = yk[j + 1], w2 = yk[j + 2], w3 = yk[j + 3];
#pragma omp simd
    for (std::int32_t i = 0; i < n_below; ++i)
      scratch[i] += static_cast<double>(c0[i]) * w0 + static_cast<double>(c1[i]) * w1 +
                    static_cast<double>(c2[i]) * w2 + static_cast<double>(c3[i]) * w3;
  }
  for (; j < nscol; ++j) {
    const float* c0 = Lx + static_cast<std::int64_t>(j) * nsrow + nscol;
    const double w0 = yk[j];
#pragma omp simd
    for (std::int32_t i = 0; i < n_below; ++i) scratch[i] += static_cast<double>(c0[i]) * w0;
  }
  for (std::int32_t i = 0; i < n_below; ++i) yv[r[i]] -= scratch[i];
}

void FloatSupernodalFactor::backward(std::int32_t s, double* yv, double* scratch) const {
  const std::int32_t k1 = super[s], nscol = super[s + 1] - k1;
  const std::int32_t nsrow = row_start[s + 1] - row_start[s], n_below = nsrow - nscol;
  const std::int32_t* r = rows.data() + row_start[s] + nscol;
  const float* Lx = values.data() + value_start[s];
  double* yk = yv + k1;
  for (std::int32_t i = 0; i < n_below; ++i) scratch[i] = yv[r[i]];
  // yk -= L21^T y_below, four columns per pass.
  std::int32_t j = 0;
  for (; j + 4 <= nscol; j += 4) {
    const float* c0 = Lx + static_cast<std::int64_t>(j) * nsrow + nscol;
    const float* c1 = c0 + nsrow;
    const float* c2 = c1 + nsrow;
    const float* c3 = c2 + nsrow;
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
    for (std::int32_t i = 0; i < n_below; ++i) {
      const double y = scratch[i];
      s0 += static_cast<double>(c0[i]) * y;
      s1 += static_cast<double>(c1[i]) * y;
      s2 += static_cast<double>(c2[i]) * y;
      s3 += static_cast<double>(c3[i]) * y;
    }
    yk[j] -= s0, yk[j + 1] -= s1, yk[j + 2] -= s2, yk[j + 3] -= s3;
  }
  for (; j < nscol; ++j) {
    const float* c0 = Lx + static_cast<std::int64_t>(j) * nsrow + nscol;
    double s0 = 0.0;
#pragma omp simd reduction(+ : s0)
    for (std::int32_t i = 0; i < n_below; ++i) s0 += static_cast<double>(c0[i]) * scratch[i];
    yk[j] -= s0;
  }
  // Diagonal block L11^T x = yk.
  for (std::int32_t jj = nscol - 1; jj >= 0; --jj) {
    const float* col = Lx + static_cast<std::int64_t>(jj) * nsrow;
    double sum = 0.0;
#pragma omp simd reduction(+ : sum)
    for (std::int32_t i = jj + 1; i < nscol; ++i) sum += static_cast<double>(col[i]) * yk[i];
    yk[jj] = (yk[jj] - sum) / col[jj];
  }
}

void FloatSupernodalFactor::solve(const double* b, double* x) const {
  // A(p, p) = L L^T with p = Perm: y = P b, L z = y, L^T w = z, x = P^T w.
  for (std::int32_t k = 0; k < n; ++k) y[k] = b[perm[k]];
  const int n_parts = static_cast<int>(part_ranges.size());
  if (n_parts > 1) {
    // Forward: each thread eliminates its subtrees in a private copy of y; a subtree only writes its
    // own columns and those of top supernodes (its ancestors), which are summed afterwards in thread
    // order, so the result does not depend on the scheduling.
#pragma omp parallel for num_threads(std::min(n_parts, omp_get_max_threads())) \
    schedule(static, 1) if (n >= 20000)
    for (int t = 0; t < n_parts; ++t) {
      std::vector<double>& yt = part_y[t];
      std::copy(y.begin(), y.end(), yt.begin());
      for (const auto& [lo, hi] : part_ranges[t])
        for (std::int32_t s = lo; s <= hi; ++s) forward(s, yt.data(), scratch[t].data());
    }
    for (int t = 0; t < n_parts; ++t) {
      const std::vector<double>& yt = part_y[t];
      for (const auto& [lo, hi] : part_ranges[t])
        for (std::int32_t k = super[lo]; k < super[hi + 1]; ++k) y[k] = yt[k];
    }
    for (std::int32_t k = 0; k < n; ++k) {
      if (!in_top_column[k]) continue;
      double change = 0.0;
      for (int t = 0; t < n_parts; ++t) change += part_y[t][k] - y[k];
      y[k] += change;
    }
  }
  for (const auto s : top) forward(s, y.data(), scratch[0].data());
  for (auto it = top.rbegin(); it != top.rend(); ++it) backward(*it, y.data(), scratch[0].data());
  if (n_parts > 1) {
    // Backward: subtrees read their ancestors' final values and write only their own columns.
#pragma omp parallel for num_threads(std::min(n_parts, omp_get_max_threads())) \
    schedule(static, 1) if (n >= 20000)
    for (int t = 0; t < n_parts; ++t) {
      const auto& ranges = part_ranges[t];
      for (auto range = ranges.rbegin(); range != ranges.rend(); ++range)
        for (std::int32_t s = range->second; s >= range->first; --s) backward(s, y.data(), scratch[t].data());
    }
  }
  for (std::int32_t k = 0; k < n; ++k) x[perm[k]] = y[k];
}

struct SparseCholesky::Impl {
  FloatSupernodalFactor single;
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
  factorization_threads_ = options.factorization_threads > 0 ? options.factorization_threads : 1;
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
  mixed_precision_ = options.mixed_precision_solve && impl_->factor->is_super;
  // A fixed number of subtree parts, whatever the thread count, so that the solution does not depend
  // on how many threads execute them.
  if (mixed_precision_) impl_->single.build_structure(impl_->factor, 2);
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
  if (mixed_precision_) impl_->single.load_values(impl_->factor);
  factorize_seconds_ = seconds_since(start);
}

void SparseCholesky::solve(const double* b, double* x) {
  if (mixed_precision_) {
    PDAMP_REQUIRE(factorized_, "SparseCholesky::solve called before a successful factorisation");
    impl_->single.solve(b, x);
    return;
  }
  solve_double(b, x);
}

void SparseCholesky::solve_double(const double* b, double* x) {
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
