#pragma once
// A particle damper (docs/model.md section 5): a structure with a cavity filled with powder, coupled both
// ways at the cavity walls, excited by its loads and run to the end with output at fixed intervals.
#include <cstdint>
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "core/communicator.hpp"
#include "core/run_control.hpp"
#include "coupling/coupled_system.hpp"
#include "coupling/distributed_coupled.hpp"
#include "dem/dem_system.hpp"
#include "fem/dynamics.hpp"
#include "fem/mesh.hpp"
#include "fem/structure.hpp"
#include "scenario/decay_stop.hpp"
#include "scenario/observer.hpp"

namespace pdamp::scenario {

struct DamperCase {
  fem::Mesh mesh;
  fem::StructureParams structure;
  fem::DynamicsParams dynamics;
  dem::DemParams powder;
  std::vector<dem::ParticleInit> particles;
  std::string interface_set = "cavity";  ///< face set of the walls the powder touches
  double face_friction = -1.0;           ///< particle-wall friction; < 0: the powder's
  coupling::CouplingParams coupling;
  double duration = 0.0;            ///< s
  double series_interval = 0.0;     ///< s between energy rows; monitor.csv has every step
  double snapshot_interval = 0.0;   ///< s between VTU snapshots; 0: first and last only
  std::string monitor = "monitor";  ///< one-node set whose displacement is recorded
  DecayStop stop;                   ///< ending before `duration` once the decay has died (off by default)
};

/// What the observer of a damper run sees: one process's coupled system (SystemView), or on several ranks
/// (run_damper_case_on_ranks) rank 0's structure with the powder reduced over the ranks and this rank's piece
/// of it.
class DamperView {
 public:
  virtual ~DamperView() = default;
  virtual double time() const = 0;
  virtual std::int64_t step() const = 0;
  /// The structure's committed state (on several ranks: rank 0's only).
  virtual const fem::StructureState& structure_state() const = 0;
  virtual const fem::Mesh& mesh() const = 0;
  virtual std::int32_t monitor_node() const = 0;
  virtual const coupling::CouplingStepReport& report() const = 0;
  /// The powder's ledger, face contacts included.
  virtual dem::EnergyLedger powder_energy() const = 0;
  virtual coupling::InterfaceEnergy interface_energy() const = 0;
  /// The particles (on several ranks: this rank's piece) and their touching contacts, faces included.
  virtual const dem::ParticleStore& particles() const = 0;
  virtual std::vector<int> contact_counts() const = 0;
};

/// The view of one process's coupled system.
class SystemView final : public DamperView {
 public:
  SystemView(const coupling::CoupledSystem& system, const fem::StructuralModel& model, std::int32_t monitor)
      : system_(system), model_(model), monitor_(monitor) {}
  double time() const override { return system_.structure().state().time; }
  std::int64_t step() const override { return system_.structure().state().step; }
  const fem::StructureState& structure_state() const override { return system_.structure().state(); }
  const fem::Mesh& mesh() const override { return model_.mesh(); }
  std::int32_t monitor_node() const override { return monitor_; }
  const coupling::CouplingStepReport& report() const override { return system_.report(); }
  dem::EnergyLedger powder_energy() const override { return system_.powder_energy(); }
  coupling::InterfaceEnergy interface_energy() const override { return system_.interface_energy(); }
  const dem::ParticleStore& particles() const override { return system_.powder().particles(); }
  std::vector<int> contact_counts() const override { return system_.contact_counts(); }

 private:
  const coupling::CoupledSystem& system_;
  const fem::StructuralModel& model_;
  std::int32_t monitor_;
};

class DamperObserver {
 public:
  virtual ~DamperObserver() = default;
  virtual void on_step(const DamperView& view) {}                 ///< t = 0 and every step
  virtual void on_series(const DamperView& view) {}               ///< t = 0 and every series interval
  virtual void on_snapshot(const DamperView& view, int index) {}  ///< t = 0, every snapshot interval, the end
  virtual void on_progress(const Progress& progress) {}
  /// At the set-up, before the first step: the empty structure's lowest natural frequency [Hz].
  virtual void on_first_mode(double first_mode_hz) {}
  /// A checkpoint: what the output needs to go on (its files' lengths, its collections).
  virtual void save_output(ArchiveWriter& a) const {}
  /// Going on from a checkpoint, instead of starting: the files cut back to their lengths then.
  virtual void resume_output(ArchiveReader& a) {}
};

struct DamperRunResult {
  std::int64_t n_steps = 0;  ///< the steps taken: fewer than the duration's when the decay stop ended the run
  std::string stop_reason;   ///< why the run ended before its duration (DamperCase::stop), or empty
  std::int64_t resumed_from_step = 0;  ///< the checkpoint's step when the run went on from one, else 0
  double wall_seconds = 0.0;           ///< over all segments of a resumed run
  double setup_seconds = 0.0;          ///< model set-up and the factor's analysis, before the first step
  double output_seconds = 0.0;         ///< in the observer during the steps: series, snapshots, progress
  std::size_t n_particles = 0;
  std::int32_t n_free_dofs = 0;
  std::size_t n_interface_dofs = 0;
  coupling::CouplingStatistics coupling;
  int n_ranks = 1;
  coupling::InterfaceReductionStatistics reduction;  ///< on several ranks: summed over the ranks
  fem::SolverStatistics structure;
  dem::EnergyLedger powder_energy;
  coupling::InterfaceEnergy interface_energy;
  double max_overlap = 0.0;
  double initial_max_overlap = 0.0;
  double structure_mass = 0.0;
  double first_mode_hz = 0.0;  ///< the empty structure's lowest natural frequency (the dt check, docs/fem.md)
  std::vector<double> time;    ///< every step, from t = 0
  std::vector<Vec3> monitor_displacement;  ///< every step
};

/// Runs the case to its end (or to a stop `control` requests, with pdamp::Interrupted), reporting to the
/// observer. With control.resume it goes on from a checkpoint: the observer's t = 0 calls are not repeated,
/// and the run reproduces the uninterrupted one bit for bit (docs/reliability.md, "Restart and
/// interruption").
DamperRunResult run_damper_case(const DamperCase& damper, DamperObserver& observer,
                                const RunControl& control = {});

/// run_damper_case with the powder on the ranks of `comm` (docs/scaling.md): every rank takes every
/// size()-th particle of the case, rank 0 builds and solves the structure. Every rank has an observer: each
/// sees its piece of the powder at the snapshots; rank 0's also sees every step and the series. The result's
/// structural parts are rank 0's. Checkpoints and resumes per rank, as run_dem_case_on_ranks.
DamperRunResult run_damper_case_on_ranks(const Communicator& comm, const DamperCase& damper,
                                         DamperObserver& observer, const RunControl& control = {});

}  // namespace pdamp::scenario
