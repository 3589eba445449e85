#include "scenario/prep/deposit.hpp"

#include <algorithm>
#include <cmath>

namespace pdamp::scenario::prep {
namespace {

/// Particles first .. last - 1 of `radii` on one layer of the grid with its cells' bottom at z_base, in the
/// cells given by `cells` (a permutation of the layer's cells), shifted at random inside their cells and
/// given the velocity `velocity` plus a random part.
std::vector<dem::ParticleInit> grid_layer(const LayerGrid& g, const std::vector<double>& radii,
                                          std::size_t first, std::size_t last, double z_base,
                                          const std::vector<std::size_t>& cells, Vec3 velocity,
                                          double random_velocity, double r_max, Jitter& jitter) {
  std::vector<dem::ParticleInit> layer;
  for (std::size_t c = first; c < last; ++c) {
    const std::size_t cell = cells[c - first];
    const std::size_t index[3] = {cell % g.nx, cell / g.nx, 0};
    dem::ParticleInit q;
    q.id = c;
    q.radius = radii[c];
    q.position = in_cell(Vec3{g.corner.x, g.corner.y, z_base}, index, g.pitch, r_max, radii[c], jitter);
    q.velocity = velocity + jitter.vector(random_velocity);
    layer.push_back(q);
  }
  return layer;
}

/// The layer's cells in a random order.
std::vector<std::size_t> shuffled_cells(const LayerGrid& g, Jitter& jitter) {
  std::vector<std::size_t> cells(g.per_layer());
  for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = c;
  std::shuffle(cells.begin(), cells.end(), jitter.engine());
  return cells;
}

}  // namespace

LayerGrid layer_grid(const PackingParams& p) {
  LayerGrid g;
  g.pitch = 2.0 * p.distribution.largest_radius();
  g.nx = static_cast<std::size_t>(std::floor(p.cavity_size.x / g.pitch));
  g.ny = static_cast<std::size_t>(std::floor(p.cavity_size.y / g.pitch));
  g.corner = {0.5 * (p.cavity_size.x - static_cast<double>(g.nx) * g.pitch),
              0.5 * (p.cavity_size.y - static_cast<double>(g.ny) * g.pitch), 0.0};
  return g;
}

dem::ParticleStore whole_grid(const PackingParams& p, const LayerGrid& g, const std::vector<double>& radii,
                              Jitter& jitter) {
  const double r_max = p.distribution.largest_radius();
  dem::ParticleStore store;
  store.reserve(radii.size());
  for (std::size_t c = 0; c < radii.size(); ++c) {
    const std::size_t index[3] = {c % g.nx, (c / g.nx) % g.ny, c / g.per_layer()};
    dem::ParticleInit q;
    q.id = c;
    q.radius = radii[c];
    q.position = in_cell(g.corner, index, g.pitch, r_max, radii[c], jitter);
    q.velocity = jitter.vector(p.random_velocity);
    store.add(q, p.params.density);
  }
  return store;
}

std::uint64_t first_rain_layer(const PackingParams& p, const LayerGrid& g, const std::vector<double>& radii,
                               Jitter& jitter, dem::ParticleStore& store) {
  const std::vector<std::size_t> cells = shuffled_cells(g, jitter);
  const std::size_t next = std::min(radii.size(), g.per_layer());
  for (const dem::ParticleInit& q : grid_layer(g, radii, 0, next, 0.0, cells, Vec3{0.0, 0.0, -p.rain_speed},
                                               p.random_velocity, p.distribution.largest_radius(), jitter))
    store.add(q, p.params.density);
  return next;
}

void rain_layers(PrepPowder& system, const PackingParams& p, const LayerGrid& g,
                 const std::vector<double>& radii, Jitter& jitter, PhaseRunner& run, double plate_z,
                 const RemainingWork& remaining, std::uint64_t& next) {
  const double r_max = p.distribution.largest_radius();
  const double drop = p.drop_height > 0.0 ? p.drop_height : 2.0 * r_max;
  const double landed_speed2 = 0.25 * p.rain_speed * p.rain_speed;
  constexpr std::int64_t kCheckEvery = 20;
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");
  while (next < radii.size()) {
    run.step(remaining);
    if (system.step_count() % kCheckEvery != 0) continue;
    // The bed's highest landed point, and the highest point of what is still falling: the next layer goes in
    // once the falling particles are below drop_height over the bed.
    const RainTops tops = system.rain_tops(landed_speed2);
    const double z_base = tops.landed + drop;
    if (tops.falling >= z_base) continue;
    PDAMP_REQUIRE(
        z_base + 2.0 * g.pitch < plate_z,
        "packing: the rained bed reached the container's top at {:.4g} m (a looser bed than planned)",
        z_base);
    const std::vector<std::size_t> cells = shuffled_cells(g, jitter);
    const std::size_t last = std::min<std::size_t>(radii.size(), next + g.per_layer());
    system.add_particles(grid_layer(g, radii, next, last, z_base, cells, Vec3{0.0, 0.0, -p.rain_speed},
                                    p.random_velocity, r_max, jitter));
    next = last;
  }
}

void settle_bed(PrepPowder& system, const PackingParams& p, PhaseRunner& run, ProtocolState& st,
                double min_settle, const RemainingWork& remaining) {
  constexpr std::int64_t kCheckEvery = 50;  // steps between checks of the kinetic energy
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");
  while (st.stage == ProtocolState::kSettle) {
    run.step(remaining);
    if (system.step_count() % kCheckEvery == 0 && system.time() >= min_settle && at_rest(system, p, false))
      break;
  }
}

void describe_deposit(const PrepPowder& system, const PackingParams& p, const LayerGrid& g,
                      double particle_volume, const dem::ContactLaw& law, PreparationResult& result) {
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  result.deposited_height = system.surface_height(size.x, size.y, g.pitch);
  result.deposited_density = particle_volume / (area * result.deposited_height);
  result.deposited_box_density = system.density_in_box(Vec3{}, size);
  result.deposited_profile = system.density_profile(area, result.deposited_height, p.profile_slices);
  result.deposited_coordination = bed_row(system, p).coordination;
  const double first = p.target_list().front();
  if (result.deposited_box_density > first - 0.5 * p.tolerance) {
    fail(
        "packing_density {}: below the density the bed settles into, {:.4f} in the cavity's box (the bed: "
        "{:.4f}, surface at {:.4g} m). A looser bed settles with adhesion, preparation.surface_energy (now "
        "{} "
        "J/m^2), with rolling resistance, preparation.rolling_friction (now {}), or by rain, "
        "preparation.deposition: rain; or fill the cavity uniformly at the target with preparation.method: "
        "fill; docs/prepare.md",
        first, result.deposited_box_density, result.deposited_density, result.deposited_height,
        law.surface_energy, law.rolling_friction);
  }
}

}  // namespace pdamp::scenario::prep
