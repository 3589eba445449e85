// The life of a run (docs/workflow.md): claim the output folder, run the case, finish its record, resume it
// from a checkpoint, and the variants on several ranks.
#include "runs/run_life.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <regex>

#include "analysis/damping.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/memory.hpp"
#include "core/run_control.hpp"
#include "core/stop_signals.hpp"
#include "fem/modes.hpp"
#include "io/checkpoint_file.hpp"
#include "io/config_reader.hpp"
#include "io/damper_config.hpp"
#include "io/damper_output.hpp"
#include "io/damping_json.hpp"
#include "io/dem_config.hpp"
#include "io/dem_output.hpp"
#include "io/json.hpp"
#include "io/output_path.hpp"
#include "io/packing_config.hpp"
#include "io/plot.hpp"
#include "io/progress.hpp"
#include "io/record_path.hpp"
#include "io/structure_config.hpp"
#include "io/structure_output.hpp"
#include "runs/packing_cache.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::runs {
namespace {

/// The case a run reads: from its file, or from the checkpoint of a run that goes on.
struct CaseSource {
  YAML::Node root;
  std::string file;                        ///< as given, for messages
  std::string dir;                         ///< absolute folder that relative paths in the case are read from
  std::string text;                        ///< the file's text (kept in checkpoints)
  io::CheckpointReader* resume = nullptr;  ///< the checkpoint to go on from, or null
};

/// The checkpoints and the stop on signals of a run in `out_dir` (docs/reliability.md, "Restart and
/// interruption"): a checkpoint every `every` steps and on a stop, into out_dir/checkpoint.bin; going on from
/// `source.resume` when set, once its case hash matches `hash`.
/// What make_control and make_rank_control share: the header's case, the interval, and going on from
/// `source.resume` once its case hash matches `hash`.
RunControl control_of_case(io::CheckpointHeader& header, const CaseSource& source, std::uint64_t hash,
                           std::int64_t every) {
  header.case_hash = hash;
  header.case_file = source.file;
  header.case_dir = source.dir;
  header.case_text = source.text;
  RunControl control;
  control.checkpoint_every = every;
  if (source.resume) {
    source.resume->expect_case(hash);
    control.resume = &source.resume->archive();
    io::CheckpointReader* reader = source.resume;
    control.on_resumed = [reader] { reader->expect_end(); };
  }
  return control;
}

RunControl make_control(const std::filesystem::path& out_dir, io::CheckpointHeader& header,
                        const CaseSource& source, std::uint64_t hash, std::int64_t every,
                        const RunOptions& options) {
  RunControl control = control_of_case(header, source, hash, every);
  const std::string path = (out_dir / io::kCheckpointName).string();
  io::use_checkpoint_file(control, path, header, options.stop_after_step);
  if (source.resume) {
    const io::CheckpointReader* reader = source.resume;
    if (!options.quiet)
      fmt::print("pdamp run: going on from {} at step {} (t = {:.6g} s)\n", path, reader->header().step,
                 reader->header().time);
  }
  return control;
}

/// Rank r's checkpoint in a run folder of a run on several ranks (docs/scaling.md, "Checkpoints").
std::filesystem::path rank_checkpoint(const std::filesystem::path& dir, int rank) {
  return dir / fmt::format("checkpoint_r{}.bin", rank);
}

/// How many ranks' checkpoints (checkpoint_r0.bin, checkpoint_r1.bin, ...) the folder holds, counted from 0.
int count_rank_checkpoints(const std::filesystem::path& dir) {
  int n = 0;
  while (std::filesystem::exists(rank_checkpoint(dir, n))) ++n;
  return n;
}

/// make_control for one rank of a run on several: each rank writes its own checkpoint_rR.bin, first under a
/// new name, and renames it over the last once every rank's new file is whole; a stop request on any rank
/// stops every rank after the same step. A resume checks that the ranks' checkpoints are of one step.
RunControl make_rank_control(const std::filesystem::path& out_dir, io::CheckpointHeader& header,
                             const CaseSource& source, std::uint64_t hash, std::int64_t every,
                             const RunOptions& options, const Communicator& world) {
  RunControl control = control_of_case(header, source, hash, every);
  io::use_rank_checkpoint_file(control, rank_checkpoint(out_dir, world.rank()).string(), header,
                               options.stop_after_step, world);
  if (source.resume) {
    io::expect_one_step(*source.resume, world, out_dir.string());
    const io::CheckpointReader* reader = source.resume;
    if (!options.quiet && world.rank() == 0)
      fmt::print("pdamp run: going on on {} ranks from {} at step {} (t = {:.6g} s)\n", world.size(),
                 rank_checkpoint(out_dir, 0).string(), reader->header().step, reader->header().time);
  }
  return control;
}

/// A rank other than 0 of a run on several ranks: runs `body`; a stop request ends it quietly (rank 0 reports
/// it), a finished run removes this rank's checkpoint.
int run_as_other_rank(const std::filesystem::path& out_dir, const Communicator& world,
                      const std::function<void()>& body) {
  try {
    body();
  } catch (const Interrupted& e) {
    return 128 + e.signal();
  }
  std::filesystem::remove(rank_checkpoint(out_dir, world.rank()));
  return 0;
}

/// The time step against the structure's lowest mode (docs/fem.md, "Unresolved modes"): recorded in the
/// summary, and a warning on stderr and in `warnings` when a period has fewer than 20 steps.
void check_first_mode(double first_mode_hz, double dt, io::JsonObject& summary) {
  summary.set("first_mode_hz", first_mode_hz).set("steps_per_first_mode", 1.0 / (first_mode_hz * dt));
  std::vector<std::string> warnings;
  const std::string warning = first_mode_warning(first_mode_hz, dt);
  if (!warning.empty()) {
    warnings.push_back(warning);
    fmt::print(stderr, "pdamp run: warning: {}\n", warning);
  }
  summary.set("warnings", warnings);
}

std::int64_t steps_between(double interval, double dt) {
  return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0;
}

/// The numbers of the particles, for the case hash (field by field: structs have padding).
std::uint64_t particles_hash(const std::vector<dem::ParticleInit>& particles, Fnv1a hash = {}) {
  for (const dem::ParticleInit& p : particles) {
    const double v[] = {p.position.x,         p.position.y, p.position.z,         p.velocity.x,
                        p.velocity.y,         p.velocity.z, p.angular_velocity.x, p.angular_velocity.y,
                        p.angular_velocity.z, p.radius};
    hash.add(&p.id, sizeof p.id).add(v, sizeof v).add(&p.kinematic, sizeof p.kinematic);
  }
  return hash.value();
}

std::uint64_t mesh_hash(const fem::Mesh& mesh, Fnv1a hash = {}) {
  return hash.add(mesh.nodes).add(mesh.hexes).value();
}

io::JsonObject ledger_json(const dem::EnergyLedger& e) {
  io::JsonObject j;
  const std::vector<double> row = io::energy_row(0.0, e);
  const auto& names = io::energy_columns();
  for (std::size_t k = 0; k < names.size(); ++k) j.set(names[k], row[k + 1]);
  j.set("initial_total", e.initial_total);
  j.set("dissipated_total", e.dissipated_total());
  return j;
}

/// Creates the output folder with config.resolved.yaml, runs `body` (which fills the summary), then writes
/// summary.json. A failure inside `body` leaves summary.json with status "failed" and the reason, and exit
/// code 1; a stale summary.json of an earlier run is removed first, so no file ever claims a success that did
/// not happen.
int run_in_folder(const std::filesystem::path& out_dir, const YAML::Node& resolved, io::JsonObject summary,
                  const std::function<void(io::JsonObject&)>& body, int n_ranks = 1) {
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path summary_path = out_dir / "summary.json";
  std::filesystem::remove(summary_path);
  io::write_yaml_file((out_dir / "config.resolved.yaml").string(), resolved);
  try {
    body(summary);
    io::write_text_file(summary_path.string(), summary.dump());
    // A finished run needs no checkpoint (docs/reliability.md): it cannot go on.
    std::filesystem::remove(out_dir / io::kCheckpointName);
    std::filesystem::remove(rank_checkpoint(out_dir, 0));
    return 0;
  } catch (const Interrupted& e) {
    const std::string launch = n_ranks > 1 ? fmt::format("mpirun -np {} ", n_ranks) : "";
    const std::string how = e.checkpointed()
                                ? fmt::format("{}pdamp run --resume {}", launch, out_dir.string())
                                : "the same command again (nothing was checkpointed before the first step)";
    const std::filesystem::path checkpoint =
        n_ranks > 1 ? out_dir / "checkpoint_r*.bin" : out_dir / io::kCheckpointName;
    summary.set("status", "interrupted")
        .set("reason", fmt::format("{}; go on with: {}", e.what(), how))
        .set("checkpoint", e.checkpointed() ? checkpoint.string() : "")
        .set("checkpoint_step", e.step());
    io::write_text_file(summary_path.string(), summary.dump());
    fmt::print(stderr, "\npdamp run: interrupted: {}\npdamp run: go on with: {}\n", e.what(), how);
    return 128 + e.signal();
  } catch (const std::exception& e) {
    summary.set("status", "failed").set("reason", e.what());
    io::write_text_file(summary_path.string(), summary.dump());
    fmt::print(stderr, "pdamp run: failed: {}\n", e.what());
    return kExitRunFailed;
  }
}

/// The summary of a finished powder run and its closing message (run_dem and run_dem_on_ranks).
void finish_dem_run(const io::DemCaseConfig& config, const RunOptions& options,
                    const std::filesystem::path& out_dir, const scenario::DemRunResult& result,
                    io::JsonObject& summary) {
  const double steps_per_second = result.n_steps / std::max(result.wall_seconds, 1e-9);
  summary.set("status", "ok")
      .set("reason", "")
      .set("n_particles", result.n_particles)
      .set("n_walls", config.dem_case.walls.size())
      .set("n_steps", result.n_steps)
      .set("resumed_from_step", result.resumed_from_step)
      .set("dt_s", config.dem_case.params.dt)
      .set("simulated_time_s", result.n_steps * config.dem_case.params.dt)
      .set("wall_s", result.wall_seconds)
      .set("steps_per_second", steps_per_second)
      .set("particle_steps_per_second", steps_per_second * static_cast<double>(result.n_particles))
      .set("n_list_builds", result.n_list_builds)
      .set("peak_rss_mb", peak_rss_mb())
      .set("n_contacts", result.n_contacts)
      .set("max_overlap_m", result.max_overlap_run)
      .set("max_overlap_end_m", result.max_overlap)
      .set("energy", ledger_json(result.final_energy))
      .set("closure_relative_to_dissipated",
           result.final_energy.dissipated_total() > 0.0
               ? std::abs(result.final_energy.closure()) / result.final_energy.dissipated_total()
               : 0.0);
  const std::filesystem::path plot = out_dir / "energy.png";
  const bool plotted =
      options.plot &&
      io::run_plot_script(io::scripts_directory(PDAMP_SOURCE_DIR) + "/plot_energy.py",
                          fmt::format("'{}' '{}'", (out_dir / "energy.csv").string(), plot.string()));
  if (!options.quiet) {
    if (plotted) fmt::print("pdamp run: energy plot {}\n", plot.string());
    fmt::print("pdamp run: {} particles, {} steps in {:.1f} s ({:.3g} particle-steps/s)\n",
               result.n_particles, result.n_steps, result.wall_seconds,
               steps_per_second * static_cast<double>(result.n_particles));
    fmt::print("pdamp run: results in {}\n", out_dir.string());
  }
}

/// Validates, then creates the output folder, runs, and writes summary.json. A failure after the folder
/// exists leaves summary.json with status "failed" and the reason.
int run_dem(const CaseSource& source, const RunOptions& options, const std::filesystem::path& out_dir) {
  io::DemCaseConfig config =
      read_or_name_file(source.file, [&] { return io::read_dem_case(source.root, source.dir); });
  const int threads = options.threads > 0 ? options.threads : config.threads;
  config.dem_case.params.n_threads = threads;
  config.resolved["threads"] = threads;

  io::JsonObject summary;
  summary.set("kind", "dem").set("case", io::path_in_record(source.file, out_dir)).set("threads", threads);
  io::CheckpointHeader header;
  header.kind = "dem";
  const RunControl control = make_control(
      out_dir, header, source, io::case_hash(config.resolved, particles_hash(config.dem_case.particles)),
      steps_between(config.checkpoint_interval, config.dem_case.params.dt), options);
  return run_in_folder(out_dir, config.resolved, summary, [&](io::JsonObject& summary) {
    io::ProgressLine progress("pdamp run", options.quiet);
    io::DemOutput output(out_dir.string(), config.traced_ids, &progress);
    const scenario::DemRunResult result = scenario::run_dem_case(config.dem_case, output, control);
    progress.finish();
    finish_dem_run(config, options, out_dir, result, summary);
  });
}

/// run_dem on the ranks of `world` (docs/scaling.md): every rank writes its piece of each snapshot and its
/// checkpoint, rank 0 the rest of the folder from the powder's reduced figures.
int run_dem_on_ranks(const CaseSource& source, const RunOptions& options,
                     const std::filesystem::path& out_dir, const Communicator& world) {
  io::DemCaseConfig config =
      read_or_name_file(source.file, [&] { return io::read_dem_case(source.root, source.dir); });
  const int threads = options.threads > 0 ? options.threads : config.threads;
  config.dem_case.params.n_threads = threads;
  config.resolved["threads"] = threads;
  config.resolved["ranks"] = world.size();
  io::CheckpointHeader header;
  header.kind = "dem";
  const RunControl control = make_rank_control(
      out_dir, header, source, io::case_hash(config.resolved, particles_hash(config.dem_case.particles)),
      steps_between(config.checkpoint_interval, config.dem_case.params.dt), options, world);
  if (world.rank() != 0) {
    return run_as_other_rank(out_dir, world, [&] {
      io::DemOutput pieces(out_dir.string(), {}, nullptr, world.rank(), world.size());
      scenario::run_dem_case_on_ranks(world, config.dem_case, pieces, {}, control);
    });
  }
  io::JsonObject summary;
  summary.set("kind", "dem")
      .set("case", io::path_in_record(source.file, out_dir))
      .set("threads", threads)
      .set("ranks", world.size());
  return run_in_folder(
      out_dir, config.resolved, summary,
      [&](io::JsonObject& summary) {
        io::ProgressLine progress("pdamp run", options.quiet);
        io::DemOutput output(out_dir.string(), config.traced_ids, &progress, 0, world.size());
        const scenario::DemRunResult result =
            scenario::run_dem_case_on_ranks(world, config.dem_case, output, config.traced_ids, control);
        progress.finish();
        finish_dem_run(config, options, out_dir, result, summary);
      },
      world.size());
}

/// A structure-only case: the empty beam excited as in docs/model.md section 5, or any mesh and loads.
int run_structure(const CaseSource& source, const RunOptions& options, const std::filesystem::path& out_dir) {
  io::StructureCaseConfig config =
      read_or_name_file(source.file, [&] { return io::read_structure_case(source.root, source.dir); });
  const int threads = options.threads > 0 ? options.threads : config.threads;
  config.resolved["threads"] = threads;
  omp_set_num_threads(threads);  // the element loops use the OpenMP default team size

  io::JsonObject summary;
  summary.set("kind", "structure")
      .set("case", io::path_in_record(source.file, out_dir))
      .set("threads", threads);
  io::CheckpointHeader header;
  header.kind = "structure";
  const RunControl control =
      make_control(out_dir, header, source, io::case_hash(config.resolved, mesh_hash(config.mesh)),
                   steps_between(config.checkpoint_interval, config.dynamics.dt), options);
  return run_in_folder(out_dir, config.resolved, summary, [&](io::JsonObject& summary) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::int32_t monitor = config.mesh.single_node(config.monitor);
    const fem::StructuralModel model(std::move(config.mesh), config.structure);
    check_first_mode(fem::first_natural_frequency(model), config.dynamics.dt, summary);
    const std::int64_t n_steps = scenario::step_count(config.duration, config.dynamics.dt);
    const std::int64_t snapshot_every =
        config.snapshot_interval > 0.0
            ? std::max<std::int64_t>(1, std::llround(config.snapshot_interval / config.dynamics.dt))
            : n_steps;
    io::ProgressLine progress("pdamp run", options.quiet);
    io::StructureOutput output(out_dir.string(), monitor, snapshot_every, n_steps, &progress,
                               source.resume != nullptr);
    if (source.resume) output.set_steps_before(source.resume->header().step);
    const fem::OutputArchive archive{[&](ArchiveWriter& a) { output.save_output(a); },
                                     [&](ArchiveReader& a) { output.resume_output(a); }};
    const fem::RunSummary result =
        fem::run_structure(model, config.dynamics, n_steps, std::ref(output), control, archive);
    progress.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const fem::SolverStatistics& st = result.statistics;
    io::JsonObject solver;
    solver.set("newton_iterations", st.n_iterations)
        .set("factorizations", st.n_factorizations)
        .set("iterations_per_step", st.n_steps > 0 ? static_cast<double>(st.n_iterations) / st.n_steps : 0.0)
        .set("factor_nonzeros", result.factor_nonzeros)
        .set("internal_force_s", st.internal_force_seconds)
        .set("tangent_s", st.tangent_seconds)
        .set("factorize_s", st.factorize_seconds)
        .set("solve_s", st.solve_seconds)
        .set("ms_per_step", st.n_steps > 0 ? 1e3 * st.step_seconds / st.n_steps : 0.0);
    summary.set("status", "ok")
        .set("reason", "")
        .set("n_nodes", model.n_nodes())
        .set("n_elements", model.n_elements())
        .set("n_free_dofs", model.n_free_dofs())
        .set("mass_kg", model.total_mass())
        .set("n_steps", n_steps)
        .set("resumed_from_step", result.resumed_from_step)
        .set("dt_s", config.dynamics.dt)
        .set("simulated_time_s", n_steps * config.dynamics.dt)
        .set("wall_s", wall)
        .set("steps_per_second", n_steps / std::max(wall, 1e-9))
        .set("peak_rss_mb", peak_rss_mb())
        .set("solver", solver);
    if (!options.quiet) {
      fmt::print("pdamp run: {} elements, {} free DOFs, {} steps in {:.1f} s ({:.2f} ms/step)\n",
                 model.n_elements(), model.n_free_dofs(), n_steps, wall,
                 1e3 * wall / std::max<std::int64_t>(1, n_steps));
      fmt::print("pdamp run: results in {}\n", out_dir.string());
    }
  });
}

