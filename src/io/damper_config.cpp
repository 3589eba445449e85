#include "io/damper_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "core/hash.hpp"
#include "core/run_control.hpp"
#include "core/stop_signals.hpp"
#include "io/dem_config.hpp"
#include "io/packing_config.hpp"
#include "io/packing_files.hpp"
#include "io/structure_config.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::io {

/// Powder steps per structural step when the case does not say (docs/coupling.md, "Multi-rate stepping").
constexpr std::int64_t kDefaultSubsteps = 1;

Vec3 orientation_gravity(const std::string& orientation, double g) {
  if (orientation == "upright") return {0.0, 0.0, -g};
  if (orientation == "upside_down") return {0.0, 0.0, g};
  if (orientation == "horizontal") return {0.0, -g, 0.0};
  fail("unknown orientation '{}'", orientation);
}

void place_in_cavity(std::vector<dem::ParticleInit>& particles, const Vec3& shift,
                     const DamperCaseConfig& config, const std::string& key) {
  for (dem::ParticleInit& p : particles) {
    p.position += shift;
    for (int c = 0; c < 3; ++c) {
      const double below = config.cavity_lo[c] - (p.position[c] - p.radius);
      const double above = (p.position[c] + p.radius) - config.cavity_hi[c];
      if (std::max(below, above) > config.wall_overlap_limit * p.radius) {
        fail(
            "{}: particle {} at ({:.6g}, {:.6g}, {:.6g}) m, radius {:.6g} m, reaches {:.3g} m beyond the "
            "cavity "
            "[{:.6g}, {:.6g}] along {} (limit packing.max_wall_overlap {} of its radius)",
            key, p.id, p.position.x, p.position.y, p.position.z, p.radius, std::max(below, above),
            config.cavity_lo[c], config.cavity_hi[c], "xyz"[c], config.wall_overlap_limit);
      }
    }
  }
}

namespace {

/// FNV-1a over the text of the packing's resolved keys, without those that do not change the packing.
std::string packing_key(const YAML::Node& resolved) {
  YAML::Node key = YAML::Clone(resolved);
  key.remove("threads");
  key.remove("derived");
  YAML::Emitter out;
  out << key;
  return fmt::format("{:016x}", Fnv1a().add(out.c_str()).value());
}

class PackingProgress : public scenario::PackingObserver {
 public:
  explicit PackingProgress(ProgressLine* line) : line_(line) {}
  void on_progress(const scenario::Progress& progress) override {
    if (line_) line_->update(progress);
    // A stop signal ends the preparation (no checkpoint; the same case prepares again, from its cached bed if
    // any).
    if (const int signal = StopSignals::requested(); signal != 0)
      throw Interrupted(signal, progress.step, progress.time, false, "the packing preparation");
  }

 private:
  ProgressLine* line_;
};

}  // namespace

std::string packing_cache_name(const DamperCaseConfig& config) {
  return "packing_" + packing_key(config.packing_resolved) + ".csv";
}

void ensure_packing(DamperCaseConfig& config, const std::string& cache_dir, int threads,
                    ProgressLine* progress) {
  if (!config.prepare) return;
  const std::filesystem::path file = std::filesystem::path(cache_dir) / packing_cache_name(config);
  scenario::PreparedPacking packing;
  if (std::filesystem::exists(file)) {
    packing = read_packing_file(file.string());
  } else {
    scenario::PackingParams params = config.packing_params;
    params.params.n_threads = threads;
    params.bed_cache_dir = cache_dir;  // a deposition at its own stiffness is saved and shared there
    PackingProgress observer(progress);
    packing = scenario::prepare_packing(params, observer);
    if (progress) progress->finish();
    std::filesystem::create_directories(file.parent_path());
    // Written under a temporary name and renamed: a study's parallel variants never read half a file.
    const std::filesystem::path partial = file.string() + fmt::format(".{}.part", ::getpid());
    write_packing_file(partial.string(), packing);
    std::filesystem::rename(partial, file);
  }
  config.damper.particles = packing.particles;
  packing.particles.clear();
  config.packing_meta = packing;
  place_in_cavity(config.damper.particles, config.cavity_lo, config, "packing.prepare");
  config.packing_density = packing.packing_density;
  config.packing_max_overlap = packing.max_overlap;
  config.packing_source = file.string();
  config.resolved["derived"]["n_particles"] = config.damper.particles.size();
  config.resolved["derived"]["packing_density"] = packing.packing_density;
  config.resolved["derived"]["packing_file"] = file.string();
}

