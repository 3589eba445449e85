#include "io/damper_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/dem_config.hpp"
#include "io/structure_config.hpp"
#include "scenario/dem_case.hpp"

namespace pdamp::io {

Vec3 orientation_gravity(const std::string& orientation, double g) {
  if (orientation == "upright") return {0.0, 0.0, -g};
  if (orientation == "upside_down") return {0.0, 0.0, g};
  if (orientation == "horizontal") return {0.0, -g, 0.0};
  fail("unknown orientation '{}'", orientation);
}


DamperCaseConfig read_damper_case(const YAML::Node& root, const std::string& base_dir) {
  DamperCaseConfig config;
  config.resolved = YAML::Node(YAML::NodeType::Map);
  MapReader top(root, "", config.resolved);
  const std::string kind = top.choice("kind", "", {"dem", "structure", "damper"});
  if (kind != "damper") top.fail("kind", fmt::format("'{}' is not a damper case", kind));
  scenario::DamperCase& d = config.damper;

  // The structure.
  if (top.has("orientation") && top.has("gravity"))
    top.fail("gravity", "give either orientation or gravity, not both");
  const bool gravity_given = top.has("gravity");
  StructureCaseConfig structure;
  structure.resolved = config.resolved;
  read_structure(top, base_dir, structure);
  d.mesh = std::move(structure.mesh);
  d.structure = structure.structure;
  d.monitor = structure.monitor;
  if (gravity_given) {
    config.orientation = "custom";
    top.allow("orientation");
  } else {
    config.orientation = top.choice("orientation", "upright", {"upright", "upside_down", "horizontal"});
    d.structure.gravity = orientation_gravity(config.orientation);
    config.resolved["gravity"] = std::vector<double>{d.structure.gravity.x, d.structure.gravity.y, d.structure.gravity.z};
  }
  d.interface_set = top.text("interface", "cavity");
  if (!d.mesh.face_sets.count(d.interface_set)) {
    std::vector<std::string> names;
    for (const auto& [n, faces] : d.mesh.face_sets) names.push_back(n);
    top.fail("interface", fmt::format("'{}' is not a face set of the mesh; available: {}", d.interface_set,
                                      fmt::join(names, ", ")));
  }
  // The cavity's bounding box, from the interface faces.
  config.cavity_lo = {INFINITY, INFINITY, INFINITY};
  config.cavity_hi = {-INFINITY, -INFINITY, -INFINITY};
  for (const fem::Quad4Face& face : d.mesh.face_sets.at(d.interface_set))
    for (std::int32_t node : face.nodes)
      for (int c = 0; c < 3; ++c) {
        config.cavity_lo[c] = std::min(config.cavity_lo[c], d.mesh.nodes[node][c]);
        config.cavity_hi[c] = std::max(config.cavity_hi[c], d.mesh.nodes[node][c]);
      }

  // The packing, placed into the cavity.
  MapReader packing = top.map("packing");
  d.particles = read_particle_source(packing, base_dir);
  const bool from_file = packing.has("file");
  const std::string place = packing.choice("place", from_file ? "cavity" : "absolute", {"cavity", "absolute"});
  if (place == "cavity") {
    // File positions are relative to the packing box's lower corner, which goes to the cavity's.
    for (dem::ParticleInit& p : d.particles) p.position += config.cavity_lo;
  }
  const double wall_overlap = packing.number("max_wall_overlap", 0.1, at_least(0.0));
  for (const dem::ParticleInit& p : d.particles) {
    for (int c = 0; c < 3; ++c) {
      const double below = config.cavity_lo[c] - (p.position[c] - p.radius);
      const double above = (p.position[c] + p.radius) - config.cavity_hi[c];
      if (std::max(below, above) > wall_overlap * p.radius) {
        packing.fail(from_file ? "file" : "list",
                     fmt::format("particle {} at ({:.6g}, {:.6g}, {:.6g}) m, radius {:.6g} m, reaches {:.3g} m "
                                 "beyond the cavity [{:.6g}, {:.6g}] along {} (limit max_wall_overlap {} of its "
                                 "radius)",
                                 p.id, p.position.x, p.position.y, p.position.z, p.radius, std::max(below, above),
                                 config.cavity_lo[c], config.cavity_hi[c], "xyz"[c], wall_overlap));
      }
    }
  }
  packing.finish();
  double r_min = d.particles.front().radius, r_max = r_min;
  for (const auto& p : d.particles) r_min = std::min(r_min, p.radius), r_max = std::max(r_max, p.radius);

  MapReader powder = top.map("powder");
  d.powder.law = read_contact_law(powder, r_max, d.powder.density);
  d.face_friction = powder.number("wall_friction", d.powder.law.friction, at_least(0.0));
  powder.finish();
  d.powder.gravity = d.structure.gravity;

  // Time.
  MapReader time = top.map("time");
  d.dynamics.dt = time.number("dt", greater_than(0.0));
  d.powder.dt = d.dynamics.dt;
  d.duration = time.number("duration", greater_than(0.0));
  d.dynamics.rho_inf = time.number("rho_inf", 0.8, in_range(0.0, 1.0));
  check_time_step(time, d.dynamics.dt, d.powder.law, d.powder.density, r_min);
  time.finish();

  read_newton(top, d.dynamics.newton);

  MapReader coupling = top.map("coupling", false);
  coupling::CouplingParams& cp = d.coupling;
  cp.tolerance = coupling.number("tolerance", 1e-3, greater_than(0.0));
  cp.max_iterations = static_cast<int>(coupling.integer("max_iterations", 50, 1));
  cp.continue_at_max = coupling.choice("on_max_iterations", "error", {"error", "continue"}) == "continue";
  cp.predictor = coupling.choice("predictor", "taylor", {"taylor", "constant"}) == "taylor"
                     ? coupling::InterfacePredictor::kTaylor
                     : coupling::InterfacePredictor::kConstant;
  const std::string relaxation = coupling.choice("relaxation", "none", {"none", "fixed", "aitken"});
  cp.relaxation = relaxation == "none"    ? coupling::Relaxation::kNone
                  : relaxation == "fixed" ? coupling::Relaxation::kFixed
                                          : coupling::Relaxation::kAitken;
  cp.relaxation_factor =
      coupling.number("relaxation_factor", relaxation == "none" ? 1.0 : 0.5, greater_than(0.0));
  if (cp.relaxation_factor > 1.0)
    coupling.fail("relaxation_factor", fmt::format("{}, must be in (0, 1]", cp.relaxation_factor));
  cp.full_reevaluation = coupling.choice("reevaluation", "faces", {"faces", "full"}) == "full";
  coupling.finish();

  MapReader neighbour = top.map("neighbour", false);
  d.powder.skin = neighbour.number("skin", 0.2 * r_min, greater_than(0.0));
  neighbour.finish();

  config.release_time = release_time(d.structure);
  MapReader analysis = top.map("analysis", false);
  config.component = analysis.choice("component", "ux", {"ux", "uy", "uz"});
  config.analysis_from = analysis.number("from", config.release_time, at_least(0.0));
  if (config.analysis_from >= d.duration)
    analysis.fail("from", fmt::format("{} s, must be before the end of the run ({} s)", config.analysis_from,
                                      d.duration));
  analysis.finish();

  MapReader output = top.map("output", false);
  d.series_interval = output.number("series_interval", std::max(d.dynamics.dt, d.duration / 1000.0), greater_than(0.0));
  d.snapshot_interval = output.number("snapshot_interval", d.duration / 20.0, at_least(0.0));
  if (output.has("measured")) {
    std::filesystem::path measured = output.text("measured");
    if (measured.is_relative()) measured = std::filesystem::path(base_dir) / measured;
    if (!std::filesystem::exists(measured))
      output.fail("measured", fmt::format("'{}': no such file", measured.string()));
    config.measured_file = measured.string();
  }
  output.finish();
  config.threads = static_cast<int>(top.integer("threads", 1, 1));
  top.finish();

  YAML::Node derived = config.resolved["derived"];
  derived["n_particles"] = d.particles.size();
  derived["n_nodes"] = d.mesh.n_nodes();
  derived["n_elements"] = d.mesh.n_elements();
  derived["normal_stiffness"] = d.powder.law.normal_stiffness;
  derived["tangential_stiffness"] = d.powder.law.tangential_stiffness;
  derived["damping_factor"] = d.powder.law.damping_factor;
  derived["r_min"] = r_min;
  derived["r_max"] = r_max;
  derived["release_time"] = config.release_time;
  derived["cavity_min"] = std::vector<double>{config.cavity_lo.x, config.cavity_lo.y, config.cavity_lo.z};
  derived["cavity_max"] = std::vector<double>{config.cavity_hi.x, config.cavity_hi.y, config.cavity_hi.z};
  double volume = 0.0;
  for (const auto& p : d.particles) volume += 4.0 / 3.0 * M_PI * p.radius * p.radius * p.radius;
  const Vec3 size = config.cavity_hi - config.cavity_lo;
  derived["phi_bounding_box"] = volume / (size.x * size.y * size.z);
  derived["n_steps"] = scenario::step_count(d.duration, d.dynamics.dt);
  return config;
}

}  // namespace pdamp::io