/// A particle damper: the structure with its powder, coupled (docs/model.md sections 4 and 5).
/// What the packing file says of the packing: its preparation and its state (docs/prepare.md), for the
/// study tables (packing_meta.top_pressure_pa, ...). Empty for packings from a list, a generator or a plain
/// CSV.
io::JsonObject packing_meta_json(const io::DamperCaseConfig& config) {
  io::JsonObject j;
  if (!config.packing_meta) return j;
  const scenario::PreparedPacking& m = *config.packing_meta;
  const scenario::PackingParams& p = m.params;
  const dem::ContactLaw compression = p.compression_law();
  j.set("target_packing_density", p.packing_density)
      .set("packing_density", m.packing_density)
      .set("top_pressure_pa", m.top_pressure)
      .set("bottom_pressure_pa", m.bottom_pressure)
      .set("mean_coordination", m.mean_coordination)
      .set("sliding_fraction", m.sliding_fraction)
      .set("max_overlap_m", m.max_overlap)
      .set("settled_packing_density", m.settled_packing_density)
      .set("method", p.method == scenario::PackingMethod::fill ? "fill" : "settle")
      .set("deposition", p.deposition == scenario::DepositionMethod::rain ? "rain" : "grid")
      .set("seed", static_cast<std::int64_t>(p.seed))
      .set("preparation_friction", p.params.law.friction)
      .set("preparation_surface_energy", p.params.law.surface_energy)
      .set("preparation_rolling_friction", p.params.law.rolling_friction)
      .set("compression_friction", compression.friction)
      .set("compression_surface_energy", compression.surface_energy)
      .set("compression_rolling_friction", compression.rolling_friction)
      .set("density_profile", m.density_profile);
  return j;
}

