#pragma once
// Two-way coupling of the powder and the structure by a Dirichlet-Neumann fixed-point iteration per time
// step (docs/model.md section 4). The powder is the Dirichlet partition: it sees the interface (the cavity
// faces) at trial displacements d_ps and returns forces; the structure is the Neumann partition: it takes
// those forces and returns new interface displacements. Per step:
//
//   predict d_ps^1 (constant d_n, or d_n + dt v_n + dt^2/2 a_n)
//   for k = 1, 2, ...
//     f^k       = P(d_ps^k)       particle-face contacts with the faces at d_ps^k   (FaceContactField)
//     d^{k+1}   = S^-1(f^k)       generalized-alpha step with f^k at t_{n+1}         (StructuralDynamics)
//     r^k       = d^{k+1} - d_ps^k; converged if |r^k|_2 / (dt sqrt(n_dof_ps)) < epsilon
//     d_ps^{k+1} = d_ps^k + omega_k r^k   (omega = 1, a fixed factor, or Aitken's)
//
// Every iteration is a retry of the same step: the particle field restarts from the start-of-step state.
// Velocity Verlet makes this cheap: the drift to x_{n+1} and the half-step velocities come from the start
// state alone, and so do the particle-particle and plane-wall forces, so the engine's begin_step() runs
// once per step and only the face contacts, which start from their committed histories, are evaluated per
// iteration. `full_reevaluation` instead restores the whole engine from a copy and repeats begin_step() in
// every iteration; it is the reference the shortcut is tested against.
//
// On convergence the structure commits the solution for f^k and the powder ends its step with f^k; the
// interface forces enter the generalized-alpha balance like any external force, weighted
// (1 - alpha_f) at t_{n+1} and alpha_f at t_n.
//
// Multi-rate stepping (`substeps` = m > 1): one structural step of h = m dt spans m powder steps of dt. In
// iteration k the powder runs its m steps from the start-of-step state with the faces moving linearly from
// d_n to d_ps^k, at the constant velocity (d_ps^k - d_n) / h, and f^k is the mean face force over the step
// by the trapezoidal rule over its m + 1 evaluations (the first is the last of the step before): the impulse
// velocity Verlet gives the particles over the step, divided by h. The structure takes
// it as the step's mean force (fem::InterfaceTiming::kStepMean), not as a force at t_{n+1}. The criterion
// uses h in place of dt, the predictor d_n + h v_n + h^2/2 a_n. A retry restores the powder and its face
// contacts from copies taken at the start of the step, so every iteration replays the same m steps. The work
// the faces do on the particles over the step, sum_j (f_{j-1} + f_j) / 2 . (d_ps - d_n) / m = f^k . (d_ps -
// d_n), is the structure's work with f^k held over the step, which is how it books it. m = 1 is the
// single-rate step above.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coupling/face_contact.hpp"
#include "coupling/interface_iteration.hpp"
#include "dem/dem_system.hpp"
#include "fem/dynamics.hpp"

namespace pdamp::coupling {

/// What one coupled step did.
struct CouplingStepReport {
  int iterations = 0;
  double criterion = 0.0;         ///< the last |r|_2 / (dt sqrt(n_dof_ps)) [m/s]
  bool at_cap = false;            ///< accepted at the iteration cap (continue_at_max)
  int structural_iterations = 0;  ///< Newton iterations over all coupling iterations
};

/// Iteration counts since the start.
struct CouplingStatistics {
  std::int64_t n_steps = 0;
  std::int64_t n_iterations = 0;
  int max_iterations = 0;
  std::int64_t n_steps_at_cap = 0;
  double particle_seconds = 0.0;   ///< begin_step, finish_step
  double face_seconds = 0.0;       ///< particle-face contacts
  double structure_seconds = 0.0;  ///< solve_step, commit_step
  double restore_seconds = 0.0;    ///< multi-rate: copies of the powder and face state for retries
  double mean_iterations() const { return n_steps > 0 ? double(n_iterations) / double(n_steps) : 0.0; }
};

/// Energy exchanged through the interface, accumulated [J].
struct InterfaceEnergy {
  double work_on_structure = 0.0;  ///< trapezoid work of the nodal interface forces on the structure
  double work_on_particles = 0.0;  ///< work the faces' motion did on the particles (booked as wall work)
};

class CoupledSystem {
 public:
  /// Couples `powder` and `structure` (both owned by the caller and used in place) through `interface`, the
  /// cavity faces. Evaluates the face contacts of the initial state and adds them to both: to the particles'
  /// initial accelerations and, as the interface force at t_0, to the structure's initial state (which is
  /// reset to rest at t = 0).
  CoupledSystem(dem::DemSystem& powder, fem::StructuralDynamics& structure, InterfaceSurface interface,
                const CouplingParams& params, double face_friction = -1.0);

