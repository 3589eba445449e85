#pragma once
// Phase 1 of the settle protocol, the deposition (docs/prepare.md, "The procedure"): the bed's powder is
// dropped into the container from a grid at once (`grid`) or rained in grid layers from just above the
// growing bed (`rain`), then left to come to rest.
//
// What the phase guarantees at its end (settle_bed's return), whatever replaces it:
// - every particle of the bed's powder is in the container, below the compression plate's start;
// - the bed is at rest: its translational kinetic energy is below rest_kinetic_energy x sum(m) g D50, and
//   for the grid no earlier than the free fall of the grid's top;
// - describe_deposit() records its density (over its surface height and in the cavity's box), profile and
//   coordination, and the first target lies above the box's density.
#include <cstdint>
#include <vector>

#include "scenario/prep/runner.hpp"
#include "scenario/prep/state.hpp"

namespace pdamp::scenario::prep {

/// The grid of the cross-section: cells of pitch 2 r_max, centred.
struct LayerGrid {
  std::size_t nx = 0, ny = 0;
  double pitch = 0.0;
  Vec3 corner;
  std::size_t per_layer() const { return nx * ny; }
};
LayerGrid layer_grid(const PackingParams& p);

/// The particles of the grid deposition: the whole grid, layer by layer from the floor.
dem::ParticleStore whole_grid(const PackingParams& p, const LayerGrid& g, const std::vector<double>& radii,
                              Jitter& jitter);
/// The rain's first layer, on the floor, in `store`; returns the first particle not yet in.
std::uint64_t first_rain_layer(const PackingParams& p, const LayerGrid& g, const std::vector<double>& radii,
                               Jitter& jitter, dem::ParticleStore& store);

/// Rain deposition: the layers after the first go in one after another, each at drop_height above the
/// highest point of the landed bed (particles slower than half the rain speed) as soon as every falling
/// particle lies below that height, moving down at rain_speed. `next`: the first particle not yet in (the
/// first layer's are in already). Returns once all are in.
void rain_layers(PrepPowder& system, const PackingParams& p, const LayerGrid& g,
                 const std::vector<double>& radii, Jitter& jitter, PhaseRunner& run, double plate_z,
                 const RemainingWork& remaining, std::uint64_t& next);

/// The rest after the deposition, checked every `check_every` steps: until at rest by the kinetic energy,
/// and no earlier than `min_settle` [s]. Re-entered on a resume while st.stage is kSettle.
void settle_bed(PrepPowder& system, const PackingParams& p, PhaseRunner& run, ProtocolState& st,
                double min_settle, const RemainingWork& remaining);

/// The deposited bed's record in `result` (density, height, profile, coordination, time); fails when the
/// first target lies below the density its box already has.
void describe_deposit(const PrepPowder& system, const PackingParams& p, const LayerGrid& g,
                      double particle_volume, const dem::ContactLaw& law, PreparationResult& result);

}  // namespace pdamp::scenario::prep
