#pragma once
// The coupled damper with its powder on several MPI ranks (docs/scaling.md, "The coupled damper on N
// ranks"). The iteration is CoupledSystem's (coupled_system.hpp); what differs is where each part lives:
//  - the powder is a DistributedDem; each rank evaluates the particle-face contacts of the particles it
//    owns, against the whole interface (every rank holds the interface's faces and nodes, not the mesh's
//    volume), and the contacts' histories move with their particles when a particle changes rank;
//  - the structure lives on rank 0 alone: the ranks' interface node forces are gathered there and summed
//    in rank order, rank 0 solves, evaluates the criterion and relaxes, and broadcasts the next trial
//    displacements with the verdict, so that every rank takes the same decision from the same bits;
//  - each rank sends its node forces as a sparse list (node, force) or as the dense interface vector,
//    whichever is smaller for it at that iteration.
// The face velocities are those of the trial displacements over the step, (d_ps - d_n) / dt, as in one
// process: the broadcast of the trial displacements carries them.
#include <cstdint>
#include <memory>
#include <vector>

#include "core/communicator.hpp"
#include "coupling/coupled_system.hpp"
#include "dem/distributed_system.hpp"

namespace pdamp::coupling {

/// What the interface reductions sent, summed over the steps (this rank's share).
struct InterfaceReductionStatistics {
  std::int64_t n_reductions = 0;
  std::int64_t n_sparse = 0;      ///< reductions this rank sent as a sparse list
  std::int64_t bytes_sent = 0;    ///< what this rank sent
  std::int64_t bytes_dense = 0;   ///< what it would have sent as dense vectors
  std::int64_t nodes_loaded = 0;  ///< interface nodes with a force from this rank, summed over reductions
};

class DistributedCoupledSystem final : public dem::RedistributionListener {
 public:
  /// `structure` is rank 0's (nullptr on the others); `interface` is the same on every rank. Evaluates the
  /// initial face contacts as CoupledSystem does.
  DistributedCoupledSystem(const Communicator& comm, dem::DistributedDem& powder,
                           fem::StructuralDynamics* structure, InterfaceSurface interface,
                           const CouplingParams& params, double face_friction = -1.0);
  ~DistributedCoupledSystem() override;
  DistributedCoupledSystem(const DistributedCoupledSystem&) = delete;
  DistributedCoupledSystem& operator=(const DistributedCoupledSystem&) = delete;

  /// One coupled step on every rank (collective).
  const CouplingStepReport& step();

  /// The same on every rank.
  const CouplingStepReport& report() const { return report_; }
  /// This rank's timings; the counts are the same on every rank.
  const CouplingStatistics& statistics() const { return statistics_; }
  const InterfaceReductionStatistics& reduction_statistics() const { return reduction_; }
  /// Summed over the ranks (collective).
  InterfaceEnergy interface_energy() const;
  dem::EnergyLedger powder_energy() const;
  double max_overlap() const;
  /// Touching contacts of each owned particle, faces included, in the order of owned_particles()
  /// (collective).
  std::vector<int> owned_contact_counts() const;
  /// Rank 0's structure (nullptr elsewhere).
  const fem::StructuralDynamics* structure() const { return structure_; }
  const dem::DistributedDem& powder() const { return powder_; }
  const FaceContactField& faces() const { return faces_; }
  /// Particles whose face contacts this rank sent to another rank at a redistribution, since the start.
  std::int64_t n_face_contacts_moved() const { return n_face_contacts_moved_; }
  /// The structure's time and step, on every rank.
  double time() const { return time_; }
  std::int64_t step_count() const { return statistics_.n_steps; }

  /// Reads or writes this rank's whole coupled state between steps (core/archive.hpp): its powder and face
  /// contacts, rank 0's structure, the iteration's state. On the same ranks, built from the same case, it
  /// steps on bit for bit (a decomposed run's checkpoints, one file per rank).
  template <class Archive>
  void archive_state(Archive& a) {
    powder_.archive_state(a);
    if (structure_) structure_->archive_state(a);
    faces_.archive_state(a);
    if constexpr (Archive::kReading) faces_.restore_excluded(powder_.engine().ghost_flags());
    a("coupling.report", report_), a("coupling.statistics", statistics_), a("coupling.reduction", reduction_);
    a("coupling.energy", interface_energy_), a("coupling.time", time_);
    a("coupling.face_contacts_moved", n_face_contacts_moved_);
    a("coupling.interface_force", interface_force_), a("coupling.trial_force", trial_force_);
    a("coupling.node_position", node_position_), a("coupling.node_step", node_step_);
    a("coupling.node_force_sum", node_force_sum_), a("coupling.d_start", d_start_);
    a("coupling.d_ps", fixed_point_.d_ps), a("coupling.d_new", fixed_point_.d_new);
    a("coupling.residual", fixed_point_.residual),
        a("coupling.residual_before", fixed_point_.residual_before);
  }

  void before_redistribution(const dem::DistributedDem& powder) override;
  void after_redistribution(const dem::DistributedDem& powder) override;

 private:
  bool root() const { return comm_.rank() == 0; }
  void evaluate_faces(const std::vector<double>& d_ps, double history_dt);
  /// The ranks' node forces (divided by `divisor`) summed on rank 0 into the full-size vector f.
  void reduce_interface_force(std::span<const Vec3> node_force, double divisor, std::vector<double>& f);
  /// Rank 0 starts the step (d_start_, the first trial) and tells every rank.
  void start_step(double h);
  /// Rank 0 solves with trial_force_, judges iteration k and tells every rank; returns the verdict.
  bool solve_and_judge(int k, double scale, fem::InterfaceTiming timing);
  void run_substeps(const std::vector<double>& d_ps, double* wall_work);
  void accept(double step_wall_work);
  void fail_unconverged();

  Communicator comm_;
  dem::DistributedDem& powder_;
  fem::StructuralDynamics* structure_;
  CouplingParams params_;
  FaceContactField faces_;
  CouplingStepReport report_;
  CouplingStatistics statistics_;
  InterfaceReductionStatistics reduction_;
  InterfaceEnergy interface_energy_;  ///< this rank's: the structure's side on rank 0 only
  double time_ = 0.0;
  std::int64_t n_face_contacts_moved_ = 0;
  std::vector<double> interface_force_, trial_force_;  ///< rank 0
  std::vector<Vec3> node_position_, node_step_, node_force_sum_;
  std::vector<double> d_start_;
  FixedPoint fixed_point_;
  std::vector<ParticleFaceContacts> leaving_;  ///< the face contacts between before_ and after_redistribution
  std::unique_ptr<dem::DistributedDem> saved_powder_;  // multi-rate: the start-of-step states for retries
  std::unique_ptr<FaceContactField> saved_faces_;
};

}  // namespace pdamp::coupling