  /// One coupled step: one structural step, `substeps` powder steps. Throws pdamp::Error with the step, time
  /// and criterion at the iteration cap unless continue_at_max is set (then report().at_cap).
  const CouplingStepReport& step();

  const CouplingStepReport& report() const { return report_; }
  const CouplingStatistics& statistics() const { return statistics_; }
  /// Clears the statistics and the face contacts' timings (a benchmark's warm-up).
  void reset_statistics() {
    statistics_ = {};
    faces_.reset_timings();
  }
  const InterfaceEnergy& interface_energy() const { return interface_energy_; }
  const FaceContactField& faces() const { return faces_; }
  const CouplingParams& params() const { return params_; }
  dem::DemSystem& powder() { return powder_; }
  const dem::DemSystem& powder() const { return powder_; }
  const fem::StructuralDynamics& structure() const { return structure_; }

  /// The powder's ledger with the face contacts included (their springs, dissipation and wall work).
  dem::EnergyLedger powder_energy() const;
  /// Full-size nodal interface force on the structure at the current (committed) step [N].
  const std::vector<double>& interface_force() const { return interface_force_; }
  /// Largest overlap over particle pairs, plane walls and faces [m].
  double max_overlap() const;
  /// Touching contacts per particle index, faces included.
  std::vector<int> contact_counts() const;

  /// Reads or writes the whole coupled state between steps (core/archive.hpp): the powder, the structure, the
  /// face contacts, the interface force and the iteration's history, the statistics and energies. A system
  /// built from the same case and given the archive steps on bit for bit (CheckpointTest).
  template <class Archive>
  void archive_state(Archive& a) {
    powder_.archive_state(a);
    structure_.archive_state(a);
    faces_.archive_state(a);
    a("coupling.report", report_), a("coupling.statistics", statistics_),
        a("coupling.energy", interface_energy_);
    a("coupling.interface_force", interface_force_), a("coupling.trial_force", trial_force_);
    a("coupling.node_position", node_position_), a("coupling.node_step", node_step_);
    a("coupling.d_start", d_start_), a("coupling.d_ps", fixed_point_.d_ps),
        a("coupling.d_new", fixed_point_.d_new);
    a("coupling.residual", fixed_point_.residual),
        a("coupling.residual_before", fixed_point_.residual_before);
    a("coupling.node_force_sum", node_force_sum_);
  }

 private:
  void evaluate_faces(const std::vector<double>& d_ps, double history_dt);
  /// Multi-rate: the powder's `substeps` steps with the faces moving linearly from d_start_ to d_ps; the mean
  /// interface force into trial_force_, the faces' work on the particles into *wall_work.
  void run_substeps(const std::vector<double>& d_ps, double* wall_work);
  /// Iteration k's fixed-point update from the structure's trial solution.
  bool check_convergence(int k, double scale);
  fem::InterfaceTiming interface_timing() const {
    return params_.substeps > 1 ? fem::InterfaceTiming::kStepMean : fem::InterfaceTiming::kAtStepEnd;
  }
  void fail_unconverged();
  const CouplingStepReport& substepped_step();
  void accept(double step_wall_work);

  dem::DemSystem& powder_;
  fem::StructuralDynamics& structure_;
  CouplingParams params_;
  FaceContactField faces_;
  CouplingStepReport report_;
  CouplingStatistics statistics_;
  InterfaceEnergy interface_energy_;
  std::vector<double> interface_force_, trial_force_;
  std::vector<Vec3> node_position_, node_step_;
  std::vector<double> d_start_;
  FixedPoint fixed_point_;
  std::vector<Vec3> node_force_sum_;
  std::unique_ptr<dem::DemSystem> saved_powder_;  // multi-rate: the start-of-step states for retries
  std::unique_ptr<FaceContactField> saved_faces_;
};

}  // namespace pdamp::coupling
