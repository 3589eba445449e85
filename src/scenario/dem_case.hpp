#pragma once
// A powder-only case: particles, plane walls and a duration, run with output at fixed intervals.
#include <cstdint>
#include <functional>
#include <vector>

#include "core/communicator.hpp"
#include "core/run_control.hpp"
#include "dem/dem_system.hpp"
#include "dem/particles.hpp"
#include "dem/plane_wall.hpp"
#include "scenario/observer.hpp"

namespace pdamp::scenario {

struct DemCase {
  dem::DemParams params;
  std::vector<dem::ParticleInit> particles;
  std::vector<dem::PlaneWall> walls;
  double duration = 0.0;           ///< simulated time [s]
  double series_interval = 0.0;    ///< time between CSV rows [s]
  double snapshot_interval = 0.0;  ///< time between VTU snapshots [s]; 0: only first and last
};

struct DemRunResult {
  std::int64_t n_steps = 0;
  std::int64_t resumed_from_step = 0;  ///< the checkpoint's step when the run went on from one, else 0
  double wall_seconds = 0.0;           ///< over all segments of a resumed run
  dem::EnergyLedger final_energy;
  double max_overlap = 0.0;      ///< at the end [m]
  double max_overlap_run = 0.0;  ///< the largest over every step of the run [m]
  std::int64_t n_list_builds = 0;
  std::size_t n_particles = 0;
  std::size_t n_contacts = 0;
};

/// Number of steps for a duration: round(duration / dt), at least 1.
std::int64_t step_count(double duration, double dt);
/// Steps between two outputs of a run of n_steps: interval / dt rounded, at least 1; every n_steps (the end)
/// for an interval of 0.
std::int64_t output_every(double interval, double dt, std::int64_t n_steps);

/// Stops a run whose particles' state is no longer finite (docs/reliability.md), within the step it went:
/// `last_snapshot()` writes the state as it is and returns that snapshot's number; then an Error names the
/// step, the time, the particle and its state. The run's summary.json says failed, with that reason.
void stop_if_not_finite(const dem::ParticleStore& particles, std::int64_t step, double time,
                        const std::function<int()>& last_snapshot);

/// Runs the case to its end (or to a stop `control` requests, with pdamp::Interrupted), reporting to the
/// observer; with control.resume it goes on from a checkpoint, bit for bit (docs/reliability.md).
DemRunResult run_dem_case(const DemCase& dem_case, DemObserver& observer, const RunControl& control = {});

/// The case on the ranks of `comm` (docs/scaling.md): each rank takes every size()-th particle of the case
/// and dem::DistributedDem decomposes the powder. Every rank's observer gets its snapshot piece (its own
/// particles, with the whole powder's ledger and wall forces); rank 0's also the series rows and the
/// progress, its view's particles being the traced ones (`traced_ids`) gathered from all ranks. Each rank
/// gets its own `control`: its checkpoints hold the loop's state, rank 0's output and that rank's powder, and
/// a resume on the same number of ranks goes on bit for bit. Every control must take the same decisions at
/// the same steps (the app's stop requests are reduced over the ranks). Every rank returns the whole
/// powder's figures.
DemRunResult run_dem_case_on_ranks(const Communicator& comm, const DemCase& dem_case, DemObserver& observer,
                                   const std::vector<std::uint64_t>& traced_ids = {},
                                   const RunControl& control = {});

/// The paper's powder (docs/model.md section 5): k_N 5642 N/m, e 0.4, mu 0.4, nu 0.27, rho 8000 kg/m^3,
/// dt 2.5 us, gravity -z, skin 0.2 r_min of the paper's distribution.
dem::DemParams paper_powder_params();

/// The shortest contact duration the case can produce: a head-on impact of two particles of the smallest
/// radius (docs/model.md section 2, with the tension cut-off). The time step must resolve it.
double shortest_contact_time(const dem::ContactLaw& law, double density, double r_min);

}  // namespace pdamp::scenario
