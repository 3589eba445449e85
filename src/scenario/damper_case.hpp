#pragma once
// A particle damper (docs/model.md section 5): a structure with a cavity filled with powder, coupled both
// ways at the cavity walls, excited by its loads and run to the end with output at fixed intervals.
#include <cstdint>
#include <string>
#include <vector>

#include "coupling/coupled_system.hpp"
#include "dem/dem_system.hpp"
#include "fem/dynamics.hpp"
#include "fem/mesh.hpp"
#include "fem/structure.hpp"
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
};

/// What the observer of a damper run sees.
struct DamperView {
  const coupling::CoupledSystem& system;
  const fem::StructuralModel& model;
  std::int32_t monitor_node;
  double time() const { return system.structure().state().time; }
  std::int64_t step() const { return system.structure().state().step; }
};

class DamperObserver {
 public:
  virtual ~DamperObserver() = default;
  virtual void on_step(const DamperView& view) {}                 ///< t = 0 and every step
  virtual void on_series(const DamperView& view) {}               ///< t = 0 and every series interval
  virtual void on_snapshot(const DamperView& view, int index) {}  ///< t = 0, every snapshot interval, the end
  virtual void on_progress(const Progress& progress) {}
};

struct DamperRunResult {
  std::int64_t n_steps = 0;
  double wall_seconds = 0.0;
  double setup_seconds = 0.0;   ///< model set-up and the factor's analysis, before the first step
  double output_seconds = 0.0;  ///< in the observer during the steps: series, snapshots, progress
  std::size_t n_particles = 0;
  std::int32_t n_free_dofs = 0;
  std::size_t n_interface_dofs = 0;
  coupling::CouplingStatistics coupling;
  fem::SolverStatistics structure;
  dem::EnergyLedger powder_energy;
  coupling::InterfaceEnergy interface_energy;
  double max_overlap = 0.0;
  double initial_max_overlap = 0.0;
  double structure_mass = 0.0;
  std::vector<double> time;                ///< every step, from t = 0
  std::vector<Vec3> monitor_displacement;  ///< every step
};

DamperRunResult run_damper_case(const DamperCase& damper, DamperObserver& observer);

}  // namespace pdamp::scenario
