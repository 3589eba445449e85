#pragma once
// The YAML input of a powder-only case (`kind: dem`), validated as it is read. docs/input.md describes every
// key; config.resolved.yaml echoes them with defaults filled in.
#include <yaml-cpp/yaml.h>

#include <string>

#include "dem/particle_generation.hpp"
#include "io/config_reader.hpp"
#include "scenario/dem_case.hpp"

namespace pdamp::io {

struct DemCaseConfig {
  scenario::DemCase dem_case;
  YAML::Node resolved;                    ///< every key with its value or default, plus a `derived` section
  std::vector<std::uint64_t> traced_ids;  ///< particles whose trajectories are written
  double checkpoint_interval = 0.0;       ///< s of simulated time between checkpoints; 0: none
  int threads = 1;
};

/// Reads the powder's contact law (`powder:`), shared by every kind of case. `r_max` feeds the stiffness
/// rule.
dem::ContactLaw read_contact_law(MapReader& powder, double r_max, double& density);

/// Reads the particles of a `particles:` (or `packing:`) map: exactly one of `generate`, `list` or `file`
/// (CSV), and the check of explicit particles against `max_initial_overlap` (fraction of the smaller radius).
/// The caller finishes the map.
/// What generated particles may take: the case's `memory_guard` and the structure beside them
/// (docs/reliability.md, "Estimates").
struct MemoryBudget {
  bool guard = true;
  double structure_dofs = 0.0;
};

/// A generated set that `pdamp check` summarises instead of making it (docs/reliability.md, "Estimates"): its
/// count, and what would make it, whose distribution's cut-offs are the radius bounds (bounds the drawn radii
/// approach).
struct DeferredParticles {
  bool deferred = false;
  std::size_t count = 0;
  dem::GenerationParams generation;
  double r_min() const { return generation.distribution.smallest_radius(); }
  double r_max() const { return generation.distribution.largest_radius(); }
};

/// Above this many generated particles `check` does not make them (about 0.1 s of drawing).
inline constexpr std::size_t kCheckGenerates = 100000;

/// With `deferred` given, a generated set above kCheckGenerates is checked and summarised there instead of
/// made, and the result is empty.
std::vector<dem::ParticleInit> read_particle_source(MapReader& particles, const std::string& base_dir,
                                                    const MemoryBudget& budget = {},
                                                    DeferredParticles* deferred = nullptr);

/// The time step must resolve the shortest contact (two particles of radius r_min) with 5 steps or more;
/// otherwise an error on `time.dt`.
void check_time_step(MapReader& time, double dt, const dem::ContactLaw& law, double density, double r_min);

/// Reads and validates a whole powder-only case. `base_dir` resolves relative file names (particle CSV
/// files).
/// `check_only` (pdamp check) leaves a large generated set unmade (DeferredParticles): the configuration then
/// holds no particles, and `resolved.derived` their count and radius bounds.
DemCaseConfig read_dem_case(const YAML::Node& root, const std::string& base_dir, bool check_only = false);

/// Reads particles from a CSV file with a header naming at least x, y, z, r (optional: id, vx, vy, vz, wx,
/// wy, wz); lines starting with '#' are comments, before the header too. Errors name the file and line.
std::vector<dem::ParticleInit> read_particle_csv(const std::string& file);

}  // namespace pdamp::io