/// The summary of a finished damper run and its closing message (run_damper and run_damper_on_ranks).
void finish_damper_run(const io::DamperCaseConfig& config, const RunOptions& options,
                       const std::filesystem::path& out_dir, const scenario::DamperRunResult& result,
                       double packing_seconds, io::JsonObject& summary) {
  const int component = config.component_axis;
  // The tip displacement at release: the monitor sample nearest to the release time.
  double tip_release = 0.0;
  {
    const auto it = std::lower_bound(result.time.begin(), result.time.end(), config.release_time - 1e-12);
    const std::size_t k = std::min<std::size_t>(it - result.time.begin(), result.time.size() - 1);
    tip_release = result.monitor_displacement[k][component];
  }
  const coupling::CouplingStatistics& cs = result.coupling;
  const fem::SolverStatistics& st = result.structure;
  const dem::EnergyLedger& e = result.powder_energy;
  io::JsonObject coupling;
  coupling.set("iterations_mean", cs.mean_iterations())
      .set("iterations_max", cs.max_iterations)
      .set("steps_at_cap", cs.n_steps_at_cap)
      .set("iterations_total", cs.n_iterations)
      .set("newton_iterations", st.n_iterations)
      .set("factorizations", st.n_factorizations)
      .set("particle_s", cs.particle_seconds)
      .set("face_s", cs.face_seconds)
      .set("structure_s", cs.structure_seconds)
      .set("restore_s", cs.restore_seconds)
      .set("internal_force_s", st.internal_force_seconds)
      .set("solve_s", st.solve_seconds)
      .set("substeps", config.damper.coupling.substeps)
      .set("interface_dofs", result.n_interface_dofs)
      .set("interface_work_on_structure_j", result.interface_energy.work_on_structure)
      .set("interface_work_on_particles_j", result.interface_energy.work_on_particles);
  summary.set("status", "ok")
      .set("reason", "")
      .set("orientation", config.orientation)
      .set("n_particles", result.n_particles)
      .set("phi", config.packing_density)
      .set("packing", io::path_in_record(config.packing_source, out_dir))
      .set("packing_meta", packing_meta_json(config))
      .set("max_overlap_m", result.initial_max_overlap)
      .set("max_overlap_end_m", result.max_overlap)
      .set("n_free_dofs", result.n_free_dofs)
      .set("structure_mass_kg", result.structure_mass)
      .set("n_steps", result.n_steps)
      .set("resumed_from_step", result.resumed_from_step)
      .set("dt_s", config.damper.dynamics.dt)
      .set("powder_dt_s", config.damper.powder.dt)
      .set("substeps", config.damper.coupling.substeps)
      .set("simulated_time_s", result.n_steps * config.damper.dynamics.dt)
      .set("duration_s", config.damper.duration)
      .set("stopped_when_decayed", !result.stop_reason.empty())
      .set("stop_reason", result.stop_reason)
      .set("release_time_s", config.release_time)
      .set("monitor_component", config.component)
      .set("tip_release_m", tip_release)
      .set("coupling_iterations_mean", cs.mean_iterations())
      .set("coupling_iterations_max", cs.max_iterations)
      .set("coupling_steps_at_cap", cs.n_steps_at_cap)
      .set("coupling", coupling)
      .set("wall_s", result.wall_seconds)
      .set("setup_s", result.setup_seconds)
      .set("output_s", result.output_seconds)
      .set("packing_s", packing_seconds)
      .set("ms_per_step",
           1e3 * (result.wall_seconds - result.setup_seconds) / std::max<std::int64_t>(1, result.n_steps))
      .set("peak_rss_mb", peak_rss_mb())
      .set("energy", ledger_json(e))
      .set("closure_relative_to_dissipated",
           e.dissipated_total() > 0.0 ? std::abs(e.closure()) / e.dissipated_total() : 0.0);
  // The damping of the free decay after the release (docs/model.md section 6), as `pdamp analyze` reports
  // it.
  std::vector<double> x(result.monitor_displacement.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = result.monitor_displacement[k][component];
  io::JsonObject damping;
  double zeta_1 = NAN, zeta_2 = NAN, zeta_bar_5 = NAN, frequency = NAN;
  std::vector<std::string> notes;  // why a value is NaN, where the analysis stopped
  try {
    analysis::DecayOptions decay;
    decay.start_time = config.analysis_from;
    const analysis::DampingResult d = analysis::analyse_decay(result.time, x, decay);
    io::add_damping_json(damping, d);
    zeta_1 = d.zeta_1, zeta_2 = d.zeta_2, zeta_bar_5 = d.zeta_bar_5, frequency = d.frequency_hz;
    notes = d.notes;
  } catch (const Error& e) {
    notes = {fmt::format("no damping analysis: {}", e.what())};
    damping.set("notes", notes);
  }
  summary.set("zeta_1", zeta_1)
      .set("zeta_2", zeta_2)
      .set("zeta_bar_5", zeta_bar_5)
      .set("frequency_hz", frequency)
      .set("damping", damping);
  if (!options.quiet) {
    fmt::print("pdamp run: zeta_1 {:.4g}, zeta_2 {:.4g}, zeta_bar_5 {:.4g}, damped frequency {:.5g} Hz\n",
               zeta_1, zeta_2, zeta_bar_5, frequency);
    for (const std::string& note : notes) fmt::print("pdamp run: analysis note: {}\n", note);
    fmt::print(
        "pdamp run: {} particles, {} free DOFs, {} steps in {:.1f} s, {:.2f} coupling iterations/step\n",
        result.n_particles, result.n_free_dofs, result.n_steps, result.wall_seconds, cs.mean_iterations());
    fmt::print("pdamp run: tip displacement at release {:.4g} m\n", tip_release);
    if (!result.stop_reason.empty())
      fmt::print("pdamp run: ended at t = {:.6g} s of {:.6g} s: {}\n",
                 result.n_steps * config.damper.dynamics.dt, config.damper.duration, result.stop_reason);
  }
}

/// The decay plot, from the finished summary.json.
void plot_damper_run(const io::DamperCaseConfig& config, const RunOptions& options,
                     const std::filesystem::path& out_dir) {
  const std::filesystem::path plot = out_dir / "decay.png";
  std::string arguments = fmt::format("'{}' '{}' '{}'", (out_dir / "monitor.csv").string(),
                                      (out_dir / "summary.json").string(), plot.string());
  if (!config.measured_file.empty()) arguments += fmt::format(" '{}'", config.measured_file);
  const bool plotted =
      options.plot &&
      io::run_plot_script(io::scripts_directory(PDAMP_SOURCE_DIR) + "/plot_decay.py", arguments);
  if (!options.quiet) {
    if (plotted) fmt::print("pdamp run: decay plot {}\n", plot.string());
    fmt::print("pdamp run: results in {}\n", out_dir.string());
  }
}

/// A packing prepared at run time (packing.prepare), from the cache beside the folder or made there; the
/// seconds it took. Nothing for a case whose packing is given.
double prepare_packing_of_run(io::DamperCaseConfig& config, const RunOptions& options,
                              const std::filesystem::path& out_dir, int threads) {
  if (!config.prepare) return 0.0;
  io::ProgressLine preparing("pdamp run: packing", options.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  io::ensure_packing(config, packing_cache().string(), threads, &preparing);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_yaml_file((out_dir / "config.resolved.yaml").string(), config.resolved);
  if (!options.quiet)
    fmt::print("pdamp run: packing {} ({} particles, phi {:.4f})\n", config.packing_source,
               config.damper.particles.size(), config.packing_density);
  return seconds;
}

/// A damper's output that also checks dt against the structure's lowest mode at the set-up, before the first
/// step, into the summary.
struct DamperRunOutput : io::DamperOutput {
  DamperRunOutput(const std::string& dir, io::ProgressLine* line, bool resume, double dt,
                  io::JsonObject& summary, int rank = 0, int n_ranks = 1)
      : io::DamperOutput(dir, line, resume, rank, n_ranks), dt_(dt), summary_(summary) {}
  void on_first_mode(double first_mode_hz) override { check_first_mode(first_mode_hz, dt_, summary_); }
  double dt_;
  io::JsonObject& summary_;
};

int run_damper(const CaseSource& source, const RunOptions& options, const std::filesystem::path& out_dir) {
  io::DamperCaseConfig config =
      read_or_name_file(source.file, [&] { return io::read_damper_case(source.root, source.dir); });
  const int threads = options.threads > 0 ? options.threads : config.threads;
  config.damper.powder.n_threads = threads;
  config.resolved["threads"] = threads;
  omp_set_num_threads(threads);

  io::JsonObject summary;
  summary.set("kind", "damper").set("case", io::path_in_record(source.file, out_dir)).set("threads", threads);
  io::CheckpointHeader header;
  header.kind = "damper";
  const int code = run_in_folder(out_dir, config.resolved, summary, [&](io::JsonObject& summary) {
    const double packing_seconds = prepare_packing_of_run(config, options, out_dir, threads);
    // The case hash covers the packing, known only now when it is prepared at run time.
    const RunControl control =
        make_control(out_dir, header, source,
                     io::case_hash(config.resolved,
                                   particles_hash(config.damper.particles) ^ mesh_hash(config.damper.mesh)),
                     steps_between(config.checkpoint_interval, config.damper.dynamics.dt), options);
    io::ProgressLine progress("pdamp run", options.quiet);
    DamperRunOutput output(out_dir.string(), &progress, source.resume != nullptr, config.damper.dynamics.dt,
                           summary);
    const scenario::DamperRunResult result = scenario::run_damper_case(config.damper, output, control);
    progress.finish();
    finish_damper_run(config, options, out_dir, result, packing_seconds, summary);
  });
  if (code != 0) return code;
  plot_damper_run(config, options, out_dir);
  return 0;
}

/// run_damper on the ranks of `world` (docs/scaling.md): a packing prepared at run time is prepared by rank 0
/// (the others read it from the cache then); every rank writes its piece of each snapshot and its checkpoint,
/// rank 0 the rest of the folder.
int run_damper_on_ranks(const CaseSource& source, const RunOptions& options,
                        const std::filesystem::path& out_dir, const Communicator& world) {
  io::DamperCaseConfig config =
      read_or_name_file(source.file, [&] { return io::read_damper_case(source.root, source.dir); });
  const int threads = options.threads > 0 ? options.threads : config.threads;
  config.damper.powder.n_threads = threads;
  config.resolved["threads"] = threads;
  config.resolved["ranks"] = world.size();
  omp_set_num_threads(threads);
  const bool root = world.rank() == 0;
  io::CheckpointHeader header;
  header.kind = "damper";
  // The case hash covers the packing, known only once it is prepared.
  auto control_for = [&] {
    return make_rank_control(out_dir, header, source,
                             io::case_hash(config.resolved, particles_hash(config.damper.particles) ^
                                                                mesh_hash(config.damper.mesh)),
                             steps_between(config.checkpoint_interval, config.damper.dynamics.dt), options,
                             world);
  };
  if (!root) {
    world.barrier();  // rank 0 has the packing in the cache
    io::ensure_packing(config, packing_cache().string(), threads, nullptr);
    const RunControl control = control_for();
    return run_as_other_rank(out_dir, world, [&] {
      io::JsonObject unused;
      DamperRunOutput pieces(out_dir.string(), nullptr, source.resume != nullptr, config.damper.dynamics.dt,
                             unused, world.rank(), world.size());
      scenario::run_damper_case_on_ranks(world, config.damper, pieces, control);
    });
  }
  io::JsonObject summary;
  summary.set("kind", "damper")
      .set("case", io::path_in_record(source.file, out_dir))
      .set("threads", threads)
      .set("ranks", world.size());
  bool released = false;  // the other ranks wait for the packing until rank 0 releases them
  const int code = run_in_folder(
      out_dir, config.resolved, summary,
      [&](io::JsonObject& summary) {
        const double packing_seconds = prepare_packing_of_run(config, options, out_dir, threads);
        world.barrier();
        released = true;
        const RunControl control = control_for();
        io::ProgressLine progress("pdamp run", options.quiet);
        DamperRunOutput output(out_dir.string(), &progress, source.resume != nullptr,
                               config.damper.dynamics.dt, summary, 0, world.size());
        const scenario::DamperRunResult result =
            scenario::run_damper_case_on_ranks(world, config.damper, output, control);
        progress.finish();
        const coupling::InterfaceReductionStatistics& r = result.reduction;
        io::JsonObject reduction;
        reduction.set("reductions", r.n_reductions)
            .set("sparse_fraction",
                 r.n_reductions > 0 ? double(r.n_sparse) / double(r.n_reductions * world.size()) : 0.0)
            .set("bytes_sent", r.bytes_sent)
            .set("bytes_dense", r.bytes_dense)
            .set("nodes_loaded_mean",
                 r.n_reductions > 0 ? double(r.nodes_loaded) / double(r.n_reductions * world.size()) : 0.0)
            .set("interface_nodes", result.n_interface_dofs / 3);
        summary.set("interface_reduction", reduction);
        finish_damper_run(config, options, out_dir, result, packing_seconds, summary);
      },
      world.size());
  if (!released) world.abort(code != 0 ? code : kExitRunFailed);
  if (code != 0) return code;
  plot_damper_run(config, options, out_dir);
  return 0;
}

/// The folder of `pdamp run --resume DIR`, checked: it exists, and no case or --out was given beside it.
std::filesystem::path resume_folder(const RunOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir = options.resume_dir;
  if (!options.case_file.empty())
    throw Error(
        fmt::format("--resume {}: give the folder only; the case is the checkpoint's ({} was given too)",
                    dir.string(), options.case_file));
  if (!options.out_dir.empty())
    throw Error(fmt::format("--resume {}: the run goes on in its own folder; --out {} is not for a resume",
                            dir.string(), options.out_dir));
  if (!fs::is_directory(dir)) throw Error(fmt::format("--resume {}: no such folder", dir.string()));
  return dir;
}

/// The case of `pdamp run --resume DIR`: the checkpoint's, with its folder as the output.
int resume_case(const RunOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir = resume_folder(options);
  if (!fs::exists(dir / io::kCheckpointName)) {
    const bool finished =
        fs::exists(dir / "summary.json") &&
        io::read_text_file((dir / "summary.json").string()).find("\"status\": \"ok\"") != std::string::npos;
    throw Error(fmt::format("--resume {}: {}", dir.string(),
                            finished
                                ? "the run there finished; there is nothing to go on with"
                                : "no checkpoint.bin there (the run wrote none: output.checkpoint_interval "
                                  "0 and no stop signal, or it was not a pdamp run)"));
  }
  io::CheckpointReader reader((dir / io::kCheckpointName).string());
  const io::CheckpointHeader& h = reader.header();
  CaseSource source{YAML::Load(h.case_text), h.case_file, h.case_dir, h.case_text, &reader};
  if (h.kind == "dem") return run_dem(source, options, dir);
  if (h.kind == "structure") return run_structure(source, options, dir);
  if (h.kind == "damper") return run_damper(source, options, dir);
  throw Error(fmt::format("{}: a checkpoint of kind '{}', which this version cannot run",
                          reader.archive().source(), h.kind));
}

/// `mpirun -np N pdamp run --resume DIR`: each rank goes on from its checkpoint_rR.bin, on the number of
/// ranks that wrote them (docs/scaling.md, "Checkpoints").
int resume_case_on_ranks(const RunOptions& options, const Communicator& world) {
  namespace fs = std::filesystem;
  const fs::path dir = resume_folder(options);
  const int n_written = count_rank_checkpoints(dir);
  if (n_written == 0) {
    throw Error(fmt::format(
        "--resume {} on {} ranks: {}", dir.string(), world.size(),
        fs::exists(dir / io::kCheckpointName)
            ? "its checkpoint.bin is of a run in one process; go on with pdamp run --resume without mpirun"
            : "no checkpoint_r0.bin there (the run wrote none, or it finished)"));
  }
  if (n_written != world.size())
    throw Error(
        fmt::format("--resume {}: its checkpoints are of a run on {} ranks, not {}; go on with "
                    "mpirun -np {} (docs/scaling.md, \"Checkpoints\")",
                    dir.string(), n_written, world.size(), n_written));
  io::CheckpointReader reader(rank_checkpoint(dir, world.rank()).string());
  const io::CheckpointHeader& h = reader.header();
  CaseSource source{YAML::Load(h.case_text), h.case_file, h.case_dir, h.case_text, &reader};
  if (h.kind == "dem") return run_dem_on_ranks(source, options, dir, world);
  if (h.kind == "damper") return run_damper_on_ranks(source, options, dir, world);
  throw Error(fmt::format("{}: a checkpoint of kind '{}', which this version cannot run on several ranks",
                          reader.archive().source(), h.kind));
}

/// run_case on several ranks: powder and damper cases (docs/scaling.md).
int run_case_on_ranks(const RunOptions& options, const Communicator& world) {
  if (!options.resume_dir.empty()) return resume_case_on_ranks(options, world);
  if (options.case_file.empty()) throw Error("pdamp run: give a case file");
  const YAML::Node root = io::load_yaml_file(options.case_file);
  const std::string kind = io::case_kind(root, options.case_file);
  PDAMP_REQUIRE(kind == "dem" || kind == "damper",
                "{}: kind: '{}' on {} ranks: only powder and damper cases (kind: dem, damper) run on several "
                "ranks yet; run it with one process (docs/scaling.md)",
                options.case_file, kind, world.size());
  const std::filesystem::path out_dir = options.out_dir.empty() ? default_out_folder(options.case_file)
                                                                : std::filesystem::path(options.out_dir);
  if (world.rank() == 0) claim_out_folder(out_dir, options.force, options.quiet);
  world.barrier();
  const CaseSource source{
      root, options.case_file,
      std::filesystem::absolute(std::filesystem::path(options.case_file)).parent_path().string(),
      io::read_text_file(options.case_file), nullptr};
  if (kind == "damper") return run_damper_on_ranks(source, options, out_dir, world);
  return run_dem_on_ranks(source, options, out_dir, world);
}

}  // namespace

void claim_out_folder(const std::filesystem::path& out_dir, bool force, bool quiet) {
  namespace fs = std::filesystem;
  if (fs::exists(out_dir) && !fs::is_directory(out_dir))
    throw Error(
        fmt::format("--out {}: a file of that name exists; the output is a folder", out_dir.string()));
  io::check_output_folder(out_dir, "--out");
  if (!fs::is_directory(out_dir)) return;
  // What marks an earlier run, as it is there: its record, and the checkpoints of one that did not finish.
  std::vector<std::string> held;
  for (const char* name : {"summary.json", "config.resolved.yaml", io::kCheckpointName})
    if (fs::exists(out_dir / name)) held.emplace_back(name);
  const int n_rank_checkpoints = count_rank_checkpoints(out_dir);
  if (n_rank_checkpoints > 0) held.push_back(fmt::format("checkpoint_r0..{}.bin", n_rank_checkpoints - 1));
  if (held.empty()) return;
  if (!force) {
    const bool finished = fs::exists(out_dir / "summary.json");
    const bool resumable = fs::exists(out_dir / io::kCheckpointName) || n_rank_checkpoints > 0;
    std::string go_on;
    if (!finished && resumable) {
      go_on = fmt::format(
          "; it ended without its summary.json (killed?), and {}pdamp run --resume {} goes on "
          "from its last checkpoint",
          n_rank_checkpoints > 0 ? fmt::format("mpirun -np {} ", n_rank_checkpoints) : "", out_dir.string());
    } else if (!finished) {
      go_on = "; it ended without its summary.json (killed?) and left no checkpoint to go on from";
    }
    throw Error(fmt::format(
        "--out {}: holds an earlier run ({}){}; give another folder, or --force to remove that run's files "
        "first (pdamp's outputs only; other files stay)",
        out_dir.string(), fmt::join(held, ", "), go_on));
  }
  std::size_t removed = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(out_dir)) {
    if (entry.is_regular_file() && written_by_a_run(entry.path().filename().string())) {
      fs::remove(entry.path());
      ++removed;
    }
  }
  if (!quiet)
    fmt::print("pdamp run: --force: removed {} files of the earlier run in {}\n", removed, out_dir.string());
}

