// `pdamp prepare PACKING.yaml --out FILE`: powder packing preparation (MODEL.md section 5, step 1;
// docs/prepare.md). Writes the packing file FILE and, next to it, FILE's stem with .resolved.yaml (the case
// with every default) and .summary.json (status, achieved density, overlaps, timings).
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "io/config_reader.hpp"
#include "io/dem_output.hpp"
#include "io/json.hpp"
#include "io/packing_config.hpp"
#include "io/packing_files.hpp"
#include "io/progress.hpp"

namespace pdamp::app {
namespace {

namespace fs = std::filesystem;

struct PrepareOptions {
  std::string case_file;
  std::string out_file;
  int threads = 0;
  bool quiet = false;
  bool check_only = false;
  bool vtu = false;
};

/// Forwards progress to the progress line, reports the phases and optionally writes a VTU snapshot of each.
class PrepareObserver : public scenario::PackingObserver {
 public:
  PrepareObserver(io::ProgressLine& progress, bool quiet, std::string vtu_stem)
      : progress_(progress), quiet_(quiet), vtu_stem_(std::move(vtu_stem)) {}
  void on_progress(const scenario::Progress& p) override { progress_.update(p); }
  void on_phase_end(scenario::PackingPhase phase, const dem::DemSystem& system) override {
    const char* name = phase == scenario::PackingPhase::settled      ? "settled"
                       : phase == scenario::PackingPhase::compressed ? "compressed"
                       : phase == scenario::PackingPhase::filled     ? "filled"
                                                                     : "relaxed";
    if (!vtu_stem_.empty()) io::write_particle_vtu(fmt::format("{}_{}.vtu", vtu_stem_, name), system);
    if (quiet_) return;
    progress_.finish();
    fmt::print("pdamp prepare: {} at t = {:.4f} s (step {}), largest overlap {:.3g} m\n", name, system.time(),
               system.step_count(), system.max_overlap());
    std::fflush(stdout);  // phases show up in a log file as they happen
  }

 private:
  io::ProgressLine& progress_;
  bool quiet_;
  std::string vtu_stem_;
};

io::JsonObject packing_json(const scenario::PreparedPacking& r) {
  io::JsonObject j;
  const double d50 = r.params.distribution.d50;
  j.set("n_particles", r.particles.size())
      .set("packing_density", r.packing_density)
      .set("target_packing_density", r.params.packing_density)
      .set("max_overlap_m", r.max_overlap)
      .set("max_overlap_relative_d50", r.max_overlap / d50)
      .set("max_overlap_pair_m", r.max_overlap_pair)
      .set("settled_packing_density", r.settled_packing_density)
      .set("density_profile", r.density_profile)
      .set("top_pressure_pa", r.top_pressure)
      .set("bottom_pressure_pa", r.bottom_pressure)
      .set("mean_coordination", r.mean_coordination)
      .set("settle_time_s", r.settle_time)
      .set("compression_time_s", r.compression_time)
      .set("relaxation_time_s", r.relaxation_time)
      .set("method", r.params.method == scenario::PackingMethod::fill ? "fill" : "settle")
      .set("n_steps", r.n_steps)
      .set("wall_s", r.wall_seconds);
  return j;
}

int prepare(const PrepareOptions& o) {
  const YAML::Node root = io::load_yaml_file(o.case_file);
  io::PackingConfig config;
  try {
    config = io::read_packing_case(root);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", o.case_file, e.what()));
  }
  const int threads = o.threads > 0 ? o.threads : config.threads;
  config.params.params.n_threads = threads;
  config.resolved["threads"] = threads;
  const YAML::Node derived = config.resolved["derived"];
  if (o.check_only) {
    fmt::print(
        "{}: valid packing case, {} particles, grid {:.4g} m high, dt {:.4g} s ({:.1f} per shortest "
        "contact)\n",
        o.case_file, derived["n_particles"].as<std::size_t>(), derived["grid_height"].as<double>(),
        config.params.params.dt, derived["steps_per_shortest_contact"].as<double>());
    return 0;
  }

  fs::path out = o.out_file.empty() ? fs::path("results") / (fs::path(o.case_file).stem().string() + ".csv")
                                    : fs::path(o.out_file);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  const fs::path stem = out.parent_path() / out.stem();
  const fs::path summary_path = stem.string() + ".summary.json";
  fs::remove(summary_path);
  io::write_yaml_file(stem.string() + ".resolved.yaml", config.resolved);

  io::JsonObject summary;
  summary.set("kind", "packing").set("case", o.case_file).set("file", out.string()).set("threads", threads);
  io::ProgressLine progress("pdamp prepare", o.quiet);
  PrepareObserver observer(progress, o.quiet, o.vtu ? stem.string() : std::string());
  if (!o.quiet) {
    fmt::print("pdamp prepare: {} particles for packing density {} in a {} x {} x {} m cavity\n",
               derived["n_particles"].as<std::size_t>(), config.params.packing_density,
               config.params.cavity_size.x, config.params.cavity_size.y, config.params.cavity_size.z);
    std::fflush(stdout);
  }
  scenario::PreparedPacking packing;
  try {
    packing = scenario::prepare_packing(config.params, observer);
    progress.finish();
    io::write_packing_file(out.string(), packing);
  } catch (const std::exception& e) {
    progress.finish();
    summary.set("status", "failed").set("reason", e.what());
    io::write_text_file(summary_path.string(), summary.dump());
    fmt::print(stderr, "pdamp prepare: failed: {}\n", e.what());
    return kExitRunFailed;
  }
  summary.set("status", "ok").set("reason", "").set("packing", packing_json(packing));
  io::write_text_file(summary_path.string(), summary.dump());
  if (!o.quiet) {
    fmt::print(
        "pdamp prepare: {} particles, packing density {:.5f} (target {}), largest overlap {:.3g} m "
        "({:.2f} % of D50), {} steps in {:.1f} s\n",
        packing.particles.size(), packing.packing_density, config.params.packing_density, packing.max_overlap,
        100.0 * packing.max_overlap / config.params.distribution.d50, packing.n_steps, packing.wall_seconds);
    fmt::print("pdamp prepare: packing in {}, summary in {}\n", out.string(), summary_path.string());
  }
  return 0;
}

}  // namespace

void add_prepare_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<PrepareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "prepare",
      "Prepare a powder packing (kind: packing): settle, compress to the target density, write it");
  cmd->add_option("case", options->case_file, "Packing case (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", options->out_file, "Packing file to write (default: results/<case name>.csv)");
  cmd->add_option("--threads", options->threads, "OpenMP threads (default: the case's threads, else 1)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--quiet", options->quiet, "No progress line or closing message");
  cmd->add_flag("--check", options->check_only, "Validate the case and print the plan, without running");
  cmd->add_flag("--vtu", options->vtu,
                "Also write ParaView snapshots <out>_settled/_compressed/_relaxed.vtu");
  cmd->callback([options, &action] { action = [options] { return prepare(*options); }; });
}

}  // namespace pdamp::app
