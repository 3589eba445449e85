#include "io/structure_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fem/gmsh.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::io {
namespace {

std::string resolve_path(const std::string& base_dir, const std::string& file) {
  std::filesystem::path path(file);
  if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
  return path.string();
}

fem::TimeCurve read_curve(MapReader& load, const std::string& base_dir) {
  fem::TimeCurve curve;
  if (load.has("curve") && load.has("curve_file"))
    load.fail("curve", "give either curve or curve_file, not both");
  if (load.has("curve_file")) {
    curve.points = read_curve_csv(resolve_path(base_dir, load.text("curve_file")));
    load.allow("curve");
  } else if (load.has("curve")) {
    const YAML::Node node = load.node()["curve"];
    if (!node.IsSequence() || node.size() == 0) load.fail("curve", "expected a list of [t, factor] pairs");
    curve.points.clear();
    for (std::size_t k = 0; k < node.size(); ++k) {
      const YAML::Node item = node[k];
      if (!item.IsSequence() || item.size() != 2) {
        load.fail(fmt::format("curve[{}]", k), "expected [t, factor]");
      }
      try {
        curve.points.emplace_back(item[0].as<double>(), item[1].as<double>());
      } catch (const YAML::Exception&) {
        load.fail(fmt::format("curve[{}]", k), "expected two numbers [t, factor]");
      }
    }
    load.allow("curve");
    load.allow("curve_file");
  } else {
    curve = fem::TimeCurve::constant(1.0);
    load.allow("curve");
    load.allow("curve_file");
  }
  try {
    curve.validate(load.path_of("curve").c_str());
  } catch (const Error& e) {
    throw Error(e.what());
  }
  // The record holds the points themselves, also those of a curve_file.
  if (load.has("curve") || load.has("curve_file")) {
    YAML::Node points(YAML::NodeType::Sequence);
    for (const auto& [t, factor] : curve.points) {
      YAML::Node point(YAML::NodeType::Sequence);
      point.push_back(t);
      point.push_back(factor);
      point.SetStyle(YAML::EmitterStyle::Flow);
      points.push_back(point);
    }
    load.record("curve", points);
    load.forget("curve_file");
  }
  return curve;
}

}  // namespace

std::vector<std::pair<double, double>> read_curve_csv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot open load curve file", file));
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::pair<double, double>> points;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream row(line);
    double t = 0.0, f = 0.0;
    char comma = 0;
    if (!(row >> t >> comma >> f) || comma != ',') {
      throw Error(fmt::format("{}:{}: expected 't,factor', got '{}'", file, line_number, line));
    }
    points.emplace_back(t, f);
  }
  if (points.empty()) throw Error(fmt::format("{}: no data rows", file));
  return points;
}