bool written_by_a_run(const std::string& name) {
  static const std::regex pattern(
      R"((summary\.json|config\.resolved\.yaml|checkpoint(_r[0-9]+)?\.bin(\.new)?(\.tmp)?|)"
      R"((monitor|energy|coupling|trajectories|walls|powder_column)\.csv|(decay|energy)\.png|)"
      R"((particles|mesh|damper)\.pvd|(particles|mesh)_[0-9]+\.vtu|particles_[0-9]+(_r[0-9]+\.vtu|\.pvtu)))");
  return std::regex_match(name, pattern);
}

std::filesystem::path default_out_folder(const std::string& case_file) {
  return std::filesystem::path("results") / std::filesystem::path(case_file).stem();
}

std::string first_mode_warning(double first_mode_hz, double dt) {
  if (!std::isfinite(first_mode_hz))
    return "the structure's lowest mode could not be computed (no supports?), so time.dt is not checked "
           "against it";
  const double steps = 1.0 / (first_mode_hz * dt);
  if (steps >= fem::kMinStepsPerFirstPeriod) return "";
  return fmt::format(
      "time.dt {:.4g} s resolves the structure's lowest mode ({:.5g} Hz) with {:.3g} steps per period, fewer "
      "than {:.0f}: generalized-alpha damps and slows such a mode (docs/fem.md, \"Unresolved modes\"); take "
      "dt <= {:.4g} s",
      dt, first_mode_hz, steps, fem::kMinStepsPerFirstPeriod,
      1.0 / (fem::kMinStepsPerFirstPeriod * first_mode_hz));
}

