// The coupled powder-structure step (docs/model.md section 4) on small problems with known answers: static
// equilibrium on a plate and in a filled cavity, the stiff-wall limit against a DEM plane wall, momentum on a
// free block, the convergence of the interface iteration, and the re-evaluation shortcut against the full
// restart of the particle step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "coupling/coupled_system.hpp"
#include "fem/mesh.hpp"

namespace pdamp::coupling {
namespace {

constexpr double kDensity = 8000.0;
constexpr double kStiffness = 5642.0;
constexpr double kDt = 2.5e-6;

dem::DemParams powder_params(double restitution, double friction, Vec3 gravity) {
  dem::DemParams p;
  p.law.normal_stiffness = kStiffness;
  p.law.tangential_stiffness = dem::tangential_stiffness_from_poisson(kStiffness, 0.27);
  p.law.damping_factor = dem::damping_factor_from_restitution(restitution);
  p.law.friction = friction;
  p.density = kDensity;
  p.gravity = gravity;
  p.dt = kDt;
  p.skin = 1e-4;
  return p;
}

dem::ParticleStore store_of(const std::vector<dem::ParticleInit>& inits) {
  dem::ParticleStore store;
  for (const auto& p : inits) store.add(p, kDensity);
  return store;
}

dem::ParticleInit particle(std::uint64_t id, Vec3 x, double r, Vec3 v = {}) {
  dem::ParticleInit p;
  p.id = id;
  p.position = x;
  p.velocity = v;
  p.radius = r;
  return p;
}

/// A structure, a powder and their coupling, owned together.
struct Coupled {
  std::unique_ptr<fem::StructuralModel> model;
  std::unique_ptr<fem::StructuralDynamics> structure;
  std::unique_ptr<dem::DemSystem> powder;
  std::unique_ptr<CoupledSystem> system;

