#include "io/dem_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "dem/contact_law.hpp"
#include "dem/neighbour_search.hpp"
#include "dem/particle_generation.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::io {
namespace {

dem::SizeDistribution read_distribution(MapReader r) {
  dem::SizeDistribution d;
  d.d50 = r.number("d50", greater_than(0.0));
  d.sigma = r.number("sigma", 0.0, at_least(0.0));
  if (d.sigma > 0.0) {
    d.r_min = r.number("r_min", greater_than(0.0));
    d.r_max = r.number("r_max", greater_than(0.0));
    if (d.r_min >= d.r_max) {
      r.fail("r_min", fmt::format("{}, must be < r_max ({})", d.r_min, d.r_max));
    }
  } else {
    d.r_min = d.r_max = 0.5 * d.d50;
    r.allow("r_min");
    r.allow("r_max");
  }
  r.finish();
  return d;
}

std::vector<dem::ParticleInit> read_generated(MapReader r, const MemoryBudget& budget,
                                              DeferredParticles* deferred) {
  dem::GenerationParams g;
  g.distribution = read_distribution(r.map("distribution"));
  g.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0));
  g.arrangement = r.choice("arrangement", "grid", {"grid", "random"}) == "grid" ? dem::Arrangement::grid
                                                                                : dem::Arrangement::random;
  MapReader region = r.map("region");
  g.region_min = region.vec3("min");
  g.region_max = region.vec3("max");
  for (int k = 0; k < 3; ++k) {
    if (g.region_max[k] <= g.region_min[k]) {
      region.fail("max", fmt::format("[{}, {}, {}], must exceed min in every component", g.region_max.x,
                                     g.region_max.y, g.region_max.z));
    }
  }
  region.finish();
  g.count = static_cast<std::size_t>(r.integer("count", g.arrangement == dem::Arrangement::grid ? 0 : 1, 0));
  if (g.arrangement == dem::Arrangement::random && g.count == 0) r.fail("count", "0, must be > 0 for random");
  g.velocity = r.vec3("velocity", {});
  g.random_velocity = r.number("random_velocity", 0.0, at_least(0.0));
  r.finish();
  // Known before a particle exists: a random count the region cannot hold (no random placement without
  // overlap comes near the random close packing of spheres, 0.64; random sequential addition of equal spheres
  // jams at 0.38) and a count beyond the machine's memory.
  const std::size_t count = scenario::estimated_count(g);
  if (g.arrangement == dem::Arrangement::random) {
    const Vec3 size = g.region_max - g.region_min;
    const double fraction = static_cast<double>(count) * scenario::mean_particle_volume(g.distribution) /
                            (size.x * size.y * size.z);
    if (fraction > 0.64)
      r.fail("count",
             fmt::format("{}: those particles would fill {:.3g} of the region's volume, more than spheres "
                         "can (0.64; placed at random without overlap they jam near 0.38). Enlarge the "
                         "region, or use the grid arrangement",
                         count, fraction));
  }
  scenario::refuse_beyond_memory(
      scenario::estimate_run(static_cast<double>(count), 0.0, budget.structure_dofs, 1), budget.guard,
      r.path_of("count"));
  try {
    if (deferred != nullptr && count > kCheckGenerates) {
      *deferred = {true, dem::check_generation(g), g};
      return {};
    }
    return dem::generate_particles(g);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", r.path(), e.what()));
  }
}

std::vector<dem::ParticleInit> read_listed(std::vector<MapReader> items) {
  std::vector<dem::ParticleInit> out;
  for (MapReader& item : items) {
    dem::ParticleInit p;
    p.id = static_cast<std::uint64_t>(item.integer("id", static_cast<std::int64_t>(out.size()), 0));
    p.position = item.vec3("position");
    p.velocity = item.vec3("velocity", {});
    p.angular_velocity = item.vec3("angular_velocity", {});
    p.radius = item.number("radius", greater_than(0.0));
    p.kinematic = item.boolean("kinematic", false);
    item.finish();
    out.push_back(p);
  }
  return out;
}