int run_case(const RunOptions& options, const Communicator& world) {
  const StopSignals signals;  // SIGINT, SIGTERM: finish the step, checkpoint, summary "interrupted"
  if (!world.is_serial()) return run_case_on_ranks(options, world);
  if (!options.resume_dir.empty()) return resume_case(options);
  if (options.case_file.empty()) throw Error("pdamp run: give a case file, or --resume DIR");
  const YAML::Node root = io::load_yaml_file(options.case_file);
  const std::string kind = io::case_kind(root, options.case_file);
  const std::filesystem::path out_dir = options.out_dir.empty() ? default_out_folder(options.case_file)
                                                                : std::filesystem::path(options.out_dir);
  if (kind == "dem" || kind == "structure" || kind == "damper")
    claim_out_folder(out_dir, options.force, options.quiet);
  const CaseSource source{
      root, options.case_file,
      std::filesystem::absolute(std::filesystem::path(options.case_file)).parent_path().string(),
      io::read_text_file(options.case_file), nullptr};
  if (kind == "dem") return run_dem(source, options, out_dir);
  if (kind == "structure") return run_structure(source, options, out_dir);
  if (kind == "damper") return run_damper(source, options, out_dir);
  if (kind == "packing")
    throw Error(fmt::format("{}: a packing case; prepare it with pdamp prepare {} --out packing.csv",
                            options.case_file, options.case_file));
  if (kind == "study")
    throw Error(fmt::format("{}: a study; run it with pdamp study {}", options.case_file, options.case_file));
  throw Error(fmt::format("{}: kind: '{}' cases are not available in this version", options.case_file, kind));
}

}  // namespace pdamp::runs