  Coupled(fem::Mesh mesh, const fem::StructureParams& sp, const std::string& interface_set,
          const dem::DemParams& dp, const std::vector<dem::ParticleInit>& particles,
          const CouplingParams& cp = {}, double rho_inf = 0.8, bool tight_newton = true) {
    model = std::make_unique<fem::StructuralModel>(std::move(mesh), sp);
    fem::DynamicsParams dyn;
    dyn.dt = cp.substeps * kDt;
    dyn.rho_inf = rho_inf;
    if (tight_newton) {  // for the static comparisons; the filled box runs with the defaults users get
      dyn.newton.residual_tolerance = 1e-8;
      dyn.newton.increment_tolerance = 1e-10;
    }
    structure = std::make_unique<fem::StructuralDynamics>(*model, dyn);
    powder = std::make_unique<dem::DemSystem>(dp, store_of(particles), std::vector<dem::PlaneWall>{});
    system = std::make_unique<CoupledSystem>(
        *powder, *structure, make_interface(model->mesh(), model->mesh().face_set(interface_set)), cp);
  }
  const dem::ParticleStore& particles() const { return powder->particles(); }
};

Vec3 sum_of_nodal(const std::vector<double>& f) {
  Vec3 total;
  for (std::size_t k = 0; k < f.size(); k += 3) total += Vec3{f[k], f[k + 1], f[k + 2]};
  return total;
}

TEST(Coupling, ParticleRestingOnAPlateBalancesItsWeightAndBendsItLikeTheStaticLoad) {
  // A 6 x 6 x 1 mm steel plate clamped along two opposite edges, a 1 mm particle resting on its centre.
  const fem::Mesh mesh = fem::make_box_mesh(fem::BoxMeshParams{{0.006, 0.006, 0.001}, {}, 0.001});
  fem::StructureParams sp;
  sp.dirichlet = {fem::DirichletCondition{"x_min"}, fem::DirichletCondition{"x_max"}};
  sp.rayleigh.stiffness = 2e-6;  // damps the plate's modes so that the system comes to rest
  sp.rayleigh.mass = 2e3;
  const double r = 0.5e-3;
  const Vec3 g{0, 0, -9.81};
  Coupled c(mesh, sp, "z_max", powder_params(0.4, 0.4, g), {particle(1, {0.0031, 0.0029, 0.001 + r}, r)});
  for (int k = 0; k < 6000; ++k) c.system->step();
  const double weight = c.particles().mass[0] * 9.81;
  const Vec3 total = sum_of_nodal(c.system->interface_force());
  EXPECT_NEAR(total.z, -weight, 1e-8 * weight);
  EXPECT_NEAR(total.x, 0.0, 1e-8 * weight);
  EXPECT_NEAR(total.y, 0.0, 1e-8 * weight);
  // The same nodal loads applied statically to the structure alone.
  const std::vector<double> d_static = fem::linear_static_displacement(*c.model, c.system->interface_force());
  const std::vector<double>& d = c.structure->state().displacement;
  double peak = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    peak = std::max(peak, std::abs(d_static[k]));
    worst = std::max(worst, std::abs(d[k] - d_static[k]));
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(worst, 1e-6 * peak);
  std::printf("plate: interface force %.12e N vs weight %.12e N; deflection %.4e m, dynamic - static %.2e\n",
              -total.z, weight, peak, worst);
}

TEST(Coupling, FilledCavityAtRestCarriesThePowdersWeight) {
  // A clamped 6 x 6 x 8 mm box with a 4 x 4 x 6 mm cavity; 3 x 3 columns of 3 particles standing on its
  // floor.
  const fem::Mesh mesh = fem::make_box_mesh(fem::BoxMeshParams{
      {0.006, 0.006, 0.008}, {fem::BoxCavity{{0.001, 0.001, 0.001}, {0.004, 0.004, 0.006}}}, 0.001});
  fem::StructureParams sp;
  sp.rayleigh.stiffness = 2e-6;
  sp.rayleigh.mass = 2e3;
  const double r = 0.4e-3;
  std::vector<dem::ParticleInit> particles;
  std::uint64_t id = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        particles.push_back(
            particle(id++, {0.0017 + 0.0013 * i, 0.0017 + 0.0013 * j, 0.001 + r + 2 * r * k}, r));
  Coupled c(mesh, sp, "cavity", powder_params(0.4, 0.4, {0, 0, -9.81}), particles);
  for (int k = 0; k < 8000; ++k) c.system->step();
  double weight = 0.0;
  for (double m : c.particles().mass) weight += m * 9.81;
  const Vec3 total = sum_of_nodal(c.system->interface_force());
  EXPECT_NEAR(total.z, -weight, 1e-8 * weight);
  EXPECT_NEAR(std::hypot(total.x, total.y), 0.0, 1e-8 * weight);
  std::printf("cavity: interface force %.12e N vs weight %.12e N\n", -total.z, weight);
}

/// Rebound velocity of a particle dropped at v0 on the top of a clamped block (coupled) and on a plane wall.
double coupled_rebound(double youngs_modulus, double density, double v0) {
  const fem::Mesh mesh = fem::make_box_mesh(fem::BoxMeshParams{{0.004, 0.004, 0.002}, {}, 0.001});
  fem::StructureParams sp;
  sp.material.youngs_modulus = youngs_modulus;
  sp.material.density = density;
  const double r = 0.5e-3;
  Coupled c(mesh, sp, "z_max", powder_params(0.4, 0.4, {}),
            {particle(1, {0.0021, 0.0019, 0.002 + r + 1e-7}, r, {0, 0, -v0})});
  for (int k = 0; k < 600; ++k) c.system->step();
  return c.particles().velocity[0].z;
}

double plane_wall_rebound(double v0) {
  const double r = 0.5e-3;
  dem::PlaneWall wall;
  wall.name = "floor";
  wall.point = {0, 0, 0.002};
  wall.normal = {0, 0, 1};
  dem::DemSystem dem(powder_params(0.4, 0.4, {}),
                     store_of({particle(1, {0.0021, 0.0019, 0.002 + r + 1e-7}, r, {0, 0, -v0})}), {wall});
  for (int k = 0; k < 600; ++k) dem.step();
  return dem.particles().velocity[0].z;
}

TEST(Coupling, StiffHeavyBlockReboundsLikeAPlaneWall) {
  const double v0 = 0.1;
  const double wall = plane_wall_rebound(v0) / v0;
  const double stiff = coupled_rebound(175e12, 8.0e6, v0) / v0;
  EXPECT_GT(wall, 0.4);  // the tension cut-off makes it exceed the nominal e
  EXPECT_NEAR(stiff, wall, 0.01 * wall);
  std::printf("restitution: plane wall %.6f, stiff FE block %.6f\n", wall, stiff);
}

/// Largest deviation of the total momentum, relative to the initial, of a particle hitting a free block; the
/// deviation at the end, long after the contact, in *final.
double free_block_momentum_error(double rho_inf, int substeps = 1, double* final = nullptr) {
  // An unsupported 3 x 3 x 2 mm steel block hit at 1 m/s by a 1 mm particle; no gravity.
  const fem::Mesh mesh = fem::make_box_mesh(fem::BoxMeshParams{{0.003, 0.003, 0.002}, {}, 0.001});
  fem::StructureParams sp;
  sp.dirichlet.clear();
  const double r = 0.5e-3, v0 = 1.0;
  CouplingParams cp;
  cp.substeps = substeps;
  Coupled c(mesh, sp, "z_max", powder_params(0.4, 0.4, {}),
            {particle(1, {0.0016, 0.0014, 0.002 + r + 1e-7}, r, {0, 0, -v0})}, cp, rho_inf);
  auto momentum = [&c]() {
    const auto& v = c.structure->state().velocity;
    std::vector<double> mv(v.size());
    c.model->apply_mass(v, mv);
    Vec3 p = sum_of_nodal(mv);
    return p + c.particles().mass[0] * c.particles().velocity[0];
  };
  const Vec3 before = momentum();
  double worst = 0.0;
  for (int k = 0; k < 400 / substeps; ++k) {
    c.system->step();
    worst = std::max(worst, norm(momentum() - before));
  }
  EXPECT_GT(c.particles().velocity[0].z, -0.9 * v0);  // it did hit the block
  if (final) *final = norm(momentum() - before) / norm(before);
  return worst / norm(before);
}

TEST(Coupling, FreeBlockKeepsTheTotalMomentum) {
  const double paper = free_block_momentum_error(0.8), undamped = free_block_momentum_error(1.0);
  EXPECT_LT(paper, 0.01);
  EXPECT_LT(undamped, 0.01);
  std::printf("free block: largest momentum deviation %.3e of the initial (rho_inf 0.8), %.3e (rho_inf 1)\n",
              paper, undamped);
}

TEST(Coupling, MultiRateFreeBlockKeepsTheTotalMomentum) {
  // Four powder steps per structural step, the 37 us contact in under four structural steps: the structure
  // receives the powder's impulse exactly (rho_inf 1, the trapezoidal rule, has no lag of its own). With
  // rho_inf 0.8 the generalized-alpha accelerations lag the force while the contact lasts and catch up
  // after it.
  double final = 0.0;
  const double paper = free_block_momentum_error(0.8, 4, &final),
               undamped = free_block_momentum_error(1.0, 4);
  EXPECT_LT(undamped, 1e-9);
  EXPECT_LT(paper, 0.03);
  EXPECT_LT(final, 1e-6);
  std::printf(
      "free block, 4 substeps: largest momentum deviation %.3e (rho_inf 0.8, %.3e at the end), %.3e (rho_inf "
      "1)\n",
      paper, final, undamped);
}

/// A clamped 6 x 6 x 40 mm box with a 4 x 4 x 36 mm cavity filled by 4 x 4 x 36 particles of radius
/// 0.502 mm on a 1 mm grid: every particle presses on its neighbours and the walls by 4 um. A side load
/// (5e5 Pa on x = 0, ramped over 0.3 ms, held 0.1 ms, released) bends it by about 0.1 mm at the tip, like the
/// paper's beam (first bending mode about 3 kHz).
struct FilledBox {
  static fem::Mesh mesh() {
    return fem::make_box_mesh(fem::BoxMeshParams{
        {0.006, 0.006, 0.040}, {fem::BoxCavity{{0.001, 0.001, 0.002}, {0.004, 0.004, 0.036}}}, 0.001});
  }
  static fem::StructureParams structure() {
    fem::StructureParams sp;
    fem::SurfaceLoad load;
    load.face_set = "load";
    load.pressure = 5e5;
    load.curve = fem::TimeCurve{{{0.0, 0.0}, {3e-4, 1.0}, {4e-4, 1.0}, {4e-4, 0.0}}};
    sp.surface_loads = {load};
    return sp;
  }
  static std::vector<dem::ParticleInit> particles() {
    std::vector<dem::ParticleInit> p;
    std::uint64_t id = 0;
    for (int k = 0; k < 36; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          p.push_back(particle(id++, {0.0015 + 0.001 * i, 0.0015 + 0.001 * j, 0.0025 + 0.001 * k}, 0.502e-3));
    return p;
  }
};

struct RunResult {
  std::vector<double> monitor;
  std::vector<Vec3> positions;  // by particle id
  std::vector<double> displacement;
  CouplingStatistics statistics;
  dem::EnergyLedger ledger;
  InterfaceEnergy interface;
  double ledger_closure = 0.0;
};

RunResult run_filled_box(const CouplingParams& cp, int steps) {
  Coupled c(FilledBox::mesh(), FilledBox::structure(), "cavity", powder_params(0.4, 0.4, {0, 0, -9.81}),
            FilledBox::particles(), cp, 0.8, false);
  const std::int32_t monitor = c.model->mesh().single_node("monitor");
  RunResult run;
  for (int k = 0; k < steps; ++k) {
    c.system->step();
    run.monitor.push_back(c.structure->state().node_displacement(monitor).x);
  }
  run.ledger_closure = c.system->powder_energy().closure();
  run.positions.resize(c.particles().size());
  for (dem::Index i = 0; i < c.particles().size(); ++i)
    run.positions[c.particles().id[i]] = c.particles().position[i];
  run.displacement = c.structure->state().displacement;
  run.statistics = c.system->statistics();
  const auto& st = c.structure->statistics();
  std::printf(
      "timing: particles %.3f s, faces %.3f s, structure %.3f s (factorise %.3f s, %lld factorisations, "
      "%lld Newton iterations)\n",
      run.statistics.particle_seconds, run.statistics.face_seconds, run.statistics.structure_seconds,
      st.factorize_seconds, (long long)st.n_factorizations, (long long)st.n_iterations);
  run.ledger = c.system->powder_energy();
  run.interface = c.system->interface_energy();
  return run;
}

TEST(Coupling, TighterToleranceChangesTheMonitorHistoryByLessThanAThousandth) {
  CouplingParams paper;  // epsilon 1e-3
  CouplingParams tight;
  tight.tolerance = 1e-5;
  const RunResult a = run_filled_box(paper, 480), b = run_filled_box(tight, 480);
  double amplitude = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < a.monitor.size(); ++k) {
    amplitude = std::max(amplitude, std::abs(b.monitor[k]));
    worst = std::max(worst, std::abs(a.monitor[k] - b.monitor[k]));
  }
  EXPECT_GT(amplitude, 1e-8);
  EXPECT_LT(worst, 1e-3 * amplitude);
  std::printf(
      "epsilon 1e-3: %.3f iterations/step (max %d); 1e-5: %.3f (max %d); history deviation %.3e of %.3e m\n",
      a.statistics.mean_iterations(), a.statistics.max_iterations, b.statistics.mean_iterations(),
      b.statistics.max_iterations, worst / amplitude, amplitude);
}

TEST(Coupling, ReevaluatingOnlyTheFacesEqualsRestartingTheWholeParticleStep) {
  CouplingParams shortcut;
  shortcut.tolerance = 1e-7;  // several iterations per step
  CouplingParams full = shortcut;
  full.full_reevaluation = true;
  const RunResult a = run_filled_box(shortcut, 120), b = run_filled_box(full, 120);
  EXPECT_GT(a.statistics.mean_iterations(), 2.0);
  EXPECT_EQ(a.statistics.n_iterations, b.statistics.n_iterations);
  double worst_x = 0.0, worst_d = 0.0, scale_d = 0.0;
  for (std::size_t k = 0; k < a.positions.size(); ++k)
    worst_x = std::max(worst_x, norm(a.positions[k] - b.positions[k]));
  for (std::size_t k = 0; k < a.displacement.size(); ++k) {
    worst_d = std::max(worst_d, std::abs(a.displacement[k] - b.displacement[k]));
    scale_d = std::max(scale_d, std::abs(a.displacement[k]));
  }
  EXPECT_LT(worst_x, 1e-15);
  EXPECT_LE(worst_d, 1e-14 * scale_d);
  std::printf(
      "shortcut vs full: %.2f iterations/step, position difference %.2e m, displacement %.2e of %.2e m\n",
      a.statistics.mean_iterations(), worst_x, worst_d, scale_d);
}

TEST(Coupling, InterfaceWorkBalancesAndThePowderLedgerCloses) {
  const RunResult run = run_filled_box(CouplingParams{}, 480);
  const double on_particles = run.interface.work_on_particles, on_structure = run.interface.work_on_structure;
  const double dissipated = run.ledger.dissipated_total();
  EXPECT_GT(dissipated, 0.0);
  EXPECT_GT(std::abs(on_particles), 0.0);
  EXPECT_LT(std::abs(on_particles + on_structure), 1e-4 * std::abs(on_particles));
  EXPECT_LT(std::abs(run.ledger.closure()), 1e-4 * dissipated);
  std::printf(
      "interface work on particles %.6e J, on structure %.6e J (sum %.3e); powder dissipated %.6e J, "
      "closure %.3e J\n",
      on_particles, on_structure, on_particles + on_structure, dissipated, run.ledger.closure());
}

/// The monitor's x displacement at every step of the filled box's structure alone (no powder), dt = m kDt.
std::vector<double> empty_box_monitor(int m, int n_steps) {
  const fem::StructuralModel model(FilledBox::mesh(), FilledBox::structure());
  fem::DynamicsParams dyn;
  dyn.dt = m * kDt;
  fem::StructuralDynamics structure(model, dyn);
  const std::int32_t monitor = model.mesh().single_node("monitor");
  std::vector<double> u;
  for (int k = 0; k < n_steps; ++k) {
    structure.advance();
    u.push_back(structure.state().node_displacement(monitor).x);
  }
  return u;
}

/// Largest |a - b| at the common times (every 4 kDt) of histories a (every m kDt) and b (every kDt).
double deviation_at_common_times(const std::vector<double>& a, int m, const std::vector<double>& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if ((k + 1) * m % 4 == 0) worst = std::max(worst, std::abs(a[k] - b[(k + 1) * m - 1]));
  return worst;
}

// Multi-rate stepping against the single-rate history: one structural step per 2 and per 4 powder steps
// against one per step, compared at the common times over the load, the release and a free oscillation (480
// powder steps, 1.4 periods of the 3 kHz first mode). The structure alone, run at the same two time steps,
// deviates from its own fine history by its time-discretisation error; the coupled runs must deviate by no
// more than that, and less for the smaller step: the coupling adds no error of its own beyond the structure's
// step.
TEST(Coupling, MultiRateHistoryDeviatesNoMoreThanTheStructuresOwnStep) {
  const int n_steps = 480;
  std::vector<RunResult> runs;
  std::vector<std::vector<double>> empty;
  for (int m : {1, 2, 4}) {
    CouplingParams cp;
    cp.substeps = m;
    runs.push_back(run_filled_box(cp, n_steps / m));
    empty.push_back(empty_box_monitor(m, n_steps / m));
  }
  double amplitude = 0.0;
  for (double u : runs[0].monitor) amplitude = std::max(amplitude, std::abs(u));
  const double e2 = deviation_at_common_times(runs[1].monitor, 2, runs[0].monitor);
  const double e4 = deviation_at_common_times(runs[2].monitor, 4, runs[0].monitor);
  const double s2 = deviation_at_common_times(empty[1], 2, empty[0]);
  const double s4 = deviation_at_common_times(empty[2], 4, empty[0]);
  EXPECT_GT(amplitude, 1e-8);
  EXPECT_GT(e2, 0.0);
  EXPECT_LT(e2, e4);
  EXPECT_LT(e2, 1.2 * s2);
  EXPECT_LT(e4, 1.2 * s4);
  for (const RunResult& run : runs) {
    EXPECT_LT(std::abs(run.ledger_closure), 2e-3 * run.ledger.dissipated_total());
    EXPECT_LT(std::abs(run.interface.work_on_particles + run.interface.work_on_structure),
              2e-3 * std::abs(run.interface.work_on_particles));
  }
  std::printf(
      "multi-rate: monitor deviation from 1 substep: 2 substeps %.3e, 4 substeps %.3e of %.3e m; the empty "
      "structure at 2 and 4 dt: %.3e, %.3e\n",
      e2, e4, amplitude, s2, s4);
}

// A retry replays the same powder steps: with a tight tolerance every structural step takes several
// iterations, and the powder's ledger still closes (a retry that did not restore the start-of-step state
// would book the faces' dissipation and work twice).
TEST(Coupling, MultiRateRetriesReplayTheSamePowderSteps) {
  CouplingParams cp;
  cp.substeps = 4;
  cp.tolerance = 1e-7;
  const RunResult run = run_filled_box(cp, 60);
  EXPECT_GT(run.statistics.mean_iterations(), 2.0);
  EXPECT_GT(run.ledger.dissipated_total(), 0.0);
  EXPECT_LT(std::abs(run.ledger_closure), 2e-3 * run.ledger.dissipated_total());
  std::printf("multi-rate retries: %.2f iterations per step, closure %.3e J of %.3e J dissipated\n",
              run.statistics.mean_iterations(), run.ledger_closure, run.ledger.dissipated_total());
}

}  // namespace
}  // namespace pdamp::coupling