/// Explicit particles must not overlap by more than `limit` times the smaller radius.
void check_initial_overlaps(const std::vector<dem::ParticleInit>& particles, double limit,
                            const std::string& key) {
  std::vector<Vec3> x;
  std::vector<double> r;
  for (const auto& p : particles) {
    x.push_back(p.position);
    r.push_back(p.radius);
  }
  dem::PairList pairs;
  dem::build_pair_list(x, r, 0.0, 1, pairs);
  for (dem::Index i = 0; i < pairs.n_rows(); ++i) {
    for (std::uint32_t k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
      const dem::Index j = pairs.partners[k];
      const double overlap = r[i] + r[j] - norm(x[j] - x[i]);
      const double relative = overlap / std::min(r[i], r[j]);
      if (relative > limit) {
        throw Error(
            fmt::format("{}: particles {} and {} overlap by {:.4g} m ({:.3g} of the smaller radius), more "
                        "than particles.max_initial_overlap = {}",
                        key, particles[i].id, particles[j].id, overlap, relative, limit));
      }
    }
  }
}

dem::PlaneWall read_wall(MapReader& r, std::size_t index) {
  dem::PlaneWall wall;
  wall.name = r.text("name", fmt::format("wall{}", index));
  wall.point = r.vec3("point");
  const Vec3 normal = r.vec3("normal");
  if (norm(normal) == 0.0) r.fail("normal", "[0, 0, 0], must be a non-zero vector");
  wall.normal = normal / norm(normal);
  const bool friction_given = r.has("friction");
  wall.friction = r.number("friction", -1.0, at_least(-1.0));
  if (wall.friction < 0.0 && wall.friction != -1.0)
    r.fail("friction", fmt::format("{}, must be >= 0", wall.friction));
  if (!friction_given) r.forget("friction");  // the powder's friction, not a value of its own
  r.allow("motion");
  if (r.has("motion")) {
    MapReader motion = r.map("motion");
    for (const char* key : {"velocity", "times", "displacements"}) motion.allow(key);
    const bool by_velocity = motion.has("velocity");
    const bool by_table = motion.has("times") || motion.has("displacements");
    if (by_velocity == by_table) {
      motion.fail(
          "velocity",
          "give either velocity: [vx, vy, vz], or times: [...] with displacements: [[dx, dy, dz], ...]");
    }
    if (by_velocity) {
      wall.motion.kind = dem::WallMotion::Kind::velocity;
      wall.motion.velocity = motion.vec3("velocity");
    } else {
      wall.motion.kind = dem::WallMotion::Kind::displacement_table;
      wall.motion.times = motion.numbers("times");
      wall.motion.displacements = motion.vec3_list("displacements");
      if (wall.motion.times.size() != wall.motion.displacements.size() || wall.motion.times.empty()) {
        motion.fail("displacements", fmt::format("{} entries, must match times ({} entries, at least 1)",
                                                 wall.motion.displacements.size(), wall.motion.times.size()));
      }
      if (!std::is_sorted(wall.motion.times.begin(), wall.motion.times.end()) ||
          std::adjacent_find(wall.motion.times.begin(), wall.motion.times.end()) != wall.motion.times.end()) {
        motion.fail("times", "must be strictly increasing");
      }
    }
    motion.finish();
  }
  r.finish();
  return wall;
}

}  // namespace

dem::ContactLaw read_contact_law(MapReader& powder, double r_max, double& density) {
  dem::ContactLaw law;
  density = powder.number("density", 8000.0, greater_than(0.0));
  const double surface_energy = powder.number("surface_energy", 0.0, at_least(0.0));
  if (powder.has("stiffness") && powder.has("stiffness_rule")) {
    powder.fail("stiffness", "give either stiffness (k_N in N/m) or stiffness_rule, not both");
  }
  if (powder.has("stiffness_rule")) {
    MapReader rule = powder.map("stiffness_rule");
    const double c_g = rule.number("penetration", greater_than(0.0));
    const double v_max = rule.number("max_velocity", at_least(0.0));
    rule.finish();
    law.normal_stiffness = dem::stiffness_from_penetration_rule(c_g, v_max, r_max, density, surface_energy);
    if (!(law.normal_stiffness > 0.0)) powder.fail("stiffness_rule", "gives k_N = 0; set max_velocity > 0");
    powder.allow("stiffness");
  } else {
    law.normal_stiffness = powder.number("stiffness", greater_than(0.0));
    powder.allow("stiffness_rule");
  }
  const double restitution = powder.number("restitution", in_range(0.0, 1.0));
  law.damping_factor = dem::damping_factor_from_restitution(restitution);
  law.friction = powder.number("friction", at_least(0.0));
  const double poisson = powder.number("poisson", 0.27, in_range(0.0, 0.5));
  law.tangential_stiffness = dem::tangential_stiffness_from_poisson(law.normal_stiffness, poisson);
  law.surface_energy = surface_energy;
  law.adhesion_distance =
      powder.number("adhesion_distance", surface_energy > 0.0 ? 0.02 * r_max : 0.0, at_least(0.0));
  if (surface_energy > 0.0 && law.adhesion_distance <= 0.0) {
    powder.fail("adhesion_distance",
                fmt::format("{}, must be > 0 when surface_energy > 0", law.adhesion_distance));
  }
  law.rolling_friction = powder.number("rolling_friction", 0.0, at_least(0.0));
  return law;
}

