// The linear solver: CHOLMOD on OpenBLAS, and pdamp's mixed-precision supernodal solve against it.
#include "fem/sparse_cholesky.hpp"
#include "fem/structure.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

namespace pdamp::fem {
namespace {

TEST(LinearSolver, CholmodRunsOnOpenBlas) {
  const BlasInfo blas = blas_info();
  EXPECT_TRUE(blas.is_openblas) << "dgemm_ comes from " << blas.library;
  EXPECT_NE(blas.library.find("openblas"), std::string::npos) << blas.library;
  EXPECT_NE(blas.openblas_config.find("OpenBLAS"), std::string::npos) << blas.openblas_config;
}

TEST(LinearSolver, MixedPrecisionSolveMatchesCholmodAndIgnoresThreadCount) {
  // K_eff of a hollow beam (h = 2 mm, 15k DOFs): mass-dominated plus stiffness, as in a time step.
  BoxMeshParams p{{0.020, 0.020, 0.132}, {{{0.002, 0.002, 0.002}, {0.016, 0.016, 0.110}}}, 0.002};
  const StructuralModel model(make_box_mesh(p), StructureParams{});
  std::vector<double> values(model.pattern().n_nonzeros());
  const double c_m = 3.456e11;  // (1 - alpha_m)/(beta dt^2) for rho_inf = 0.8, dt = 2.5e-6 s
  for (std::size_t k = 0; k < values.size(); ++k) values[k] = c_m * model.mass_values()[k];
  model.add_tangent(std::vector<double>(model.n_full_dofs(), 0.0), 5.0 / 9.0, values);
  SparseCholesky exact(model.pattern());
  CholeskyOptions options;
  options.mixed_precision_solve = true;
  SparseCholesky mixed(model.pattern(), options);
  ASSERT_TRUE(mixed.mixed_precision());
  exact.factorize(values.data());
  mixed.factorize(values.data());
  std::vector<double> b(model.n_free_dofs()), x(b.size()), y(b.size()), y1(b.size()), r(b.size());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double& v : b) v = u(rng);
  exact.solve(b.data(), x.data());
  const int threads = omp_get_max_threads();
  omp_set_num_threads(std::max(2, threads));
  mixed.solve(b.data(), y.data());
  omp_set_num_threads(1);
  mixed.solve(b.data(), y1.data());
  omp_set_num_threads(threads);
  EXPECT_EQ(y, y1);  // fixed subtree partition: bitwise independent of the thread count
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) num += (x[k] - y[k]) * (x[k] - y[k]), den += x[k] * x[k];
  EXPECT_LT(std::sqrt(num / den), 1e-5);
  // The double solve is accurate: residual of A x = b.
  symmetric_multiply(model.pattern(), values.data(), x.data(), r.data());
  double res = 0.0, bn = 0.0;
  for (std::size_t k = 0; k < b.size(); ++k) res += (r[k] - b[k]) * (r[k] - b[k]), bn += b[k] * b[k];
  EXPECT_LT(std::sqrt(res / bn), 1e-10);
}

TEST(LinearSolver, IndefiniteMatrixIsReported) {
  SymmetricPattern p;
  p.n = 2;
  p.col_offsets = {0, 2, 3};
  p.row_indices = {0, 1, 1};
  const std::vector<double> values = {1.0, 2.0, 1.0};  // [[1, 2], [2, 1]]: eigenvalues 3, -1
  SparseCholesky factor(p);
  try {
    factor.factorize(values.data());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not positive definite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pdamp::fem
