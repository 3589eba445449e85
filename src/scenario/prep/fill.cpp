#include "scenario/prep/fill.hpp"

#include <algorithm>
#include <cmath>

#include "scenario/dem_case.hpp"
#include "scenario/jammed_box.hpp"

namespace pdamp::scenario::prep {

/// The gas fill (PackingMethod::fill, docs/prepare.md): the particles, at random cells of a grid in the
/// cavity scaled up by fill_expansion(), are frictionless, elastic and without gravity, while the box shrinks
/// linearly to the cavity over fill_time. The gas moves with a uniform converging flow,
/// u(x, t) = (x - c) L'(t) / L(t) about the centre c (L the box's size), plus random velocities: the walls
/// move with the particles next to them and the density stays uniform whatever the speed (walls alone moving
/// in would sweep the particles into dense layers at the faces). Compression heats a dense gas strongly (the
/// work p dV of a pressure that grows steeply with the density), so a thermostat holds the velocities
/// relative to the flow at their initial mean square: a drag -m (v - u) / tau, with 1 / tau = (T / T_0 - 1) /
/// t_T while the gas is hotter than at the start (Berendsen's weak coupling, t_T = 20 shortest contact
/// times). The random motion mixes the gas and makes the arrangement random. At the end the particles are put
/// at rest.
PreparedPacking fill_packing(const PackingParams& p, PackingObserver& observer, const RunControl& control,
                             const PrepPowderMaker& maker) {
  const dem::SizeDistribution& dist = p.distribution;
  const double r_max = dist.largest_radius();
  const double r_min = dist.smallest_radius();
  const Vec3 size = p.cavity_size;
  const double pitch = 2.0 * r_max;
  const std::vector<double> radii =
      radii_for_volume(dist, p.seed, p.packing_density * size.x * size.y * size.z);
  PDAMP_REQUIRE(p.gas_velocity > 0.0 && p.fill_time > 0.0,
                "packing: the gas fill needs gas_velocity {} and fill_time {} > 0", p.gas_velocity,
                p.fill_time);
  const double expansion = fill_expansion(size, pitch, radii.size());
  const Vec3 centre = 0.5 * size;
  const Vec3 lo0 = centre - 0.5 * expansion * size, hi0 = centre + 0.5 * expansion * size;
  std::size_t n[3];
  for (int k = 0; k < 3; ++k) n[k] = static_cast<std::size_t>(std::floor(expansion * size[k] / pitch));
  Vec3 offset;
  for (int k = 0; k < 3; ++k)
    offset[k] = lo0[k] + 0.5 * (expansion * size[k] - static_cast<double>(n[k]) * pitch);

  // Cells chosen at random, so that a partly filled grid has no empty layer at one end.
  Jitter jitter(p.seed);
  std::vector<std::size_t> cells(n[0] * n[1] * n[2]);
  for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = c;
  std::shuffle(cells.begin(), cells.end(), jitter.engine());
  // The flow's rate L'(t) / L(t): the box's size is L(t) = L_cavity (s - (s - 1) t / fill_time).
  auto flow_rate = [&](double t) {
    return -(expansion - 1.0) / (expansion * p.fill_time - (expansion - 1.0) * std::min(t, p.fill_time));
  };
  dem::ParticleStore store;
  store.reserve(radii.size());
  for (std::size_t c = 0; c < radii.size(); ++c) {
    const std::size_t cell = cells[c];
    const std::size_t index[3] = {cell % n[0], (cell / n[0]) % n[1], cell / (n[0] * n[1])};
    dem::ParticleInit q;
    q.id = c;
    q.radius = radii[c];
    q.position = in_cell(offset, index, pitch, r_max, radii[c], jitter);
    q.velocity = flow_rate(0.0) * (q.position - centre) + jitter.vector(p.gas_velocity);
    store.add(q, p.params.density);
  }

  // The gas: the contact stiffness of the powder, no damping, friction or adhesion, no gravity. The box's
  // walls move linearly to the cavity's faces.
  dem::DemParams params = p.params;
  params.gravity = {};
  params.law.damping_factor = 0.0;
  params.law.friction = 0.0;
  params.law.surface_energy = 0.0;
  params.law.rolling_friction = 0.0;
  std::vector<dem::PlaneWall> walls = box_walls(lo0, hi0);
  for (dem::PlaneWall& w : walls) {
    const Vec3 target = dot(w.normal, Vec3{1, 1, 1}) > 0 ? Vec3{} : size;
    w.motion.kind = dem::WallMotion::Kind::displacement_table;
    w.motion.times = {0.0, p.fill_time};
    w.motion.displacements = {Vec3{}, dot(target - w.point, w.normal) * w.normal};
  }
  const std::unique_ptr<PrepPowder> gas = maker.make(params, std::move(store), std::move(walls));
  PrepPowder& system = *gas;
  const double dt = params.dt;
  const auto n_steps = static_cast<std::int64_t>(std::ceil(p.fill_time / dt));
  const double overlap_limit = p.max_overlap * dist.d50;
  // The thermostat, on the half-step velocities at the new positions.
  const double t_contact = shortest_contact_time(params.law, params.density, r_min);
  const double coupling_time = 20.0 * t_contact;
  const double target = p.gas_velocity * p.gas_velocity;  // mean square of the initial random velocities
  const auto n_particles = static_cast<double>(system.n_particles());
  auto thermostat = [&] {
    const double rate = flow_rate(system.time() - 0.5 * dt);
    const double ratio = system.flow_fluctuation(rate, centre) / n_particles / target;
    if (!(ratio > 1.0)) return;
    system.add_flow_drag((ratio - 1.0) / coupling_time, rate, centre);
  };
  WorkTally tally;
  PrepCheckpoints stops(control);  // a stop without a checkpoint: the fill has none
  PhaseRunner run(system, observer, p.max_time, tally, std::chrono::steady_clock::now(), &stops);
  for (std::int64_t s = 1; s <= n_steps; ++s) {
    run.step([&] { return static_cast<double>(n_steps - s) * n_particles; }, thermostat);
    if (s % 50 != 0 && s != n_steps) continue;
    const double overlap = system.max_overlap();
    if (overlap > overlap_limit) {
      fail(
          "packing_density {} is out of reach of the gas fill: at t = {:.4g} s of {} s the largest overlap "
          "is "
          "{:.3g} m = {:.3g} D50, above preparation.max_overlap = {} D50 (the gas jams; a longer "
          "preparation.fill_time compresses it more gently)",
          p.packing_density, system.time(), p.fill_time, overlap, overlap / dist.d50, p.max_overlap);
    }
  }
  observer.on_phase_end(PackingPhase::filled, system);
  PreparedPacking out;
  out.params = p;
  out.box_size = size;
  out.container_height = expansion * size.z;
  out.fill_expansion = expansion;
  out.compression_time = system.time();
  out.kinetic_energy = system.kinetic_energy();
  extract_packing(system, p, run, out);
  observer.on_packing(out, system);
  return out;
}

}  // namespace pdamp::scenario::prep