std::vector<dem::ParticleInit> read_particle_csv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot open particle file", file));
  std::string line;
  int line_number = 0;
  // Leading '#' lines are comments, e.g. the metadata block of a packing file from pdamp prepare.
  do {
    if (!std::getline(in, line)) throw Error(fmt::format("{}: empty particle file", file));
    ++line_number;
  } while (line.empty() || line[0] == '#');
  std::map<std::string, int> column;
  {
    std::stringstream header(line);
    std::string name;
    int c = 0;
    while (std::getline(header, name, ',')) {
      name.erase(std::remove_if(name.begin(), name.end(), ::isspace), name.end());
      // A name given twice would leave fewer columns than values per row, and the last index past the row.
      if (!column.emplace(name, c++).second) {
        throw Error(fmt::format("{}:{}: column '{}' appears twice in the header", file, line_number, name));
      }
    }
  }
  for (const char* required : {"x", "y", "z", "r"}) {
    if (!column.count(required)) {
      throw Error(
          fmt::format("{}:{}: header lacks column '{}' (needs x,y,z,r; optional id,vx,vy,vz,wx,wy,wz)", file,
                      line_number, required));
    }
  }
  std::vector<dem::ParticleInit> out;
  std::unordered_map<std::uint64_t, int> id_line;  // where each id was first seen
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> values;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) {
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      while (used < cell.size() && std::isspace(static_cast<unsigned char>(cell[used]))) ++used;
      if (used == 0 || used != cell.size()) {
        throw Error(fmt::format("{}:{}: '{}' is not a number", file, line_number, cell));
      }
      if (!std::isfinite(value)) {
        throw Error(fmt::format("{}:{}: '{}' is not a finite number", file, line_number, cell));
      }
      values.push_back(value);
    }
    if (values.size() != column.size()) {
      throw Error(fmt::format("{}:{}: {} values, the header has {} columns", file, line_number, values.size(),
                              column.size()));
    }
    auto get = [&](const char* name, double fallback) {
      auto it = column.find(name);
      return it == column.end() ? fallback : values[it->second];
    };
    dem::ParticleInit p;
    const double id = get("id", static_cast<double>(out.size()));
    if (!(id >= 0.0 && id == std::floor(id) && id < 9.0e15)) {
      throw Error(fmt::format("{}:{}: id {}, must be a whole number >= 0", file, line_number, id));
    }
    p.id = static_cast<std::uint64_t>(id);
    if (const auto [seen, fresh] = id_line.emplace(p.id, line_number); !fresh) {
      throw Error(fmt::format("{}:{}: id {} again (first on line {}); every particle needs its own id", file,
                              line_number, p.id, seen->second));
    }
    p.position = {get("x", 0), get("y", 0), get("z", 0)};
    p.velocity = {get("vx", 0), get("vy", 0), get("vz", 0)};
    p.angular_velocity = {get("wx", 0), get("wy", 0), get("wz", 0)};
    p.radius = get("r", 0);
    if (!(p.radius > 0.0))
      throw Error(fmt::format("{}:{}: radius {}, must be > 0", file, line_number, p.radius));
    out.push_back(p);
  }
  return out;
}

std::vector<dem::ParticleInit> read_particle_source(MapReader& particles, const std::string& base_dir,
                                                    const MemoryBudget& budget, DeferredParticles* deferred) {
  std::vector<dem::ParticleInit> result;
  const int sources = particles.has("generate") + particles.has("list") + particles.has("file");
  if (sources != 1) {
    particles.fail("generate", fmt::format("give exactly one of generate, list or file ({} given)", sources));
  }
  if (particles.has("generate")) {
    result = read_generated(particles.map("generate"), budget, deferred);
  } else if (particles.has("list")) {
    result = read_listed(particles.map_list("list"));
    if (result.empty()) particles.fail("list", "empty, expected at least one particle");
  } else {
    std::filesystem::path file = particles.text("file");
    if (file.is_relative()) file = std::filesystem::absolute(std::filesystem::path(base_dir) / file);
    particles.record("file", YAML::Node(file.string()));
    result = read_particle_csv(file.string());
    if (result.empty()) particles.fail("file", fmt::format("'{}' holds no particles", file.string()));
  }
  particles.allow("generate");
  particles.allow("list");
  particles.allow("file");
  const double overlap_limit = particles.number("max_initial_overlap", 0.1, at_least(0.0));
  if (!particles.has("generate")) check_initial_overlaps(result, overlap_limit, particles.path());
  return result;
}

