#include "io/packing_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "dem/contact_law.hpp"
#include "io/dem_config.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::io {
namespace {

// The paper's size distribution (docs/model.md section 5); r_min and r_max scale with D50.
constexpr double kPaperD50 = 1.0e-3;
constexpr double kPaperSigma = 0.2707;
constexpr double kPaperRMin = 0.353414e-3;
constexpr double kPaperRMax = 0.707385e-3;

dem::SizeDistribution read_distribution(MapReader r) {
  dem::SizeDistribution d;
  d.d50 = r.number("d50", kPaperD50, greater_than(0.0));
  d.sigma = r.number("sigma", kPaperSigma, at_least(0.0));
  if (d.sigma > 0.0) {
    const double scale = d.d50 / kPaperD50;
    d.r_min = r.number("r_min", kPaperRMin * scale, greater_than(0.0));
    d.r_max = r.number("r_max", kPaperRMax * scale, greater_than(0.0));
    if (d.r_min >= d.r_max) r.fail("r_min", fmt::format("{}, must be < r_max ({})", d.r_min, d.r_max));
    if (2.0 * d.r_min > d.d50 || 2.0 * d.r_max < d.d50) {
      r.fail("d50", fmt::format("{}, must lie between 2 r_min ({}) and 2 r_max ({})", d.d50, 2.0 * d.r_min,
                                2.0 * d.r_max));
    }
  } else {
    d.r_min = d.r_max = 0.5 * d.d50;
    r.allow("r_min");
    r.allow("r_max");
  }
  r.finish();
  return d;
}

/// The powder mapping with the paper's values filled in where a key is absent: `kind: dem` cases must give
/// restitution, friction and the stiffness, a packing defaults to the paper's powder.
YAML::Node powder_with_defaults(const YAML::Node& given) {
  YAML::Node powder = given && given.IsMap() ? YAML::Clone(given) : YAML::Node(YAML::NodeType::Map);
  auto absent = [&powder](const char* key) { return !powder[key] || powder[key].IsNull(); };
  if (absent("restitution")) powder["restitution"] = 0.4;
  if (absent("friction")) powder["friction"] = 0.4;
  if (absent("stiffness") && absent("stiffness_rule")) {
    YAML::Node rule(YAML::NodeType::Map);
    rule["penetration"] = kPaperPenetration;
    rule["max_velocity"] = paper_max_velocity();
    powder["stiffness_rule"] = rule;
  }
  return powder;
}

}  // namespace

double paper_max_velocity() {
  // k_N = 8 pi rho V_max^2 r_max / c_g^2 solved for V_max.
  const double k_n = 5642.0, rho = 8000.0;
  return std::sqrt(k_n * kPaperPenetration * kPaperPenetration / (8.0 * std::numbers::pi * rho * kPaperRMax));
}

