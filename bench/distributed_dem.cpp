// The decomposed powder's cost (docs/scaling.md): the jammed packing of `pdamp bench dem` (read from its
// folder, or built), stepped by DistributedDem on however many ranks mpirun starts, each with OMP_NUM_THREADS
// threads. Prints per rank the particles owned, the ghosts, the time per step by part and the bytes of the
// force exchange per step, then the powder's particle-steps per second.
//
//   mpirun -np 2 build-mpi/bench/bench_distributed_dem [FOLDER] [STEPS] [BLOCKS]
// Built only with PDAMP_MPI (a serial build runs it as one rank).
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/communicator.hpp"
#include "dem/distributed_system.hpp"
#include "io/packing_files.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/jammed_box.hpp"

using namespace pdamp;

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  const Communicator comm = mpi.world();
  const std::string folder = argc > 1 ? argv[1] : "results/bench_dem";
  const int steps = argc > 2 ? std::atoi(argv[2]) : 200;
  const int blocks = argc > 3 ? std::atoi(argv[3]) : 5;
  const int threads = omp_get_max_threads();

  dem::DemParams params = scenario::paper_powder_params();
  params.gravity = {};
  params.n_threads = threads;
  scenario::JammedBox box;
  if (std::filesystem::exists(std::filesystem::path(folder) / "packing.csv")) {
    box = io::read_packing(folder);
  } else {
    if (comm.rank() == 0)
      fmt::print("no packing in {}: building 32,000 particles (every rank alike)\n", folder);
    scenario::JammedBoxParams jp;
    jp.count = 32000;
    jp.distribution = {1.0e-3, 0.2707, 0.353414e-3, 0.707385e-3};
    jp.params = params;
    box = scenario::make_jammed_box(jp);
  }
  dem::ParticleStore share;
  for (std::size_t k = 0; k < box.particles.size(); ++k) {
    if (static_cast<int>(k % comm.size()) == comm.rank()) share.add(box.particles[k], params.density);
  }
  dem::DistributedDem powder(comm, params, share, scenario::box_walls(box.lo, box.hi));

  for (int s = 0; s < 50; ++s) powder.step();  // warm-up: first list builds, page faults
  std::vector<double> per_step;
  const dem::DistributedDem::Timings before = powder.timings();
  for (int b = 0; b < blocks; ++b) {
    comm.barrier();
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) powder.step();
    comm.barrier();
    per_step.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps);
  }
  std::sort(per_step.begin(), per_step.end());
  const double median = per_step[per_step.size() / 2];
  const dem::DistributedDem::Timings& t = powder.timings();
  const double n = static_cast<double>(steps) * blocks;
  const double bytes = 48.0 * static_cast<double>(powder.n_ghosts() + powder.n_sent());
  for (int r = 0; r < comm.size(); ++r) {
    comm.barrier();
    if (r != comm.rank()) continue;
    fmt::print(
        "rank {} of {}, {} threads: {} owned, {} ghosts, {} sent as ghosts, {} neighbour pairs, {} contacts; "
        "ms per step: drift {:.3f}, "
        "redistribution {:.3f}, forces {:.3f}, force exchange {:.3f}, kick {:.3f}; force exchange {:.0f} "
        "bytes "
        "sent per step, point to point, 2 messages per neighbouring rank\n",
        comm.rank(), comm.size(), threads, powder.n_owned(), powder.n_ghosts(), powder.n_sent(),
        powder.engine().n_neighbour_pairs(), powder.engine().n_touching_contacts(),
        1e3 * (t.drift - before.drift) / n, 1e3 * (t.redistribute - before.redistribute) / n,
        1e3 * (t.forces - before.forces) / n, 1e3 * (t.exchange - before.exchange) / n,
        1e3 * (t.kick - before.kick) / n, bytes);
    std::fflush(stdout);
  }
  comm.barrier();
  if (comm.rank() == 0) {
    fmt::print(
        "{} particles, {} ranks x {} threads: median {:.3f} ms per step ({} blocks of {}), {:.4g} "
        "particle-steps/s; {} redistributions\n",
        box.particles.size(), comm.size(), threads, 1e3 * median, blocks, steps,
        static_cast<double>(box.particles.size()) / median, powder.n_redistributions());
  }
  return 0;
}