void check_time_step(MapReader& time, double dt, const dem::ContactLaw& law, double density, double r_min) {
  const double t_contact = scenario::shortest_contact_time(law, density, r_min);
  if (dt > t_contact / 5.0) {
    time.fail("dt",
              fmt::format("{}, must be <= {:.4g} s: the shortest contact (two particles of radius {:.4g} m) "
                          "lasts {:.4g} s and needs at least 5 steps (10 to 50 are usual)",
                          dt, t_contact / 5.0, r_min, t_contact));
  }
}

DemCaseConfig read_dem_case(const YAML::Node& root, const std::string& base_dir, bool check_only) {
  DemCaseConfig config;
  config.resolved = YAML::Node(YAML::NodeType::Map);
  MapReader top(root, "", config.resolved);
  expect_kind(top, "dem", "a powder-only case");
  const bool memory_guard = top.boolean("memory_guard", true);
  scenario::DemCase& c = config.dem_case;

  // Particles first: the stiffness rule and the time-step check need their sizes.
  MapReader particles = top.map("particles");
  DeferredParticles deferred;
  c.particles =
      read_particle_source(particles, base_dir, {memory_guard, 0.0}, check_only ? &deferred : nullptr);
  particles.finish();

  double r_min = deferred.r_min(), r_max = deferred.r_max();
  if (!deferred.deferred) {
    r_min = r_max = c.particles.front().radius;
    for (const auto& p : c.particles) {
      r_min = std::min(r_min, p.radius);
      r_max = std::max(r_max, p.radius);
    }
  }
  const std::size_t n_particles = deferred.deferred ? deferred.count : c.particles.size();

  MapReader powder = top.map("powder");
  c.params.law = read_contact_law(powder, r_max, c.params.density);
  powder.finish();

  c.params.gravity = top.vec3("gravity", {0.0, 0.0, -9.81});

  MapReader time = top.map("time");
  c.params.dt = time.number("dt", greater_than(0.0));
  c.duration = time.number("duration", greater_than(0.0));
  check_time_step(time, c.params.dt, c.params.law, c.params.density, r_min);
  const double t_contact = scenario::shortest_contact_time(c.params.law, c.params.density, r_min);
  time.finish();

  MapReader neighbour = top.map("neighbour", false);
  c.params.skin = neighbour.number("skin", 0.2 * r_min, greater_than(0.0));
  neighbour.finish();

  std::size_t index = 0;
  for (MapReader& wall : top.map_list("walls")) c.walls.push_back(read_wall(wall, index++));

  MapReader output = top.map("output", false);
  c.series_interval =
      output.number("series_interval", std::max(c.params.dt, c.duration / 1000.0), greater_than(0.0));
  c.snapshot_interval = output.number("snapshot_interval", c.duration / 20.0, at_least(0.0));
  config.checkpoint_interval = output.number("checkpoint_interval", c.duration / 10.0, at_least(0.0));
  for (std::int64_t id : output.integers("trace")) {
    // Generated particles have the ids 0 to count - 1.
    const bool exists = deferred.deferred ? static_cast<std::size_t>(id) < deferred.count
                                          : std::any_of(c.particles.begin(), c.particles.end(),
                                                        [id](const dem::ParticleInit& p) {
                                                          return p.id == static_cast<std::uint64_t>(id);
                                                        });
    if (!exists) output.fail("trace", fmt::format("particle id {} does not exist", id));
    config.traced_ids.push_back(static_cast<std::uint64_t>(id));
  }
  output.finish();
  config.threads = static_cast<int>(top.integer("threads", 1, 1));
  top.finish();

  YAML::Node derived = config.resolved["derived"];
  derived["n_particles"] = n_particles;
  derived["normal_stiffness"] = c.params.law.normal_stiffness;
  derived["tangential_stiffness"] = c.params.law.tangential_stiffness;
  derived["damping_factor"] = c.params.law.damping_factor;
  derived["r_min"] = r_min;
  derived["r_max"] = r_max;
  derived["shortest_contact_time"] = t_contact;
  derived["steps_per_shortest_contact"] = t_contact / c.params.dt;
  derived["n_steps"] = scenario::step_count(c.duration, c.params.dt);
  return config;
}

}  // namespace pdamp::io
