#pragma once
// A small coupled case with a lively powder, shared by the tests of the coupling on ranks (tests/mpi) and on
// the serial communicator (distributed_coupled_test.cpp): a clamped box whose cavity holds a thrown powder,
// bent by a side load and released, and its run in one process.
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "coupling/coupled_system.hpp"
#include "fem/mesh.hpp"

namespace pdamp::coupling::testing {

inline constexpr double kDensity = 8000.0;
inline constexpr double kDt = 2.5e-6;

inline dem::DemParams powder_params() {
  dem::DemParams p;
  p.law.normal_stiffness = 5642.0;
  p.law.tangential_stiffness = dem::tangential_stiffness_from_poisson(5642.0, 0.27);
  p.law.damping_factor = dem::damping_factor_from_restitution(0.4);
  p.law.friction = 0.4;
  p.density = kDensity;
  p.gravity = Vec3{0.0, 0.0, -9.81};
  p.dt = kDt;
  p.skin = 1e-4;
  return p;
}

/// A clamped 6 x 6 x 40 mm box with a 4 x 4 x 36 mm cavity, loaded on its side (5e5 Pa ramped over
/// 0.3 ms, then released).
inline fem::Mesh box_mesh() {
  return fem::make_box_mesh(fem::BoxMeshParams{
      {0.006, 0.006, 0.040}, {fem::BoxCavity{{0.001, 0.001, 0.002}, {0.004, 0.004, 0.036}}}, 0.001});
}
inline fem::StructureParams box_structure() {
  fem::StructureParams sp;
  fem::SurfaceLoad load;
  load.face_set = "load";
  load.pressure = 5e5;
  load.curve = fem::TimeCurve{{{0.0, 0.0}, {3e-4, 1.0}, {3e-4, 0.0}}};
  sp.surface_loads = {load};
  return sp;
}

/// 576 spheres of radius 0.40 to 0.46 mm on the cavity's 1 mm grid, thrown at up to 0.6 m/s: they hit each
/// other and the walls at once, and those near the ranks' borders cross them.
inline std::vector<dem::ParticleInit> thrown_powder() {
  std::mt19937_64 rng(7u);
  std::uniform_real_distribution<double> radius(0.40e-3, 0.46e-3), speed(-0.6, 0.6);
  std::vector<dem::ParticleInit> p;
  for (int k = 0; k < 36; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        dem::ParticleInit q;
        q.id = 3 + 2 * p.size();
        q.position = Vec3{0.0015 + 0.001 * i, 0.0015 + 0.001 * j, 0.0025 + 0.001 * k};
        q.velocity = Vec3{speed(rng), speed(rng), speed(rng)};
        q.radius = radius(rng);
        p.push_back(q);
      }
  return p;
}

inline fem::DynamicsParams dynamics(int substeps) {
  fem::DynamicsParams d;
  d.dt = substeps * kDt;
  d.rho_inf = 0.8;
  return d;
}

struct RunResult {
  std::vector<double> monitor;  // x of the monitor node, every step (rank 0)
  std::map<std::uint64_t, Vec3> position;
  dem::EnergyLedger ledger;
  InterfaceEnergy interface;
  CouplingStatistics statistics;
};

inline RunResult serial_run(const CouplingParams& cp, int steps) {
  const fem::StructuralModel model(box_mesh(), box_structure());
  fem::StructuralDynamics structure(model, dynamics(cp.substeps));
  dem::ParticleStore store;
  for (const auto& p : thrown_powder()) store.add(p, kDensity);
  dem::DemSystem powder(powder_params(), std::move(store), {});
  CoupledSystem system(powder, structure, make_interface(model.mesh(), model.mesh().face_set("cavity")), cp);
  const std::int32_t monitor = model.mesh().single_node("monitor");
  RunResult run;
  for (int k = 0; k < steps; ++k) {
    system.step();
    run.monitor.push_back(structure.state().node_displacement(monitor).x);
  }
  const dem::ParticleStore& p = powder.particles();
  for (dem::Index i = 0; i < p.size(); ++i) run.position[p.id[i]] = p.position[i];
  run.ledger = system.powder_energy();
  run.interface = system.interface_energy();
  run.statistics = system.statistics();
  return run;
}

}  // namespace pdamp::coupling::testing