PackingConfig read_packing_case(const YAML::Node& root) {
  PackingConfig config;
  config.resolved = YAML::Node(YAML::NodeType::Map);
  MapReader top(root, "", config.resolved);
  const std::string kind = top.text("kind");
  if (kind != "packing") top.fail("kind", fmt::format("'{}', pdamp prepare needs kind: packing", kind));
  top.allow("derived");
  // Not in the record: the packing's resolved keys name its cache file, and the guard does not change it.
  const bool memory_guard = top.boolean("memory_guard", true);
  top.forget("memory_guard");
  scenario::PackingParams& p = config.params;

  // One target or an ascending list of them (docs/prepare.md: one bed, one compression through them all).
  if (root["packing_density"] && root["packing_density"].IsSequence()) {
    p.targets = top.numbers("packing_density");
    if (p.targets.empty()) top.fail("packing_density", "[], give at least one target");
    for (std::size_t k = 0; k < p.targets.size(); ++k) {
      if (!(p.targets[k] > 0.0))
        top.fail("packing_density", fmt::format("entry {} ({}), must be > 0", k, p.targets[k]));
    }
    for (std::size_t k = 1; k < p.targets.size(); ++k) {
      if (!(p.targets[k] > p.targets[k - 1])) {
        top.fail("packing_density", fmt::format("entry {} ({}) must exceed entry {} ({}): the targets ascend",
                                                k, p.targets[k], k - 1, p.targets[k - 1]));
      }
    }
    p.packing_density = p.targets.front();
  } else {
    p.packing_density = top.number("packing_density", greater_than(0.0));
    p.targets = {p.packing_density};
  }
  // Above the densest packing of equal spheres (pi / sqrt 18 = 0.7405) no sphere packing exists; random
  // packings jam near 0.64, which the run detects from the overlaps.
  if (p.targets.back() >= 0.74) {
    top.fail("packing_density", fmt::format("{}, must be < 0.74 (no sphere packing is denser than 0.7405; "
                                            "random packings jam near 0.64)",
                                            p.targets.back()));
  }
  p.seed = static_cast<std::uint64_t>(top.integer("seed", 1, 0));
  config.threads = static_cast<int>(top.integer("threads", 1, 1));
  p.gravity = top.number("gravity", 9.81, greater_than(0.0));

  MapReader cavity = top.map("cavity", false);
  p.cavity_size = cavity.vec3("size", {0.018, 0.018, 0.110});
  for (int k = 0; k < 3; ++k) {
    if (!(p.cavity_size[k] > 0.0)) {
      cavity.fail("size", fmt::format("[{}, {}, {}], every extent must be > 0", p.cavity_size.x,
                                      p.cavity_size.y, p.cavity_size.z));
    }
  }
  cavity.finish();

  top.allow("powder");
  if (root["powder"] && !root["powder"].IsNull() && !root["powder"].IsMap()) {
    top.fail("powder", "expected a mapping of keys to values");
  }
  MapReader powder(powder_with_defaults(root["powder"]), "powder", config.resolved["powder"]);
  p.distribution = read_distribution(powder.map("distribution", false));
  const double r_max = p.distribution.r_max, r_min = p.distribution.r_min;
  for (int k = 0; k < 3; ++k) {
    if (p.cavity_size[k] < 2.0 * r_max) {
      cavity.fail("size", fmt::format("[{}, {}, {}], every extent must hold the largest particle (2 r_max = "
                                      "{} m)",
                                      p.cavity_size.x, p.cavity_size.y, p.cavity_size.z, 2.0 * r_max));
    }
  }
  p.params.law = read_contact_law(powder, r_max, p.params.density);
  p.powder_friction = p.params.law.friction;
  p.powder_surface_energy = p.params.law.surface_energy;
  // The law keeps only the derived coefficients; the values as read are in the resolved tree.
  p.restitution = config.resolved["powder"]["restitution"].as<double>();
  p.poisson = config.resolved["powder"]["poisson"].as<double>();
  powder.finish();

  const double t_contact = scenario::shortest_contact_time(p.params.law, p.params.density, r_min);
  MapReader time = top.map("time", false);
  // dt may be given as a number of steps per shortest contact, which stays valid when a study scales the
  // powder (its size or stiffness) under a fixed preparation case.
  if (time.has("dt") && time.has("steps_per_contact")) {
    time.fail("steps_per_contact", "give either time.dt or time.steps_per_contact, not both");
  }
  // How dt follows a contact law: the deposition may have its own stiffness (preparation.stiffness), and
  // then its own dt by the same rule, unless dt is given.
  double steps_per_contact = 0.0;
  const bool dt_given = time.has("dt");
  if (time.has("steps_per_contact")) {
    steps_per_contact = time.number("steps_per_contact", at_least(5.0));
    p.params.dt = t_contact / steps_per_contact;
  } else {
    p.params.dt = time.number("dt", scenario::default_time_step(p.params.law, p.params.density, r_min),
                              greater_than(0.0));
  }
  if (p.params.dt > t_contact / 5.0) {
    time.fail("dt",
              fmt::format("{}, must be <= {:.4g} s: the shortest contact (two particles of radius {:.4g} m) "
                          "lasts {:.4g} s and needs at least 5 steps (10 to 50 are usual)",
                          p.params.dt, t_contact / 5.0, r_min, t_contact));
  }
  p.max_time = time.number("max_duration", 2.0, greater_than(0.0));
  time.finish();

  MapReader neighbour = top.map("neighbour", false);
  p.params.skin = neighbour.number("skin", 0.2 * r_min, greater_than(0.0));
  neighbour.finish();

  MapReader prep = top.map("preparation", false);
  p.method = prep.choice("method", "settle", {"settle", "fill"}) == "fill" ? scenario::PackingMethod::fill
                                                                           : scenario::PackingMethod::settle;
  p.params.law.friction = prep.number("friction", p.powder_friction, at_least(0.0));
  p.params.law.surface_energy = prep.number("surface_energy", p.powder_surface_energy, at_least(0.0));
  if (p.params.law.surface_energy > 0.0 && p.params.law.adhesion_distance == 0.0) {
    p.params.law.adhesion_distance = 0.02 * r_max;  // the powder's default range (docs/dem.md)
  }
  p.powder_rolling_friction = p.params.law.rolling_friction;
  p.params.law.rolling_friction = prep.number("rolling_friction", p.powder_rolling_friction, at_least(0.0));
  // Read only when given, so that the resolved tree (and the packing cache's key) of a case without it stays
  // as it was.
  const double deposition_stiffness =
      prep.has("stiffness") ? prep.number("stiffness", greater_than(0.0)) : p.params.law.normal_stiffness;
  if (deposition_stiffness != p.params.law.normal_stiffness) {
    p.deposition_stiffness = deposition_stiffness;
    const dem::ContactLaw law = p.deposition_law();
    const double t_deposit = scenario::shortest_contact_time(law, p.params.density, r_min);
    if (steps_per_contact > 0.0) {
      p.deposition_dt = t_deposit / steps_per_contact;
    } else if (!dt_given) {
      p.deposition_dt = scenario::default_time_step(law, p.params.density, r_min);
    } else if (p.params.dt > t_deposit / 5.0) {
      prep.fail("stiffness",
                fmt::format("{}: time.dt = {} s leaves the deposition's shortest contact ({:.4g} s) fewer "
                            "than 5 steps; give time.steps_per_contact, so that each phase's dt follows its "
                            "own stiffness",
                            deposition_stiffness, p.params.dt, t_deposit));
    }
  }
  // The deposition's own resolution (docs/prepare.md, "The phases' time steps"): the cohesive rain needs its
  // landing contacts resolved (7.5 steps per shortest contact make the bed of 15, fewer densify it), while
  // the compression, the closing and the rests may run at time.steps_per_contact. Read only when given, as
  // above.
  if (prep.has("steps_per_contact")) {
    const double spc = prep.number("steps_per_contact", at_least(5.0));
    const double t_deposit = scenario::shortest_contact_time(p.deposition_law(), p.params.density, r_min);
    p.deposition_dt = t_deposit / spc;
  }
  p.deposition = prep.choice("deposition", "grid", {"grid", "rain"}) == "rain"
                     ? scenario::DepositionMethod::rain
                     : scenario::DepositionMethod::grid;
  p.rain_speed = prep.number("rain_speed", 0.2, greater_than(0.0));
  p.drop_height = prep.number("drop_height", 2.0 * r_max, greater_than(0.0));
  p.headroom = prep.number("headroom", 5.0 * p.distribution.d50, greater_than(0.0));
  p.closing_strain = prep.number("closing_strain", 0.02, greater_than(0.0));
  // The compression (and the packings' relaxation) may use another law than the deposition.
  MapReader compression = prep.map("compression", false);
  p.compression_friction = compression.number("friction", p.params.law.friction, at_least(0.0));
  p.compression_surface_energy =
      compression.number("surface_energy", p.params.law.surface_energy, at_least(0.0));
  p.compression_rolling_friction =
      compression.number("rolling_friction", p.params.law.rolling_friction, at_least(0.0));
  p.compression_gravity = compression.boolean("gravity", true);
  compression.finish();
  p.relax_with_deposition_law =
      prep.choice("relaxation_law", "compression", {"compression", "deposition"}) == "deposition";
  p.wall_friction = prep.number("side_wall_friction", 0.0, at_least(0.0));
  p.random_velocity = prep.number("random_velocity", 0.05, at_least(0.0));
  p.kinetic_energy_ratio = prep.number("rest_kinetic_energy", 1e-5, greater_than(0.0));
  p.force_balance = prep.number("rest_force_balance", 0.01, greater_than(0.0));
  p.compression_speed = prep.number("compression_speed", 0.05, greater_than(0.0));
  p.deceleration_time = prep.number("deceleration_time", 0.02, at_least(0.0));
  p.min_relaxation_time = prep.number("min_relaxation_time", 50.0 * t_contact, at_least(0.0));
  p.max_relaxation_time = prep.number("max_relaxation_time", 0.25, greater_than(0.0));
  if (p.max_relaxation_time <= p.min_relaxation_time)
    prep.fail("max_relaxation_time", fmt::format("{}, must exceed min_relaxation_time ({})",
                                                 p.max_relaxation_time, p.min_relaxation_time));
  // Read only when given, so that the resolved tree (and the packing cache's key) of a case without it stays
  // as it was.
  if (prep.has("gravity_ramp")) {
    p.gravity_ramp = prep.number("gravity_ramp", at_least(0.0));
    if (p.gravity_ramp > 0.0 && p.compression_gravity)
      prep.fail("gravity_ramp", fmt::format("{} s: the weight comes back onto the closed boxes only after a "
                                            "compression without it; set preparation.compression.gravity: "
                                            "false, or gravity_ramp: 0",
                                            p.gravity_ramp));
    if (p.gravity_ramp >= p.max_relaxation_time)
      prep.fail("gravity_ramp", fmt::format("{} s, must be shorter than max_relaxation_time ({} s)",
                                            p.gravity_ramp, p.max_relaxation_time));
  }
  if (prep.has("rotational_inertia_scale"))
    p.rotational_inertia_scale = prep.number("rotational_inertia_scale", in_range(1.0, 100.0));
  p.max_overlap = prep.number("max_overlap", 0.05, greater_than(0.0));
  p.tolerance = prep.number("tolerance", 1e-3, greater_than(0.0));
  p.profile_slices = static_cast<int>(prep.integer("profile_slices", 10, 1));
  if (prep.has("bed_target")) {
    const double densest = p.targets.empty() ? p.packing_density : p.targets.back();
    p.bed_target = prep.number("bed_target", greater_than(0.0));
    if (p.bed_target < densest || p.bed_target >= 1.0) {
      prep.fail("bed_target", fmt::format("{}, must lie in [{}, 1): the bed holds at least the densest "
                                          "target's powder",
                                          p.bed_target, densest));
    }
  }
  p.fill_time = prep.number("fill_time", 0.05, greater_than(0.0));
  p.gas_velocity = prep.number("gas_velocity", 0.2, greater_than(0.0));
  prep.finish();
  top.finish();

  // What the run will do, for config.resolved and `pdamp prepare --check`.
  const double box_volume = p.cavity_size.x * p.cavity_size.y * p.cavity_size.z;
  // The settle protocol's bed holds the densest target's particles in the cavity plus the headroom.
  const double bed_volume = p.method == scenario::PackingMethod::fill
                                ? p.packing_density * box_volume
                                : (std::isnan(p.bed_target) ? p.targets.back() : p.bed_target) * box_volume *
                                      (1.0 + p.headroom / p.cavity_size.z);
  // Counted by drawing the radii when that is quick, else from the mean particle volume (a powder of D50 = 50
  // um in the paper's cavity has 4e8 particles: drawing them took minutes and gigabytes, issue 13 item 4).
  const double expected = bed_volume / scenario::mean_particle_volume(p.distribution);
  const std::size_t n_particles = expected < 5e6
                                      ? scenario::radii_for_volume(p.distribution, p.seed, bed_volume).size()
                                      : static_cast<std::size_t>(std::llround(expected));
  scenario::refuse_beyond_memory(scenario::estimate_run(static_cast<double>(n_particles), 0.0, 0.0, 1),
                                 memory_guard, "packing_density");
  const double pitch = 2.0 * r_max;
  const double per_layer = std::floor(p.cavity_size.x / pitch) * std::floor(p.cavity_size.y / pitch);
  YAML::Node derived = config.resolved["derived"];
  derived["n_particles"] = n_particles;
  derived["particle_volume"] = bed_volume;
  if (p.method == scenario::PackingMethod::fill) {
    const double expansion = scenario::fill_expansion(p.cavity_size, pitch, n_particles);
    derived["fill_expansion"] = expansion;
    derived["grid_height"] = expansion * p.cavity_size.z;
  } else {
    derived["grid_height"] = std::ceil(static_cast<double>(n_particles) / per_layer) * pitch;
  }
  derived["normal_stiffness"] = p.params.law.normal_stiffness;
  derived["tangential_stiffness"] = p.params.law.tangential_stiffness;
  derived["damping_factor"] = p.params.law.damping_factor;
  derived["shortest_contact_time"] = t_contact;
  derived["steps_per_shortest_contact"] = t_contact / p.params.dt;
  if (p.deposition_differs()) {
    derived["deposition_normal_stiffness"] = p.deposition_law().normal_stiffness;
    derived["deposition_dt"] = p.deposition_dt > 0.0 ? p.deposition_dt : p.params.dt;
  }
  return config;
}

}  // namespace pdamp::io
