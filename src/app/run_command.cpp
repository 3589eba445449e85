// `pdamp run CASE.yaml`, `pdamp check CASE.yaml` and `pdamp modes CASE.yaml`: the command lines; the life of
// a run is runs/run_life.hpp.
#include <fmt/format.h>
#include <omp.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "fem/modes.hpp"
#include "fem/structure.hpp"
#include "io/config_reader.hpp"
#include "io/damper_config.hpp"
#include "io/dem_config.hpp"
#include "io/packing_config.hpp"
#include "io/progress.hpp"
#include "io/structure_config.hpp"
#include "runs/packing_cache.hpp"
#include "runs/run_life.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::app {
namespace {

using runs::default_out_folder;
using runs::packing_cache;
using runs::read_or_name_file;
using runs::RunOptions;

/// `check`'s estimate, with the memory the machine has free now.
void print_estimate(const scenario::Estimate& estimate, int threads) {
  const double available = scenario::available_memory_bytes();
  fmt::print("  estimate: {}; {:.3g} GB free now\n", scenario::describe(estimate, threads), available / 1e9);
}

/// A large generated set that check counted without making it (io::kCheckGenerates).
void print_not_generated() {
  fmt::print(
      "  particles: counted, not generated (more than {}); the radius bounds for the time-step check are the "
      "distribution's cut-offs, and a random placement that cannot hold the count fails when the run "
      "starts\n",
      io::kCheckGenerates);
}

/// The structural time step against the structure's lowest mode, as `pdamp run` checks it at its set-up: the
/// steps per period, and run's warning on stderr when they are too few.
void print_time_step_check(const fem::Mesh& mesh, const fem::StructureParams& structure, double dt) {
  const fem::StructuralModel model(mesh, structure);
  const double first_mode_hz = fem::first_natural_frequency(model);
  if (std::isfinite(first_mode_hz))
    fmt::print("  time step: {:.4g} s, {:.3g} steps per period of the structure's lowest mode ({:.5g} Hz)\n",
               dt, 1.0 / (first_mode_hz * dt), first_mode_hz);
  const std::string warning = runs::first_mode_warning(first_mode_hz, dt);
  if (!warning.empty()) fmt::print(stderr, "pdamp check: warning: {}\n", warning);
}

int check_case(const std::string& file) {
  const YAML::Node root = io::load_yaml_file(file);
  const std::string kind = io::case_kind(root, file);
  if (kind == "dem") {
    const io::DemCaseConfig config = read_or_name_file(file, [&] {
      return io::read_dem_case(root, std::filesystem::path(file).parent_path().string(), true);
    });
    const double particles = config.resolved["derived"]["n_particles"].as<double>();
    fmt::print("{}: valid powder case, {:.0f} particles, {} walls, {} steps\n", file, particles,
               config.dem_case.walls.size(), config.resolved["derived"]["n_steps"].as<std::int64_t>());
    if (config.dem_case.particles.empty()) print_not_generated();
    print_estimate(scenario::estimate_run(particles, config.resolved["derived"]["n_steps"].as<double>(), 0.0,
                                          config.threads),
                   config.threads);
    return 0;
  }
  if (kind == "structure") {
    const io::StructureCaseConfig config = read_or_name_file(file, [&] {
      return io::read_structure_case(root, std::filesystem::path(file).parent_path().string());
    });
    fmt::print("{}: valid structure case, {} nodes, {} elements, {} steps\n", file, config.mesh.n_nodes(),
               config.mesh.n_elements(), config.resolved["derived"]["n_steps"].as<std::int64_t>());
    print_time_step_check(config.mesh, config.structure, config.dynamics.dt);
    print_estimate(scenario::estimate_run(0.0, config.resolved["derived"]["n_steps"].as<double>(),
                                          3.0 * config.mesh.n_nodes(), config.threads),
                   config.threads);
    return 0;
  }
  if (kind == "packing") {
    const io::PackingConfig config = read_or_name_file(file, [&] { return io::read_packing_case(root); });
    fmt::print("{}: valid packing case, packing density {} in a {} x {} x {} m box (pdamp prepare)\n", file,
               config.params.packing_density, config.params.cavity_size.x, config.params.cavity_size.y,
               config.params.cavity_size.z);
    print_estimate(scenario::estimate_run(config.resolved["derived"]["n_particles"].as<double>(), 0.0, 0.0,
                                          config.threads),
                   config.threads);
    return 0;
  }
  if (kind == "study")
    throw Error(fmt::format("{}: a study; check it with pdamp study {} --dry-run", file, file));
  if (kind == "damper") {
    const io::DamperCaseConfig config = read_or_name_file(file, [&] {
      return io::read_damper_case(root, std::filesystem::path(file).parent_path().string(), true);
    });
    const YAML::Node derived = config.resolved["derived"];
    if (config.prepare) {
      const std::filesystem::path cached = packing_cache() / io::packing_cache_name(config);
      fmt::print(
          "{}: valid damper case, packing prepared at run time (phi {:.4f}), {} elements, {} steps; its "
          "packing "
          "{} {} ({})\n",
          file, config.packing_density, config.damper.mesh.n_elements(),
          derived["n_steps"].as<std::int64_t>(), cached.filename().string(),
          std::filesystem::exists(cached) ? "is in the packing cache"
                                          : "is not in the packing cache yet: the run prepares it first",
          cached.parent_path().string());
    } else {
      fmt::print(
          "{}: valid damper case, {:.0f} particles (phi {:.4f} of the cavity's bounding box), {} elements, "
          "{} "
          "steps\n",
          file, derived["n_particles"].as<double>(), config.packing_density, config.damper.mesh.n_elements(),
          derived["n_steps"].as<std::int64_t>());
      if (config.damper.particles.empty()) print_not_generated();
    }
    print_time_step_check(config.damper.mesh, config.damper.structure, config.damper.dynamics.dt);
    const double particles = config.prepare ? config.packing_resolved["derived"]["n_particles"].as<double>()
                                            : derived["n_particles"].as<double>();
    print_estimate(
        scenario::estimate_run(particles, derived["n_steps"].as<double>() * config.damper.coupling.substeps,
                               3.0 * config.damper.mesh.n_nodes(), config.threads),
        config.threads);
    return 0;
  }
  throw Error(fmt::format("{}: kind: '{}' cases are not available in this version", file, kind));
}

/// The powder as a rigid mass carried by the cavity walls (docs/fem.md, "Modes"): each particle's mass on the
/// nearest node of the interface faces, in all three directions (its DOFs if free). Per full DOF [kg].
std::vector<double> powder_added_mass(const fem::StructuralModel& model, const io::DamperCaseConfig& config,
                                      double* total) {
  const fem::Mesh& mesh = model.mesh();
  std::vector<std::int32_t> nodes;
  for (const fem::Quad4Face& face : mesh.face_set(config.damper.interface_set))
    nodes.insert(nodes.end(), face.nodes.begin(), face.nodes.end());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  std::vector<double> added(model.n_full_dofs(), 0.0);
  *total = 0.0;
  for (const dem::ParticleInit& p : config.damper.particles) {
    std::int32_t nearest = nodes.front();
    double best = std::numeric_limits<double>::infinity();
    for (const std::int32_t n : nodes) {
      const double d = norm2(mesh.nodes[n] - p.position);
      if (d < best) best = d, nearest = n;
    }
    const double m =
        4.0 / 3.0 * std::numbers::pi * config.damper.powder.density * p.radius * p.radius * p.radius;
    for (int c = 0; c < 3; ++c) added[3 * nearest + c] += m;
    *total += m;
  }
  return added;
}

int modes(const std::string& file, int count, int threads, bool with_powder_mass) {
  const YAML::Node root = io::load_yaml_file(file);
  const std::string kind = io::case_kind(root, file);
  const std::string dir = std::filesystem::path(file).parent_path().string();
  omp_set_num_threads(threads);
  fem::ModesParams params;
  params.n_modes = count;
  std::string what;
  std::optional<fem::StructuralModel> model;
  if (kind == "structure") {
    if (with_powder_mass)
      throw Error(fmt::format("{}: --with-powder-mass: a structure case has no powder", file));
    io::StructureCaseConfig config =
        read_or_name_file(file, [&] { return io::read_structure_case(root, dir); });
    model.emplace(std::move(config.mesh), config.structure);
    what = "the undeformed structure";
  } else if (kind == "damper") {
    io::DamperCaseConfig config = read_or_name_file(file, [&] { return io::read_damper_case(root, dir); });
    if (with_powder_mass && config.prepare) {
      // The packing as a run into the default folder would find it (prepared there now if it is not).
      io::ProgressLine preparing("pdamp modes: packing", false);
      io::ensure_packing(config, packing_cache().string(), threads, &preparing);
      preparing.finish();
    }
    model.emplace(std::move(config.damper.mesh), config.damper.structure);
    what = "the empty structure (no powder)";
    if (with_powder_mass) {
      double total = 0.0;
      params.added_mass = powder_added_mass(*model, config, &total);
      what = fmt::format(
          "the structure with its powder ({} particles, {:.6g} kg; the structure {:.6g} kg) carried as a "
          "rigid "
          "mass on the nearest cavity-wall nodes",
          config.damper.particles.size(), total, model->total_mass());
    }
  } else {
    throw Error(
        fmt::format("{}: kind: '{}', modes needs a case with a structure (structure or damper)", file, kind));
  }
  const fem::ModesResult result = fem::natural_frequencies(*model, params);
  fmt::print("# {}: {} lowest natural frequencies of {} ({} free DOFs)\n", file, count, what,
             model->n_free_dofs());
  fmt::print("mode,frequency_hz\n");
  for (std::size_t k = 0; k < result.frequencies_hz.size(); ++k) {
    fmt::print("{},{:.6f}\n", k + 1, result.frequencies_hz[k]);
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, Action& action, const Communicator& world) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* run =
      app.add_subcommand("run",
                         "Run a case: powder only (kind: dem), structure only (kind: structure) or "
                         "the coupled damper (kind: damper)");
  run->add_option("case", options->case_file, "Case file (YAML); not with --resume")
      ->check(CLI::ExistingFile);
  run->add_option("--out", options->out_dir, "Output folder (default: results/<case name>)");
  run->add_option("--threads", options->threads, "OpenMP threads (default: the case's threads, else 1)")
      ->check(CLI::Range(1, 1024));
  run->add_flag("--quiet", options->quiet, "No progress line or closing message");
  run->add_flag("!--no-plot", options->plot, "Do not render PNG plots");
  run->add_flag("--force", options->force,
                "Replace an earlier run in the output folder (removes its files, keeps any others)");
  run->add_option("--resume", options->resume_dir,
                  "Go on with the interrupted run in this folder from its checkpoint.bin (the case is the "
                  "checkpoint's)");
  run->add_option("--stop-after-step", options->stop_after_step,
                  "Fault injection (tests): stop after this step as on SIGINT, with a checkpoint")
      ->check(CLI::Range(std::int64_t{1}, std::numeric_limits<std::int64_t>::max()));
  run->callback(
      [options, world, &action] { action = [options, world] { return runs::run_case(*options, world); }; });
}

void add_modes_command(CLI::App& app, Action& action) {
  auto file = std::make_shared<std::string>();
  auto count = std::make_shared<int>(6);
  auto threads = std::make_shared<int>(1);
  auto with_powder = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "modes",
      "Lowest natural frequencies of a case's undeformed structure (Hz): a structure or damper case");
  cmd->add_option("case", *file, "Case file (YAML) with a structure")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--with-powder-mass", *with_powder,
                "A damper case: the powder as rigid mass on the cavity walls (default: the empty structure)");
  cmd->add_option("--count", *count, "Number of modes")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", *threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  cmd->callback([=, &action] { action = [=] { return modes(*file, *count, *threads, *with_powder); }; });
}

void add_check_command(CLI::App& app, Action& action) {
  auto file = std::make_shared<std::string>();
  CLI::App* check = app.add_subcommand("check", "Validate a case file without running it");
  check->add_option("case", *file, "Case file (YAML)")->required()->check(CLI::ExistingFile);
  check->callback([file, &action] { action = [file] { return check_case(*file); }; });
}

}  // namespace pdamp::app
