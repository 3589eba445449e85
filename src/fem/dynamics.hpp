#pragma once
// Nonlinear structural dynamics: generalized-alpha (generalized_alpha.hpp) with Newton-Raphson on the
// free DOFs, K_eff = (1-alpha_m)/(beta dt^2) M + (1-alpha_f) K_T (+ (1-alpha_f) gamma/(beta dt) C).
//
// Factor reuse (modified Newton with automatic refactorisation): the CHOLMOD factor of K_eff is kept
// across iterations and steps while Newton contracts fast; it is rebuilt at the current iterate when
// the residual contraction ratio of an iteration exceeds `refactor_contraction`, or when a step needs
// more than `refactor_iterations` iterations. The converged state is defined by the residual (always
// evaluated exactly, from the internal force at the current iterate) and the tolerances, so the factor
// only changes the path, not the answer (FactorReuse test: against full Newton).
//
// Convergence (both must hold at iteration k >= 1):
//   residual:  ||r_k|| <= max(residual_tolerance * f_ref, residual_floor),
//              f_ref = max(||F_ext weighted||, ||M a weighted||, ||F_int weighted||) on the free DOFs;
//   increment: min(||delta_k||, theta_k/(1-theta_k) ||delta_k||) <= max(increment_tolerance ||d_{n+1}||,
//              increment_floor), theta_k = ||r_k||/||r_{k-1}|| the observed contraction; theta/(1-theta)
//              ||delta_k|| estimates the remaining displacement error of a linearly converging
//              iteration (Hairer & Wanner, Solving ODEs II, sec. IV.8). All norms Euclidean.
//
// Coupling interface: solve_step(f_interface) solves step n -> n+1 from the committed state with the
// nodal interface force f_interface(t_{n+1}) added to the external force, without committing; it may be
// called any number of times (each call restarts from the committed state). commit_step() accepts the
// last solution; the interface force then becomes the t_n force of the next step, entering the balance
// as (1-alpha_f) F(t_{n+1}) + alpha_f F(t_n) like every external force.
// InterfaceTiming::kStepMean instead takes f_interface as the mean force over the step (an impulse / dt,
// as a multi-rate powder delivers it): it enters the balance at t_{n+1-alpha_f} with weight 1 and is not
// carried into the next step, and its work is f_interface . (d_{n+1} - d_n). A mean force is centred at
// t_{n+1/2}, within (alpha_f - 1/2) dt = 0.06 dt of the balance point for rho_inf = 0.8, where the
// alpha_f-weighted mix of the means of two steps would lag it by alpha_f dt.
//
// Energies per state: kinetic 0.5 v.M v, strain int (S:E)/2 dV, and the external work by the
// trapezoidal rule W_{n+1} = W_n + (F_ext(t_n) + F_ext(t_{n+1}))/2 . (d_{n+1} - d_n) (interface forces
// included). The method's own numerical dissipation (rho_inf < 1) is what is left in
// W - kinetic - strain.
#include "core/error.hpp"
#include "fem/generalized_alpha.hpp"
#include "fem/sparse_cholesky.hpp"
#include "fem/structure.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace pdamp::fem {

enum class Predictor {
  kConstantDisplacement,  ///< d^0 = d_n
  kTaylor,                ///< d^0 = d_n + dt v_n + dt^2/2 a_n
};

struct NewtonParams {
  double residual_tolerance =
      1e-2;  ///< relative to f_ref; the increment criterion governs accuracy (docs/fem.md)
  double residual_floor = 1e-9;       ///< N, absolute
  double increment_tolerance = 1e-5;  ///< estimated displacement error, relative to ||d_{n+1}||
  double increment_floor = 1e-15;     ///< m, absolute
  int max_iterations = 25;
  bool reuse_factor = true;           ///< false: full Newton, a new factor every iteration
  double refactor_contraction = 0.1;  ///< refactor when ||r_k||/||r_{k-1}|| exceeds this
  int refactor_iterations = 4;        ///< refactor when a step needs more iterations than this
  Predictor predictor = Predictor::kTaylor;
};

struct DynamicsParams {
  double dt = 2.5e-6;  ///< s
  double rho_inf = 0.8;
  NewtonParams newton;
  /// K_eff's factor. By default solved in mixed precision (single-precision factor, double
  /// accumulation): Newton evaluates the residual exactly in double, so the factor's precision only
  /// affects the contraction rate, not the converged answer (FactorPrecision test).
  CholeskyOptions cholesky{.mixed_precision_solve = true};
};

/// The structure's state at one time. Fields are full-size, node-major (3 n + i), Dirichlet DOFs zero.
struct StructureState {
  std::int64_t step = 0;
  double time = 0.0;                   ///< s
  std::vector<double> displacement;    ///< m
  std::vector<double> velocity;        ///< m/s
  std::vector<double> acceleration;    ///< m/s^2
  std::vector<double> internal_force;  ///< F_int(d) [N]
  std::vector<double> external_force;  ///< surface loads + gravity + interface force at `time` [N]
  double kinetic_energy = 0.0;         ///< J
  double strain_energy = 0.0;          ///< J
  double external_work = 0.0;          ///< J, accumulated since the initial state

  Vec3 node_displacement(std::int32_t node) const;
  Vec3 node_velocity(std::int32_t node) const;
  /// Empty while every displacement and velocity is finite; else which is not: "the displacement of DOF 12
  /// (node 4, component x) is nan" (a run stops on it, docs/reliability.md).
  std::string first_non_finite() const;