void read_structure(MapReader& top, const std::string& base_dir, StructureCaseConfig& config,
                    bool memory_guard) {
  // Mesh.
  MapReader mesh = top.map("mesh");
  if (mesh.has("box") == mesh.has("gmsh"))
    mesh.fail("box", "give exactly one of box (generated) or gmsh (file)");
  if (mesh.has("box")) {
    MapReader box = mesh.map("box");
    fem::BoxMeshParams params;
    params.size = box.vec3("size");
    params.element_size = box.number("element_size", greater_than(0.0));
    params.cavities.clear();
    for (MapReader& cavity : box.map_list("cavities")) {
      fem::BoxCavity c;
      c.min_corner = cavity.vec3("min");
      c.size = cavity.vec3("size");
      cavity.finish();
      params.cavities.push_back(c);
    }
    box.finish();
    // Known before a node exists: a box beyond the machine's memory (docs/reliability.md, "Estimates").
    double nodes = 1.0;
    for (int c = 0; c < 3; ++c)
      nodes *= std::max(0.0, std::round(params.size[c] / params.element_size)) + 1.0;
    scenario::refuse_beyond_memory(scenario::estimate_run(0.0, 0.0, 3.0 * nodes, 1), memory_guard,
                                   box.path_of("element_size"));
    try {
      config.mesh = fem::make_box_mesh(params);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", box.path(), e.what()));
    }
    mesh.allow("gmsh");
  } else {
    const std::string file = std::filesystem::absolute(resolve_path(base_dir, mesh.text("gmsh"))).string();
    mesh.record("gmsh", YAML::Node(file));
    config.mesh = fem::read_gmsh_file(file);
    mesh.allow("box");
  }
  mesh.finish();

  // User sets: parts of face sets inside a box, e.g. a vice's grip or a hammer's patch.
  for (MapReader& set : top.map_list("sets")) {
    const std::string name = set.text("name");
    std::vector<std::string> from;
    const YAML::Node node = set.node()["from"];
    if (!node || !node.IsSequence() || node.size() == 0)
      set.fail("from", "expected a list of face set names");
    for (const YAML::Node& item : node) {
      if (!item.IsScalar())
        set.fail("from", "expected a list of face set names, found a list or mapping in it");
      const std::string source = item.Scalar();
      if (!config.mesh.face_sets.count(source)) {
        std::vector<std::string> names;
        for (const auto& [n, faces] : config.mesh.face_sets) names.push_back(n);
        set.fail("from", fmt::format("'{}' is not a face set of the mesh; available: {}", source,
                                     fmt::join(names, ", ")));
      }
      from.push_back(source);
    }
    set.allow("from");
    MapReader region = set.map("region");
    const Vec3 lo = region.vec3("min"), hi = region.vec3("max");
    region.finish();
    set.finish();
    if (config.mesh.face_sets.count(name) || config.mesh.node_sets.count(name))
      set.fail("name", fmt::format("'{}' is a set of the mesh already", name));
    const std::size_t n = fem::add_region_set(config.mesh, name, from, lo, hi);
    if (n == 0) set.fail("region", fmt::format("holds no face of {}", fmt::join(from, ", ")));
  }

  // Material.
  MapReader material = top.map("material", false);
  config.structure.material.density = material.number("density", 8000.0, greater_than(0.0));
  config.structure.material.youngs_modulus = material.number("youngs_modulus", 175.0e9, greater_than(0.0));
  config.structure.material.poisson_ratio = material.number("poisson", 0.27, in_range(0.0, 0.4999));
  material.finish();

  auto check_node_set = [&](MapReader& r, const std::string& key, const std::string& name) {
    if (!config.mesh.node_sets.count(name)) {
      std::vector<std::string> names;
      for (const auto& [n, nodes] : config.mesh.node_sets) names.push_back(n);
      r.fail(key,
             fmt::format("'{}' is not a node set of the mesh; available: {}", name, fmt::join(names, ", ")));
    }
  };

  // Clamp (Dirichlet conditions).
  config.structure.dirichlet.clear();
  std::vector<MapReader> clamps = top.map_list("clamp");
  if (clamps.empty() && !top.has("clamp")) {
    config.structure.dirichlet.push_back(fem::DirichletCondition{});
    top.allow("clamp");
  }
  for (MapReader& clamp : clamps) {
    fem::DirichletCondition c;
    c.node_set = clamp.text("node_set", "clamp");
    check_node_set(clamp, "node_set", c.node_set);
    if (clamp.has("fixed")) {
      const YAML::Node fixed = clamp.node()["fixed"];
      if (!fixed.IsSequence() || fixed.size() != 3)
        clamp.fail("fixed", "expected [true|false, true|false, true|false]");
      for (int k = 0; k < 3; ++k) {
        try {
          c.fixed[k] = fixed[k].as<bool>();
        } catch (const YAML::Exception&) {
          clamp.fail(fmt::format("fixed[{}]", k),
                     fmt::format("{}, expected true or false",
                                 fixed[k].IsScalar() ? fixed[k].Scalar() : "a list or mapping"));
        }
      }
    }
    clamp.allow("fixed");
    clamp.finish();
    config.structure.dirichlet.push_back(c);
  }

  // Loads.
  config.structure.surface_loads.clear();
  for (MapReader& load : top.map_list("loads")) {
    fem::SurfaceLoad s;
    s.face_set = load.text("face_set");
    if (!config.mesh.face_sets.count(s.face_set)) {
      std::vector<std::string> names;
      for (const auto& [n, faces] : config.mesh.face_sets) names.push_back(n);
      load.fail("face_set", fmt::format("'{}' is not a face set of the mesh; available: {}", s.face_set,
                                        fmt::join(names, ", ")));
    }
    s.pressure = load.number("pressure", 0.0);
    s.traction = load.vec3("traction", {});
    s.curve = read_curve(load, base_dir);
    load.finish();
    config.structure.surface_loads.push_back(s);
  }
  config.structure.gravity = top.vec3("gravity", {0.0, 0.0, 0.0});
  MapReader rayleigh = top.map("rayleigh", false);
  config.structure.rayleigh.mass = rayleigh.number("mass", 0.0, at_least(0.0));
  config.structure.rayleigh.stiffness = rayleigh.number("stiffness", 0.0, at_least(0.0));
  rayleigh.finish();
  config.monitor = top.text("monitor", "monitor");
  check_node_set(top, "monitor", config.monitor);
  if (config.mesh.node_sets.at(config.monitor).size() != 1) {
    top.fail("monitor", fmt::format("'{}' holds {} nodes, expected exactly one", config.monitor,
                                    config.mesh.node_sets.at(config.monitor).size()));
  }
}

