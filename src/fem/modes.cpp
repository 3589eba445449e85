#include "fem/modes.hpp"

#include "core/error.hpp"
#include "fem/sparse_cholesky.hpp"

#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace pdamp::fem {

namespace {

/// y = (K - sigma M)^-1 x with CHOLMOD; the shift is set by Spectra through set_shift.
class ShiftInvertOp {
 public:
  using Scalar = double;
  ShiftInvertOp(const StructuralModel& model, const std::vector<double>& stiffness,
                const std::vector<double>& added_mass)
      : model_(model), stiffness_(stiffness), added_mass_(added_mass), factor_(model.pattern()) {}
  Eigen::Index rows() const { return model_.n_free_dofs(); }
  Eigen::Index cols() const { return model_.n_free_dofs(); }
  void set_shift(double sigma) {
    std::vector<double> values(stiffness_.size());
    const auto& mass = model_.mass_values();
    for (std::size_t p = 0; p < values.size(); ++p) values[p] = stiffness_[p] - sigma * mass[p];
    if (!added_mass_.empty()) {
      // The diagonal of free column q is its first entry (lower triangle, rows sorted).
      const auto free_to_full = model_.free_to_full();
      const SymmetricPattern& pattern = model_.pattern();
      for (std::size_t q = 0; q < free_to_full.size(); ++q)
        values[pattern.col_offsets[q]] -= sigma * added_mass_[free_to_full[q]];
    }
    factor_.factorize(values.data());
  }
  void perform_op(const double* x_in, double* y_out) const { factor_.solve(x_in, y_out); }

 private:
  const StructuralModel& model_;
  const std::vector<double>& stiffness_;
  const std::vector<double>& added_mass_;
  mutable SparseCholesky factor_;
};

/// y = M x on the free DOFs.
class MassOp {
 public:
  using Scalar = double;
  MassOp(const StructuralModel& model, const std::vector<double>& added_mass)
      : model_(model), added_mass_(added_mass), x_full_(model.n_full_dofs()), y_full_(model.n_full_dofs()) {}
  Eigen::Index rows() const { return model_.n_free_dofs(); }
  Eigen::Index cols() const { return model_.n_free_dofs(); }
  void perform_op(const double* x_in, double* y_out) const {
    model_.scatter_free({x_in, static_cast<std::size_t>(model_.n_free_dofs())}, x_full_);
    model_.apply_mass(x_full_, y_full_);
    for (std::size_t k = 0; k < added_mass_.size(); ++k) y_full_[k] += added_mass_[k] * x_full_[k];
    model_.gather_free(y_full_, {y_out, static_cast<std::size_t>(model_.n_free_dofs())});
  }

 private:
  const StructuralModel& model_;
  const std::vector<double>& added_mass_;
  mutable std::vector<double> x_full_, y_full_;
};

}  // namespace

ModesResult natural_frequencies(const StructuralModel& model, const ModesParams& params) {
  const int n_free = model.n_free_dofs();
  PDAMP_REQUIRE(params.n_modes >= 1 && params.n_modes < n_free, "modes.count: {}, must be in [1, {}]",
                params.n_modes, n_free - 1);
  int ncv = params.n_lanczos_vectors > 0 ? params.n_lanczos_vectors : std::max(2 * params.n_modes + 1, 20);
  ncv = std::min(ncv, n_free);
  PDAMP_REQUIRE(ncv > params.n_modes, "modes: {} Lanczos vectors, must exceed the {} modes", ncv,
                params.n_modes);

  std::vector<double> stiffness(model.pattern().n_nonzeros(), 0.0);
  const std::vector<double> zero(model.n_full_dofs(), 0.0);
  model.add_tangent(zero, 1.0, stiffness);
  PDAMP_REQUIRE(
      params.added_mass.empty() || static_cast<std::int32_t>(params.added_mass.size()) == model.n_full_dofs(),
      "modes: added mass of {} DOFs, expected {}", params.added_mass.size(), model.n_full_dofs());
  ShiftInvertOp op(model, stiffness, params.added_mass);
  MassOp mass_op(model, params.added_mass);
  Spectra::SymGEigsShiftSolver<ShiftInvertOp, MassOp, Spectra::GEigsMode::ShiftInvert> solver(
      op, mass_op, params.n_modes, ncv, params.shift);
  solver.init();
  const int n_converged =
      static_cast<int>(solver.compute(Spectra::SortRule::LargestMagn, params.max_iterations, params.tolerance,
                                      Spectra::SortRule::SmallestAlge));
  PDAMP_REQUIRE(solver.info() == Spectra::CompInfo::Successful && n_converged == params.n_modes,
                "modes: Spectra converged {} of {} eigenvalues in {} iterations; try more Lanczos vectors",
                n_converged, params.n_modes, params.max_iterations);
  const Eigen::VectorXd eigenvalues = solver.eigenvalues();
  ModesResult result;
  std::vector<int> order(params.n_modes);
  for (int i = 0; i < params.n_modes; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return eigenvalues[a] < eigenvalues[b]; });
  Eigen::MatrixXd vectors;
  if (params.with_shapes) vectors = solver.eigenvectors();
  for (const int i : order) {
    result.eigenvalues.push_back(eigenvalues[i]);
    result.frequencies_hz.push_back(std::sqrt(std::max(0.0, eigenvalues[i])) / (2.0 * std::numbers::pi));
    if (params.with_shapes) {
      std::vector<double> full(model.n_full_dofs());
      const Eigen::VectorXd v = vectors.col(i);
      model.scatter_free({v.data(), static_cast<std::size_t>(n_free)}, full);
      result.shapes.push_back(std::move(full));
    }
  }
  return result;
}

double first_natural_frequency(const StructuralModel& model) {
  ModesParams params;
  params.n_modes = 1;
  params.tolerance = 1e-8;
  try {
    return natural_frequencies(model, params).frequencies_hz.front();
  } catch (const Error&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace pdamp::fem