  template <class Archive>
  void archive_state(Archive& a) {
    a("structure.step", step), a("structure.time", time), a("structure.displacement", displacement);
    a("structure.velocity", velocity), a("structure.acceleration", acceleration);
    a("structure.internal_force", internal_force), a("structure.external_force", external_force);
    a("structure.kinetic_energy", kinetic_energy), a("structure.strain_energy", strain_energy);
    a("structure.external_work", external_work);
  }
};

/// How solve_step() and set_initial_state() read the interface force (see the header).
enum class InterfaceTiming {
  kAtStepEnd,  ///< the force at t_{n+1}, weighted like every external force
  kStepMean,   ///< the mean force over the step, with weight 1 at the balance point
};

/// What one call of solve_step did.
struct StepReport {
  int iterations = 0;
  int factorizations = 0;
  std::vector<double> relative_residuals;  ///< ||r_k|| / f_ref, k = 0 (predictor), 1, ...
  std::vector<double> increments;          ///< ||delta_k|| [m], k = 1, ...
};

/// Accumulated wall-clock time by phase and counts, since construction or reset_statistics().
struct SolverStatistics {
  double internal_force_seconds = 0.0;
  double tangent_seconds = 0.0;  ///< K_eff assembly
  double factorize_seconds = 0.0;
  double solve_seconds = 0.0;
  double step_seconds = 0.0;  ///< total inside solve_step and commit_step
  std::int64_t n_steps = 0, n_iterations = 0, n_force_evaluations = 0, n_factorizations = 0;
};

class StructuralDynamics {
 public:
  /// Starts at rest (d = v = 0) at t = 0, with the consistent initial acceleration.
  StructuralDynamics(const StructuralModel& model, const DynamicsParams& params);
  ~StructuralDynamics();

  /// Resets the state to displacement d and velocity v (full-size; empty spans mean zero) at time t,
  /// with the acceleration from M a = F_ext(t) + f_interface - F_int(d) - C v.
  /// With kStepMean the interface force enters only the initial acceleration, not external_force.
  void set_initial_state(std::span<const double> d, std::span<const double> v, double t = 0.0,
                         std::span<const double> interface_force = {},
                         InterfaceTiming timing = InterfaceTiming::kAtStepEnd);

  /// Solves step n -> n+1 from the committed state with the interface force at t_{n+1} (full-size
  /// nodal forces [N]; empty = zero). Does not commit; the result is trial(). Throws pdamp::Error with
  /// the step, time and residual history if Newton does not converge (the committed state is kept).
  const StepReport& solve_step(std::span<const double> interface_force = {},
                               InterfaceTiming timing = InterfaceTiming::kAtStepEnd);
  /// Makes the last trial the committed state.
  void commit_step();
  /// solve_step + commit_step.
  const StepReport& advance(std::span<const double> interface_force = {});

  const StructureState& state() const { return committed_; }
  const StructureState& trial() const { return trial_; }
  bool has_trial() const { return has_trial_; }
  const StructuralModel& model() const { return model_; }
  const DynamicsParams& params() const { return params_; }
  const GeneralizedAlpha& method() const { return method_; }
  const SolverStatistics& statistics() const { return statistics_; }
  void reset_statistics() { statistics_ = {}; }
  /// The CHOLMOD factor (analysed at construction): nonzeros, ordering, timings.
  const SparseCholesky& factor() const { return *factor_; }
  /// Reads or writes the committed state and the solver's history (core/archive.hpp): the displacement at
  /// which the reused factor was built (a reader rebuilds that factor, so that the next steps take the same
  /// Newton path), the statistics and the last step's report. Between steps only.
  template <class Archive>
  void archive_state(Archive& a);

 private:
  const StructuralModel& model_;
  DynamicsParams params_;
  GeneralizedAlpha method_;
  StructureState committed_, trial_;
  bool has_trial_ = false;
  double start_time_ = 0.0;
  std::unique_ptr<SparseCholesky> factor_;
  bool factor_valid_ = false;
  std::vector<double> keff_values_, k0_values_;
  std::vector<double> factor_displacement_;  ///< d at which the current factor was built
  InternalForceWorkspace workspace_;
  StepReport report_;
  SolverStatistics statistics_;
  // scratch, full-size unless named _free
  std::vector<double> weighted_external_, weighted_acceleration_, inertia_, damping_force_, velocity_mix_;
  std::vector<double> residual_free_, increment_free_, scratch_free_, scratch2_free_;
  std::vector<double> mean_force_;  // kStepMean: the interface force of the step being solved, else empty

  void evaluate_internal_force(std::span<const double> d, std::span<double> f, double* energy);
  void refactor(std::span<const double> d);
  double residual(const StructureState& start, StructureState& next, double* f_ref);
  void damping_force(std::span<const double> v, std::span<double> f);
};

template <class Archive>
void StructuralDynamics::archive_state(Archive& a) {
  PDAMP_REQUIRE(!has_trial_, "structure: a state is archived between steps only");
  committed_.archive_state(a);
  a("structure.start_time", start_time_), a("structure.factor_valid", factor_valid_);
  a("structure.factor_displacement", factor_displacement_);
  if constexpr (Archive::kReading) {
    if (factor_valid_) refactor(factor_displacement_);
  }
  a("structure.statistics", statistics_);
  a("structure.report.iterations", report_.iterations),
      a("structure.report.factorizations", report_.factorizations);
  a("structure.report.relative_residuals", report_.relative_residuals);
  a("structure.report.increments", report_.increments);
}

}  // namespace pdamp::fem