DamperCaseConfig read_damper_case(const YAML::Node& root, const std::string& base_dir, bool check_only) {
  DamperCaseConfig config;
  config.resolved = YAML::Node(YAML::NodeType::Map);
  MapReader top(root, "", config.resolved);
  expect_kind(top, "damper", "a damper case");
  scenario::DamperCase& d = config.damper;

  // The structure.
  if (top.has("orientation") && top.has("gravity"))
    top.fail("gravity", "give either orientation or gravity, not both");
  const bool gravity_given = top.has("gravity");
  const bool memory_guard = top.boolean("memory_guard", true);
  StructureCaseConfig structure;
  read_structure(top, base_dir, structure, memory_guard);
  d.mesh = std::move(structure.mesh);
  d.structure = structure.structure;
  d.monitor = structure.monitor;
  if (gravity_given) {
    config.orientation = "custom";
    top.allow("orientation");
  } else {
    config.orientation = top.choice("orientation", "upright", {"upright", "upside_down", "horizontal"});
    d.structure.gravity = orientation_gravity(config.orientation);
    // The record keeps the orientation; the gravity it stands for is derived (a case gives one of the two).
    top.forget("gravity");
    config.resolved["derived"]["gravity"] =
        std::vector<double>{d.structure.gravity.x, d.structure.gravity.y, d.structure.gravity.z};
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
  config.wall_overlap_limit = packing.number("max_wall_overlap", 0.1, at_least(0.0));
  double r_min = 0.0, r_max = 0.0;
  if (packing.has("prepare")) {
    // A `kind: packing` case inline; its powder is the damper's unless it sets keys of its own.
    if (packing.has("file") || packing.has("list") || packing.has("generate"))
      packing.fail("prepare", "give either prepare or one of file, list, generate");
    const YAML::Node given = packing.node()["prepare"];
    if (!given.IsMap()) packing.fail("prepare", "expected a map of packing keys (docs/prepare.md)");
    YAML::Node spec = YAML::Clone(given);
    spec["kind"] = "packing";
    YAML::Node merged = root["powder"] ? YAML::Clone(root["powder"]) : YAML::Node(YAML::NodeType::Map);
    if (merged.IsMap()) merged.remove("wall_friction");
    if (spec["powder"] && spec["powder"].IsMap()) {
      for (const auto& item : spec["powder"]) {
        if (!item.first.IsScalar()) packing.fail("prepare.powder", "a key that is not a word");
        merged[item.first.Scalar()] = item.second;
      }
    }
    spec["powder"] = merged;
    spec["memory_guard"] = false;  // the damper's own guard below counts the structure too
    PackingConfig packing_config;
    try {
      packing_config = read_packing_case(spec);
    } catch (const Error& e) {
      throw Error(fmt::format("packing.prepare: {}", e.what()));
    }
    config.prepare = true;
    config.packing_params = packing_config.params;
    config.packing_resolved = packing_config.resolved;
    config.resolved["packing"]["prepare"] = packing_config.resolved;
    packing.allow("prepare");
    packing.allow("file");
    packing.allow("list");
    packing.allow("generate");
    packing.allow("place");
    packing.allow("max_initial_overlap");
    const dem::SizeDistribution& dist = config.packing_params.distribution;
    r_min = dist.smallest_radius();
    r_max = dist.largest_radius();
    config.packing_density = config.packing_params.packing_density;
    config.packing_source = "prepare";
    scenario::refuse_beyond_memory(
        scenario::estimate_run(packing_config.resolved["derived"]["n_particles"].as<double>(), 0.0,
                               3.0 * d.mesh.n_nodes(), 1),
        memory_guard, packing.path_of("prepare"));
    const Vec3 size = config.cavity_hi - config.cavity_lo;
    const Vec3& box = config.packing_params.cavity_size;
    for (int c = 0; c < 3; ++c) {
      if (std::abs(box[c] - size[c]) > 1e-9 + 1e-6 * size[c])
        packing.fail("prepare",
                     fmt::format("prepares a {} x {} x {} m box, but the cavity ({}) is {} x {} x {} m; "
                                 "set prepare.cavity.size",
                                 box.x, box.y, box.z, d.interface_set, size.x, size.y, size.z));
    }
  } else {
    DeferredParticles deferred;
    d.particles = read_particle_source(packing, base_dir, {memory_guard, 3.0 * d.mesh.n_nodes()},
                                       check_only ? &deferred : nullptr);
    const bool from_file = packing.has("file");
    const std::string place =
        packing.choice("place", from_file ? "cavity" : "absolute", {"cavity", "absolute"});
    packing.allow("prepare");
    config.packing_source = from_file ? packing.text("file") : (packing.has("list") ? "list" : "generate");
    const Vec3 shift = place == "cavity" ? config.cavity_lo : Vec3{};
    const Vec3 size = config.cavity_hi - config.cavity_lo;
    if (deferred.deferred) {
      // Generated particles lie inside their region: one inside the cavity needs no particle to be made.
      bool inside = true;
      for (int c = 0; c < 3; ++c)
        inside = inside && deferred.generation.region_min[c] + shift[c] >= config.cavity_lo[c] &&
                 deferred.generation.region_max[c] + shift[c] <= config.cavity_hi[c];
      if (!inside) {
        d.particles = dem::generate_particles(deferred.generation);
        deferred.deferred = false;
      }
    }
    if (deferred.deferred) {
      r_min = deferred.r_min(), r_max = deferred.r_max();
      config.packing_density = static_cast<double>(deferred.count) *
                               scenario::mean_particle_volume(deferred.generation.distribution) /
                               (size.x * size.y * size.z);
      config.resolved["derived"]["n_particles"] = deferred.count;
    } else {
      place_in_cavity(d.particles, shift, config,
                      packing.path_of(from_file ? "file" : (packing.has("list") ? "list" : "generate")));
      r_min = d.particles.front().radius, r_max = r_min;
      for (const auto& p : d.particles) r_min = std::min(r_min, p.radius), r_max = std::max(r_max, p.radius);
      double volume = 0.0;
      for (const auto& p : d.particles) volume += 4.0 / 3.0 * M_PI * p.radius * p.radius * p.radius;
      config.packing_density = volume / (size.x * size.y * size.z);
    }
    if (from_file) {
      std::filesystem::path file = packing.text("file");
      if (file.is_relative()) file = std::filesystem::absolute(std::filesystem::path(base_dir) / file);
      packing.record("file", YAML::Node(file.string()));
      config.packing_meta = read_packing_header(file.string());
      // The file's own Phi counts the caps beyond the box's faces out (docs/prepare.md).
      if (config.packing_meta) config.packing_density = config.packing_meta->packing_density;
    }
  }
  packing.finish();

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
  cp.substeps = static_cast<int>(coupling.integer("substeps", kDefaultSubsteps, 1));
  if (cp.substeps > 1 && cp.full_reevaluation)
    coupling.fail("reevaluation", "full, only with substeps: 1 (multi-rate steps always replay the powder)");
  coupling.finish();
  d.dynamics.dt = cp.substeps * d.powder.dt;  // one structural step per `substeps` powder steps

  MapReader neighbour = top.map("neighbour", false);
  d.powder.skin = neighbour.number("skin", 0.2 * r_min, greater_than(0.0));
  neighbour.finish();

  config.release_time = release_time(d.structure);
  MapReader analysis = top.map("analysis", false);
  config.component = analysis.choice("component", "ux", {"ux", "uy", "uz"});
  config.component_axis = config.component == "ux" ? 0 : (config.component == "uy" ? 1 : 2);
  config.analysis_from = analysis.number("from", config.release_time, at_least(0.0));
  if (config.analysis_from >= d.duration)
    analysis.fail("from", fmt::format("{} s, must be before the end of the run ({} s)", config.analysis_from,
                                      d.duration));
  // Off by default: a case that asks for a duration runs for it (docs/analysis.md, "Ending a run once the
  // decay has died").
  d.stop.enabled = analysis.boolean("stop_when_decayed", false);
  d.stop.from = config.analysis_from;
  d.stop.component = config.component_axis;
  analysis.finish();

  MapReader output = top.map("output", false);
  d.series_interval =
      output.number("series_interval", std::max(d.dynamics.dt, d.duration / 1000.0), greater_than(0.0));
  d.snapshot_interval = output.number("snapshot_interval", d.duration / 20.0, at_least(0.0));
  config.checkpoint_interval = output.number("checkpoint_interval", d.duration / 10.0, at_least(0.0));
  if (output.has("measured")) {
    std::filesystem::path measured = output.text("measured");
    if (measured.is_relative()) measured = std::filesystem::path(base_dir) / measured;
    if (!std::filesystem::exists(measured))
      output.fail("measured", fmt::format("'{}': no such file", measured.string()));
    config.measured_file = std::filesystem::absolute(measured).string();
    output.record("measured", YAML::Node(config.measured_file));
  }
  output.finish();
  config.threads = static_cast<int>(top.integer("threads", 1, 1));
  top.finish();

  YAML::Node derived = config.resolved["derived"];
  if (!config.prepare && !derived["n_particles"]) derived["n_particles"] = d.particles.size();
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
  derived["packing_density"] = config.packing_density;
  derived["n_steps"] = scenario::step_count(d.duration, d.dynamics.dt);
  derived["structure_dt"] = d.dynamics.dt;
  derived["powder_steps"] = scenario::step_count(d.duration, d.dynamics.dt) * d.coupling.substeps;
  return config;
}

}  // namespace pdamp::io
