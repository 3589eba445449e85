// Time per structural time step of the paper's beam (docs/model.md section 5: 20 x 20 x 132 mm, cavity
// 18 x 18 x 110 mm from z = 2 mm, h = 1 mm, steel, dt = 2.5e-6 s, rho_inf = 0.8) in free oscillation.
// The beam starts from its static deflection under the 264 N side load, released at t = 0, so every
// timed step is a free-oscillation step at the amplitude of the real case (tip ~0.1 mm).
//
// Usage: bench_fem_step [n_timed_steps=200] [element_size_mm=1]
// Run with OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1, and with 2. Prints medians over the timed steps.
#include "fem/dynamics.hpp"
#include "fem/mesh.hpp"
#include "fem/modes.hpp"
#include "fem/structure.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <string>
#include <vector>

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pdamp::fem;
  const int n_timed = argc > 1 ? std::atoi(argv[1]) : 200;
  const double h = (argc > 2 ? std::atof(argv[2]) : 1.0) * 1e-3;
  const BlasInfo blas = blas_info();  // before any factor object sets OpenBLAS to one thread for solves
  const int n_warmup = std::getenv("PDAMP_WARMUP") ? std::atoi(std::getenv("PDAMP_WARMUP")) : 20;

  BoxMeshParams mesh_params;
  mesh_params.element_size = h;
  auto start = std::chrono::steady_clock::now();
  Mesh mesh = make_box_mesh(mesh_params);
  const double mesh_seconds = seconds(start);

  // Static deflection under the side load (held constant), from K_0 d = F.
  StructureParams loaded = paper_beam_params();
  loaded.surface_loads[0].curve = TimeCurve::constant(1.0);
  start = std::chrono::steady_clock::now();
  const StructuralModel loaded_model(mesh, loaded);
  const double model_seconds = seconds(start);
  std::vector<double> f(loaded_model.n_full_dofs()), f_free(loaded_model.n_free_dofs());
  loaded_model.external_force(0.0, f);
  loaded_model.gather_free(f, f_free);
  std::vector<double> k0(loaded_model.pattern().n_nonzeros(), 0.0);
  const std::vector<double> zero(loaded_model.n_full_dofs(), 0.0);
  loaded_model.add_tangent(zero, 1.0, k0);
  std::vector<double> d_free(f_free.size()), d_static(f.size());
  std::vector<double> solve_double_ms, solve_mixed_ms;
  double mixed_error = 0.0;
  {
    SparseCholesky k0_factor(loaded_model.pattern());
    k0_factor.factorize(k0.data());
    k0_factor.solve(f_free.data(), d_free.data());
    // The two triangular-solve implementations on the same matrix, alternating.
    CholeskyOptions mixed_options;
    mixed_options.mixed_precision_solve = true;
    SparseCholesky k0_mixed(loaded_model.pattern(), mixed_options);
    k0_mixed.factorize(k0.data());
    std::vector<double> x(f_free.size());
    for (int k = 0; k < 7; ++k) {
      auto t0 = std::chrono::steady_clock::now();
      k0_factor.solve(f_free.data(), x.data());
      solve_double_ms.push_back(1e3 * seconds(t0));
      t0 = std::chrono::steady_clock::now();
      k0_mixed.solve(f_free.data(), x.data());
      solve_mixed_ms.push_back(1e3 * seconds(t0));
    }
    double num = 0.0, den = 0.0;
    for (std::size_t q = 0; q < x.size(); ++q)
      num += (x[q] - d_free[q]) * (x[q] - d_free[q]), den += d_free[q] * d_free[q];
    mixed_error = std::sqrt(num / den);
  }
  loaded_model.scatter_free(d_free, d_static);

  StructureParams free_params = paper_beam_params();
  free_params.surface_loads.clear();
  const StructuralModel model(mesh, free_params);
  const std::int32_t monitor = mesh.single_node("monitor");
  DynamicsParams params;
  params.dt = 2.5e-6;
  params.rho_inf = 0.8;
  if (std::getenv("PDAMP_FULL_NEWTON")) params.newton.reuse_factor = false;
  if (const char* o = std::getenv("PDAMP_ORDERINGS")) params.cholesky.n_orderings = std::atoi(o);
  if (std::getenv("PDAMP_DOUBLE_SOLVE")) params.cholesky.mixed_precision_solve = false;
  if (const char* r = std::getenv("PDAMP_RTOL")) params.newton.residual_tolerance = std::atof(r);
  if (const char* r = std::getenv("PDAMP_DTOL")) params.newton.increment_tolerance = std::atof(r);
  std::FILE* monitor_out =
      std::getenv("PDAMP_MONITOR_OUT") ? std::fopen(std::getenv("PDAMP_MONITOR_OUT"), "w") : nullptr;
  StructuralDynamics dynamics(model, params);
  dynamics.set_initial_state(d_static, {}, 0.0);

  for (int n = 0; n < n_warmup; ++n) dynamics.advance();
  const double factorize_seconds = dynamics.factor().last_factorize_seconds();
  const double tangent_seconds = dynamics.statistics().tangent_seconds /
                                 std::max<std::int64_t>(1, dynamics.statistics().n_factorizations);

  std::vector<double> total, force, tangent_factor, solve, rest, iterations;
  std::int64_t n_factorizations = 0;
  for (int n = 0; n < n_timed; ++n) {
    const SolverStatistics before = dynamics.statistics();
    const auto step_start = std::chrono::steady_clock::now();
    const StepReport& report = dynamics.advance();
    const double t_step = seconds(step_start);
    const SolverStatistics& after = dynamics.statistics();
    const double t_force = after.internal_force_seconds - before.internal_force_seconds;
    const double t_factor =
        after.tangent_seconds - before.tangent_seconds + after.factorize_seconds - before.factorize_seconds;
    const double t_solve = after.solve_seconds - before.solve_seconds;
    total.push_back(1e3 * t_step);
    force.push_back(1e3 * t_force);
    tangent_factor.push_back(1e3 * t_factor);
    solve.push_back(1e3 * t_solve);
    rest.push_back(1e3 * (t_step - t_force - t_factor - t_solve));
    iterations.push_back(report.iterations);
    if (monitor_out)
      fmt::print(monitor_out, "{:.9e} {:.17e}\n", dynamics.state().time,
                 dynamics.state().node_displacement(monitor).x);
    if (std::getenv("PDAMP_BENCH_VERBOSE") && n < 5) {
      fmt::print("step {}: residuals", n);
      for (double r : report.relative_residuals) fmt::print(" {:.2e}", r);
      fmt::print(" | increments");
      for (double r : report.increments) fmt::print(" {:.2e}", r);
      fmt::print(" | ||d|| {:.3e}\n",
                 std::sqrt(std::inner_product(dynamics.state().displacement.begin(),
                                              dynamics.state().displacement.end(),
                                              dynamics.state().displacement.begin(), 0.0)));
    }
    n_factorizations += report.factorizations;
  }

  fmt::print("pdamp bench_fem_step: paper beam, h = {} mm, dt = {} s, rho_inf = {}\n", h * 1e3, params.dt,
             params.rho_inf);
  fmt::print("threads: OpenMP {}, OpenBLAS {} in factorisations, 1 in solves ({}{})\n", omp_get_max_threads(),
             blas.n_threads, blas.is_openblas ? "OpenBLAS " : "NOT OpenBLAS: ", blas.library);
  if (blas.is_openblas) fmt::print("openblas config: {}\n", blas.openblas_config);
  fmt::print("elements {}, nodes {}, free DOFs {}, distinct element geometries {}\n", model.n_elements(),
             model.n_nodes(), model.n_free_dofs(), model.n_distinct_geometries());
  fmt::print("mesh {:.3f} s, model set-up {:.3f} s, CHOLMOD analyse {:.3f} s ({} ordering)\n", mesh_seconds,
             model_seconds, dynamics.factor().analyse_seconds(), dynamics.factor().ordering_name());
  fmt::print("solve: {}\n", dynamics.factor().mixed_precision()
                                ? "mixed precision (single-precision factor, pdamp supernodal solve)"
                                : "double precision (CHOLMOD)");
  fmt::print("nnz(K_eff lower) {}, nnz(L) {}, factorisation {:.1f} ms ({:.2f} Gflop)\n",
             model.pattern().n_nonzeros(), dynamics.factor().factor_nonzeros(), 1e3 * factorize_seconds,
             dynamics.factor().factor_flops() * 1e-9);
  fmt::print(
      "one solve with K_0's factor: double (CHOLMOD) {:.2f} ms, mixed precision {:.2f} ms (relative "
      "difference {:.1e})\n",
      median(solve_double_ms), median(solve_mixed_ms), mixed_error);
  fmt::print("K_eff assembly (tangent + mass, colours in parallel): {:.1f} ms\n", 1e3 * tangent_seconds);
  fmt::print("static tip deflection ux = {:.6e} m\n", d_static[3 * monitor]);
  fmt::print(
      "timed steps {} (after {} warm-up), Newton iterations per step: median {}, mean {:.2f}, "
      "refactorisations {}\n",
      n_timed, n_warmup, median(iterations),
      std::accumulate(iterations.begin(), iterations.end(), 0.0) / iterations.size(), n_factorizations);
  fmt::print(
      "median ms/step: total {:.2f} | internal force {:.2f} | tangent+factorise {:.2f} | solve {:.2f} | "
      "rest {:.2f}\n",
      median(total), median(force), median(tangent_factor), median(solve), median(rest));
  fmt::print("mean   ms/step: total {:.2f}\n",
             std::accumulate(total.begin(), total.end(), 0.0) / total.size());
  if (monitor_out) std::fclose(monitor_out);
  return 0;
}