double release_time(const fem::StructureParams& structure) {
  double release = 0.0;
  for (const fem::SurfaceLoad& load : structure.surface_loads) {
    const auto& points = load.curve.points;
    if (points.empty() || points.back().second != 0.0) continue;
    for (std::size_t k = points.size(); k-- > 0;) {  // the last non-zero point, and the drop after it
      if (points[k].second != 0.0) {
        release = std::max(release, k + 1 < points.size() ? points[k + 1].first : points[k].first);
        break;
      }
    }
  }
  return release;
}

void read_newton(MapReader& top, fem::NewtonParams& n) {
  MapReader newton = top.map("newton", false);
  n.residual_tolerance = newton.number("residual_tolerance", n.residual_tolerance, greater_than(0.0));
  n.increment_tolerance = newton.number("increment_tolerance", n.increment_tolerance, greater_than(0.0));
  n.max_iterations = static_cast<int>(newton.integer("max_iterations", n.max_iterations, 1));
  n.reuse_factor = newton.boolean("reuse_factor", n.reuse_factor);
  newton.finish();
}

StructureCaseConfig read_structure_case(const YAML::Node& root, const std::string& base_dir) {
  StructureCaseConfig config;
  config.resolved = YAML::Node(YAML::NodeType::Map);
  MapReader top(root, "", config.resolved);
  expect_kind(top, "structure", "a structure-only case");
  read_structure(top, base_dir, config, top.boolean("memory_guard", true));

  MapReader time = top.map("time");
  config.dynamics.dt = time.number("dt", greater_than(0.0));
  config.duration = time.number("duration", greater_than(0.0));
  config.dynamics.rho_inf = time.number("rho_inf", 0.8, in_range(0.0, 1.0));
  time.finish();

  read_newton(top, config.dynamics.newton);

  MapReader output = top.map("output", false);
  config.snapshot_interval = output.number("snapshot_interval", config.duration / 20.0, at_least(0.0));
  config.checkpoint_interval = output.number("checkpoint_interval", config.duration / 10.0, at_least(0.0));
  output.finish();
  config.threads = static_cast<int>(top.integer("threads", 1, 1));
  top.finish();

  YAML::Node derived = config.resolved["derived"];
  derived["n_nodes"] = config.mesh.n_nodes();
  derived["n_elements"] = config.mesh.n_elements();
  derived["n_steps"] = scenario::step_count(config.duration, config.dynamics.dt);
  derived["release_time"] = release_time(config.structure);
  return config;
}

}  // namespace pdamp::io
