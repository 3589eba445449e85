// `pdamp prepare PACKING.yaml --out FILE`: powder packing preparation (docs/model.md section 5, step 1;
// docs/prepare.md). With one target density, writes the packing file FILE and, next to it, FILE's stem with
// .resolved.yaml (the case with every default) and .summary.json (status, achieved density, overlaps,
// timings). With a list of targets, --out is a folder: one packing file per target (packing_phi0.500.csv,
// ...), written as soon as it is ready, compression.csv and compression.png (the bed along the compression
// and the packings taken from it), resolved.yaml and summary.json.
//
// A long preparation checkpoints (docs/reliability.md, "Restart and interruption"): every
// --checkpoint-minutes of wall time, and on SIGINT or SIGTERM, into the folder's checkpoint.bin (FILE's stem
// with .checkpoint.bin for one target); the same command with --resume goes on from it bit for bit.
//
// Under mpirun (the MPI build) the powder is decomposed over the ranks (docs/scaling.md, "The preparation on
// ranks"): every rank runs the protocol, rank 0 writes the files and the summary, each rank its checkpoint
// (checkpoint_rR.bin) and its piece of each VTU snapshot.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <regex>
#include <thread>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/run_control.hpp"
#include "core/stop_signals.hpp"
#include "io/checkpoint_file.hpp"
#include "io/config_reader.hpp"
#include "io/dem_output.hpp"
#include "io/json.hpp"
#include "io/output_path.hpp"
#include "io/packing_config.hpp"
#include "io/packing_files.hpp"
#include "io/plot.hpp"
#include "io/progress.hpp"
#include "io/record_path.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::app {
namespace {

namespace fs = std::filesystem;

struct PrepareOptions {
  std::string case_file;
  std::string out_file;
  std::string bed_cache;  ///< folder of saved beds (docs/prepare.md, "The bed cache"); empty: none
  int threads = 0;
  bool quiet = false;
  bool check_only = false;
  bool vtu = false;
  bool plot = true;
  bool resume = false;               ///< go on from the checkpoint beside the outputs
  bool force = false;                ///< replace an earlier preparation's files at --out
  double checkpoint_minutes = 15.0;  ///< wall time between checkpoints; 0: only on a stop
  std::int64_t stop_after_step = 0;  ///< fault injection: act as if SIGINT arrived after this step
};

/// Where the outputs go: a file for one target, a folder for a list.
struct PrepareLayout {
  bool folder = false;
  Vec3 cavity;
  double r_max = 0.0;
  fs::path out;  ///< the packing file, or the folder
  fs::path summary, resolved, checkpoint;
  /// The checkpoint of rank r of a preparation on several ranks: checkpoint_rR.bin in the folder, or FILE's
  /// stem with .checkpoint_rR.bin.
  fs::path rank_checkpoint(int rank) const {
    const std::string name = checkpoint.string();
    return name.substr(0, name.size() - 4) + fmt::format("_r{}.bin", rank);
  }
  std::string packing_file(double target) const {
    return folder ? (out / fmt::format("packing_phi{:.3f}.csv", target)).string() : out.string();
  }
  std::string vtu_stem(double target) const {
    return folder ? (out / fmt::format("packing_phi{:.3f}", target)).string()
                  : (out.parent_path() / out.stem()).string();
  }
};

/// Forwards progress to the progress line, reports the phases, writes each packing as soon as it is ready
/// and optionally a VTU snapshot of each phase.
class PrepareObserver : public scenario::PackingObserver {
 public:
  /// On several ranks every rank has one: rank 0 reports and writes the files, each writes its VTU pieces.
  PrepareObserver(io::ProgressLine& progress, bool quiet, bool vtu, const PrepareLayout& layout, int rank)
      : progress_(progress), quiet_(quiet || rank != 0), vtu_(vtu), rank0_(rank == 0), layout_(layout) {}
  void on_progress(const scenario::Progress& p) override { progress_.update(p); }
  void on_phase_end(scenario::PackingPhase phase, const scenario::PrepPowder& powder) override {
    const char* name = phase == scenario::PackingPhase::settled      ? "settled"
                       : phase == scenario::PackingPhase::compressed ? "compressed"
                       : phase == scenario::PackingPhase::filled     ? "filled"
                                                                     : "relaxed";
    // The deposited bed is one for all targets; the others belong to the target being made.
    const bool shared = phase == scenario::PackingPhase::settled && layout_.folder;
    if (vtu_ && phase != scenario::PackingPhase::relaxed) {
      // The packings come in the order of the targets: the one being made follows those written.
      const double target = targets_[std::min(written_.size(), targets_.size() - 1)];
      const std::string stem = shared ? (layout_.out / "deposited").string() : layout_.vtu_stem(target);
      write_vtu(fmt::format("{}_{}", stem, shared ? "bed" : name), powder);
    }
    // The powder's queries are collective: every rank asks them, rank 0 prints.
    const double overlap = powder.max_overlap();
    const bool settled = phase == scenario::PackingPhase::settled;
    const Vec3 size = layout_.cavity;
    const double h = settled ? powder.surface_height(size.x, size.y, 2.0 * layout_.r_max) : 0.0;
    const double volume = settled ? powder.volume_below(std::numeric_limits<double>::infinity()) : 0.0;
    const double box_phi = settled ? powder.density_in_box(Vec3{}, size) : 0.0;
    if (quiet_) return;
    progress_.finish();
    fmt::print("pdamp prepare: {} at t = {:.4f} s (step {}), largest overlap {:.3g} m\n", name, powder.time(),
               powder.step_count(), overlap);
    if (settled) {
      fmt::print("pdamp prepare: deposited bed {:.4g} m high, Phi {:.4f} (bed), {:.4f} in the cavity's box\n",
                 h, volume / (size.x * size.y * h), box_phi);
    }
    std::fflush(stdout);  // phases show up in a log file as they happen
  }
  void on_packing(const scenario::PreparedPacking& packing, const scenario::PrepPowder& relaxed) override {
    const double target = packing.params.packing_density;
    if (rank0_) io::write_packing_file(layout_.packing_file(target), packing);
    if (vtu_) write_vtu(layout_.vtu_stem(target) + "_relaxed", relaxed);
    written_.push_back(layout_.packing_file(target));
    if (!quiet_) {
      progress_.finish();
      fmt::print(
          "pdamp prepare: target {} reached: Phi {:.5f}, plate pressure {:.4g} Pa, coordination {:.3f}, "
          "written to {}\n",
          target, packing.packing_density, packing.top_pressure, packing.mean_coordination, written_.back());
      std::fflush(stdout);
    }
  }
  void on_resumed(const scenario::PreparationResult& so_far) override {
    for (const scenario::PreparedPacking& made : so_far.packings) {
      const std::string file = layout_.packing_file(made.params.packing_density);
      if (!fs::exists(file))
        throw Error(
            fmt::format("{}: the packing made before the checkpoint is missing; prepare again "
                        "without --resume",
                        file));
      written_.push_back(file);
    }
  }
  void set_targets(std::vector<double> targets) { targets_ = std::move(targets); }
  const std::vector<std::string>& written() const { return written_; }

 private:
  /// STEM.vtu, or on several ranks this rank's piece and rank 0's STEM.pvtu.
  static void write_vtu(const std::string& stem, const scenario::PrepPowder& powder) {
    const std::vector<int> counts = powder.local_contact_counts();
    io::write_particle_pieces(stem, powder.rank(), powder.n_ranks(), powder.local_particles(), counts);
  }

  io::ProgressLine& progress_;
  bool quiet_, vtu_, rank0_;
  const PrepareLayout& layout_;
  std::vector<double> targets_;
  std::vector<std::string> written_;
};

/// compression.csv: the bed along the compression, and a row per packing taken from it (its file named).
void write_compression_csv(const std::string& path, const scenario::PreparationResult& result,
                           const std::vector<std::string>& files) {
  std::string text =
      "time_s,plate_height_m,phi,plate_pressure_pa,coordination,sliding_fraction,max_overlap_m,"
      "kinetic_energy_j,packing\n";
  for (const scenario::CompressionRow& r : result.compression) {
    const std::string name = r.packing >= 0 && r.packing < static_cast<int>(files.size())
                                 ? fs::path(files[r.packing]).filename().string()
                                 : std::string();
    text += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", r.time,
                        r.plate_height, r.packing_density, r.plate_pressure, r.coordination,
                        r.sliding_fraction, r.max_overlap, r.kinetic_energy, name);
  }
  io::write_text_file(path, text);
}

io::JsonObject packing_json(const scenario::PreparedPacking& r) {
  io::JsonObject j;
  const double d50 = r.params.distribution.d50;
  j.set("n_particles", r.n_particles)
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
      .set("sliding_fraction", r.sliding_fraction)
      .set("settle_time_s", r.settle_time)
      .set("compression_time_s", r.compression_time)
      .set("relaxation_time_s", r.relaxation_time)
      .set("method", r.params.method == scenario::PackingMethod::fill ? "fill" : "settle")
      .set("n_steps", r.n_steps)
      .set("wall_s", r.wall_seconds);
  return j;
}

/// What an earlier preparation wrote where this one writes (docs/workflow.md, "The output folder"): for a
/// list of targets the folder's packing files, record, compression table and plot, checkpoints and
/// snapshots; for one target the packing file and the files beside it named after its stem.
std::vector<fs::path> earlier_preparation(const PrepareLayout& layout) {
  std::vector<fs::path> found;
  if (layout.folder) {
    if (!fs::is_directory(layout.out)) return found;
    static const std::regex written(
        R"((summary\.json|resolved\.yaml|compression\.(csv|png)|packing_phi[0-9.]+\.csv(\.tmp)?|)"
        R"(checkpoint(_r[0-9]+)?\.bin(\.new)?(\.tmp)?|.*_(settled|compressed|relaxed|deposited)[_r0-9]*\.p?vtu))");
    for (const fs::directory_entry& entry : fs::directory_iterator(layout.out))
      if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), written))
        found.push_back(entry.path());
    std::sort(found.begin(), found.end());
    return found;
  }
  for (const fs::path& p : {layout.out, layout.summary, layout.resolved, layout.checkpoint})
    if (fs::is_regular_file(p)) found.push_back(p);
  return found;
}

/// --out before a fresh preparation, as `pdamp run` treats its folder: a file pdamp did not write is left
/// alone (refused, --force or not); an earlier preparation's files are refused unless --force, which removes
/// them and nothing else (on rank 0, of a preparation on several ranks).
void claim_preparation_output(const PrepareLayout& layout, bool force, bool quiet, bool rank0) {
  if (!layout.folder && fs::is_regular_file(layout.out)) {
    bool pdamps = false;
    try {
      pdamps = io::read_packing_header(layout.out.string()).has_value();
    } catch (const Error&) {
      // a '#' header that is no YAML, or a damaged one: not a packing pdamp wrote
    }
    if (!pdamps) {
      throw Error(
          fmt::format("--out {}: a file pdamp did not write (no '# format: pdamp packing' header); pdamp "
                      "leaves it alone, --force or not: give another name",
                      layout.out.string()));
    }
  }
  const std::vector<fs::path> earlier = earlier_preparation(layout);
  if (earlier.empty()) return;
  std::vector<std::string> names;
  for (const fs::path& p : earlier) names.push_back(p.filename().string());
  if (!force) {
    throw Error(fmt::format(
        "--out {}: holds an earlier preparation ({}); give another {}, or --force to remove its files first "
        "(pdamp's outputs only; other files stay)",
        layout.out.string(), fmt::join(names, ", "), layout.folder ? "folder" : "name"));
  }
  if (!rank0) return;  // every rank refuses alike; rank 0 removes
  for (const fs::path& p : earlier) fs::remove(p);
  if (!quiet)
    fmt::print("pdamp prepare: --force: removed {} files of the earlier preparation at {}\n", earlier.size(),
               layout.out.string());
}

/// The checkpoints of a preparation on this many ranks and where they are: checks that a --resume finds the
/// set an interrupted run on as many ranks left, and that a fresh start finds none.
void check_checkpoints(const PrepareLayout& layout, const Communicator& world, bool resume,
                       const std::string& again) {
  int n_written = 0;
  while (fs::exists(layout.rank_checkpoint(n_written))) ++n_written;
  const bool serial_file = fs::exists(layout.checkpoint);
  if (n_written == 1) {
    // One process writes checkpoint.bin, so a lone rank file is what is left of a set (a run stopped while
    // removing its files).
    throw Error(
        fmt::format("{} is the only file of an incomplete set of rank checkpoints: delete it to start over",
                    layout.rank_checkpoint(0).string()));
  }
  if (!resume) {
    if (serial_file || n_written > 0) {
      throw Error(fmt::format(
          "{} holds an interrupted preparation: go on with {}{} --resume, or delete it to start over",
          (serial_file ? layout.checkpoint : layout.rank_checkpoint(0)).string(),
          serial_file ? "" : fmt::format("mpirun -np {} ", n_written), again));
    }
    return;
  }
  if (world.is_serial()) {
    if (serial_file) return;
    throw Error(n_written > 0
                    ? fmt::format("--resume: {} is of a preparation on {} ranks; go on with mpirun -np {} {} "
                                  "--resume (docs/scaling.md)",
                                  layout.rank_checkpoint(0).string(), n_written, n_written, again)
                    : fmt::format("--resume: no checkpoint {} to go on from (run without --resume to start)",
                                  layout.checkpoint.string()));
  }
  if (n_written == world.size()) return;
  throw Error(
      n_written > 0
          ? fmt::format("--resume: {} holds the checkpoints of a preparation on {} ranks, not {}; go on with "
                        "mpirun -np {} {} --resume (docs/scaling.md, \"Checkpoints\")",
                        layout.rank_checkpoint(0).string(), n_written, world.size(), n_written, again)
      : serial_file ? fmt::format("--resume: {} is of a preparation in one process; go on with {} --resume "
                                  "without mpirun",
                                  layout.checkpoint.string(), again)
                    : fmt::format("--resume: no checkpoint {} to go on from (run without --resume to start)",
                                  layout.rank_checkpoint(0).string()));
}

int prepare(const PrepareOptions& o, const Communicator& world) {
  const bool rank0 = world.rank() == 0;
  const YAML::Node root = io::load_yaml_file(o.case_file);
  io::PackingConfig config;
  try {
    config = io::read_packing_case(root);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", o.case_file, e.what()));
  }
  const int threads = o.threads > 0 ? o.threads : config.threads;
  config.params.params.n_threads = threads;
  if (!o.bed_cache.empty()) {
    if (!config.params.deposition_differs()) {
      throw Error(fmt::format(
          "--bed-cache {}: the deposition of {} has the powder's own stiffness and dt, and only a "
          "deposition at its own stiffness is saved (docs/prepare.md, \"The bed cache\")",
          o.bed_cache, o.case_file));
    }
    config.params.bed_cache_dir = fs::absolute(o.bed_cache).lexically_normal().string();
  }
  config.resolved["threads"] = threads;
  const YAML::Node derived = config.resolved["derived"];
  if (o.check_only) {
    if (!rank0) return 0;
    fmt::print(
        "{}: valid packing case, {} particles, grid {:.4g} m high, dt {:.4g} s ({:.1f} per shortest "
        "contact)\n",
        o.case_file, derived["n_particles"].as<std::size_t>(), derived["grid_height"].as<double>(),
        config.params.params.dt, derived["steps_per_shortest_contact"].as<double>());
    if (derived["deposition_dt"]) {
      fmt::print("  the deposition: k_N {:.5g} N/m, its own dt {:.4g} s\n",
                 derived["deposition_normal_stiffness"].as<double>(), derived["deposition_dt"].as<double>());
    }
    fmt::print("  estimate: {}; {:.3g} GB free now\n",
               scenario::describe(
                   scenario::estimate_run(derived["n_particles"].as<double>(), 0.0, 0.0, threads), threads),
               scenario::available_memory_bytes() / 1e9);
    return 0;
  }

  PrepareLayout layout;
  layout.folder = root["packing_density"] && root["packing_density"].IsSequence();
  layout.cavity = config.params.cavity_size;
  layout.r_max = config.params.distribution.largest_radius();
  layout.out =
      o.out_file.empty()
          ? fs::path("results") / (fs::path(o.case_file).stem().string() + (layout.folder ? "" : ".csv"))
          : fs::path(o.out_file);
  // The target is checked before anything runs: a preparation of half an hour must not fail on its rename.
  if (layout.folder && fs::exists(layout.out) && !fs::is_directory(layout.out)) {
    throw Error(
        fmt::format("--out {}: a file of that name exists; a list of targets writes a folder of packing "
                    "files",
                    layout.out.string()));
  }
  if (!layout.folder && fs::is_directory(layout.out)) {
    throw Error(
        fmt::format("--out {}: a folder; a single target writes one packing file: give its name, e.g. "
                    "--out {}",
                    layout.out.string(), (layout.out / "packing.csv").string()));
  }
  io::check_output_folder(layout.folder ? layout.out : layout.out.parent_path(), "--out", layout.out);
  if (layout.folder) {
    if (rank0) fs::create_directories(layout.out);
    layout.summary = layout.out / "summary.json";
    layout.resolved = layout.out / "resolved.yaml";
    layout.checkpoint = layout.out / io::kCheckpointName;
  } else {
    if (rank0 && layout.out.has_parent_path()) fs::create_directories(layout.out.parent_path());
    const fs::path stem = layout.out.parent_path() / layout.out.stem();
    layout.summary = stem.string() + ".summary.json";
    layout.resolved = stem.string() + ".resolved.yaml";
    layout.checkpoint = stem.string() + ".checkpoint.bin";
  }

  // The checkpoint (docs/reliability.md, "Restart and interruption"): refused unless written for this case.
  const std::uint64_t hash = io::case_hash(config.resolved, 0);
  std::unique_ptr<io::CheckpointReader> resume;
  const std::string again = fmt::format("pdamp prepare {} --out {}", o.case_file, layout.out.string());
  world.barrier();                                    // the folder exists
  check_checkpoints(layout, world, o.resume, again);  // an interrupted preparation is named as such first
  if (!o.resume) claim_preparation_output(layout, o.force, o.quiet, rank0);
  world.barrier();  // every rank has looked at --out before rank 0 writes there
  const std::string checkpoint_path =
      (world.is_serial() ? layout.checkpoint : layout.rank_checkpoint(world.rank())).string();
  if (o.resume) {
    if (config.params.method != scenario::PackingMethod::settle)
      throw Error("--resume: the gas fill (preparation.method: fill) has no checkpoints");
    resume = std::make_unique<io::CheckpointReader>(checkpoint_path);
    resume->expect_case(hash);
    io::expect_one_step(*resume, world, layout.out.string());
  }
  if (rank0) {
    fs::remove(layout.summary);
    io::write_yaml_file(layout.resolved.string(), config.resolved);
  }

  const StopSignals signals;  // SIGINT, SIGTERM: finish the step, checkpoint, summary "interrupted"
  io::CheckpointHeader header;
  header.kind = "packing";
  header.case_hash = hash;
  header.case_file = o.case_file;
  header.case_dir = fs::absolute(o.case_file).parent_path().string();
  header.case_text = io::read_text_file(o.case_file);
  RunControl control;
  control.checkpoint_wall_seconds = 60.0 * o.checkpoint_minutes;
  if (world.is_serial())
    io::use_checkpoint_file(control, checkpoint_path, header, o.stop_after_step);
  else
    io::use_rank_checkpoint_file(control, checkpoint_path, header, o.stop_after_step, world);
  if (resume) {
    control.resume = &resume->archive();
    io::CheckpointReader* reader = resume.get();
    control.on_resumed = [reader] { reader->expect_end(); };
    if (!o.quiet && rank0)
      fmt::print("pdamp prepare: going on from {} at step {} (t = {:.6g} s)\n", checkpoint_path,
                 reader->header().step, reader->header().time);
  }

  io::JsonObject summary;
  // Paths relative to the summary's folder (docs/workflow.md, "Paths in records").
  const fs::path record_dir = layout.summary.parent_path();
  auto in_record = [&record_dir](const std::vector<std::string>& paths) {
    return io::paths_in_record(paths, record_dir);
  };
  summary.set("kind", "packing")
      .set("case", io::path_in_record(o.case_file, record_dir))
      .set("out", io::path_in_record(layout.out, record_dir))
      .set("threads", threads)
      .set("ranks", world.size());
  if (!layout.folder) summary.set("file", io::path_in_record(layout.out, record_dir));
  io::ProgressLine progress("pdamp prepare", o.quiet || !rank0);
  PrepareObserver observer(progress, o.quiet, o.vtu, layout, world.rank());
  const std::vector<double> targets = config.params.target_list();
  observer.set_targets(targets);
  if (!o.quiet && rank0) {
    fmt::print("pdamp prepare: {} particles for packing density {} in a {} x {} x {} m cavity{}\n",
               derived["n_particles"].as<std::size_t>(), fmt::join(targets, ", "),
               config.params.cavity_size.x, config.params.cavity_size.y, config.params.cavity_size.z,
               world.is_serial() ? "" : fmt::format(", on {} ranks", world.size()));
    std::fflush(stdout);
  }
  scenario::PreparationResult result;
  const std::string launch = world.is_serial() ? "" : fmt::format("mpirun -np {} ", world.size());
  try {
    if (world.is_serial()) {
      result = scenario::prepare_packings(config.params, observer, control);
    } else {
      // The powder decomposed in slabs along the cavity's length, as a run's (docs/scaling.md).
      result = scenario::prepare_packings(config.params, observer, control,
                                          scenario::RankPowderMaker(world, dem::DecompositionParams{}));
    }
    progress.finish();
  } catch (const Interrupted& e) {
    progress.finish();
    if (!rank0) return 128 + e.signal();
    const std::string how =
        e.checkpointed() ? launch + again + " --resume"
                         : "the same command again (nothing was checkpointed: the stop came before the "
                           "deposition's first step, or in a gas fill)";
    summary.set("status", "interrupted")
        .set("reason", fmt::format("{}; go on with: {}", e.what(), how))
        .set("checkpoint", e.checkpointed()
                               ? (world.is_serial() ? checkpoint_path
                                                    : layout.rank_checkpoint(0).string() +
                                                          fmt::format(" (of {} ranks)", world.size()))
                               : "")
        .set("checkpoint_step", e.step())
        .set("packing_files", in_record(observer.written()));
    io::write_text_file(layout.summary.string(), summary.dump());
    fmt::print(stderr, "\npdamp prepare: interrupted: {}\npdamp prepare: go on with: {}\n", e.what(), how);
    return 128 + e.signal();
  } catch (const std::exception& e) {
    progress.finish();
    if (!rank0) {
      // Rank 0 takes the same decisions, so it fails alike, reports and ends every rank; a failure of this
      // rank alone ends them after a grace that lets rank 0 write its summary if it fails too.
      std::this_thread::sleep_for(std::chrono::seconds(10));
      fmt::print(stderr, "pdamp prepare: rank {}: failed: {}\n", world.rank(), e.what());
      return kExitRunFailed;
    }
    summary.set("status", "failed")
        .set("reason", e.what())
        .set("packing_files", in_record(observer.written()));
    io::write_text_file(layout.summary.string(), summary.dump());
    fmt::print(stderr, "pdamp prepare: failed: {}\n", e.what());
    return kExitRunFailed;
  }
  if (!rank0) {
    world.barrier();              // rank 0 has written everything: the checkpoints go
    fs::remove(checkpoint_path);  // a finished preparation cannot go on
    return 0;
  }
  std::vector<io::JsonObject> packings;
  for (const scenario::PreparedPacking& packing : result.packings) packings.push_back(packing_json(packing));
  summary.set("status", "ok")
      .set("reason", "")
      .set("resumed_from_step", resume ? resume->header().step : 0)
      .set("packing_files", in_record(observer.written()))
      .set("peak_rss_mb", peak_rss_mb());
  if (layout.folder) {
    summary.set("packings", packings);
  } else {
    summary.set("packing", packings.front());
  }
  if (config.params.method == scenario::PackingMethod::settle) {
    io::JsonObject deposition;
    deposition.set("density", result.deposited_density)
        .set("box_density", result.deposited_box_density)
        .set("height_m", result.deposited_height)
        .set("coordination", result.deposited_coordination)
        .set("time_s", result.deposition_time)
        .set("density_profile", result.deposited_profile)
        .set("from_bed_cache", result.bed_from_cache);
    summary.set("deposition", deposition).set("n_steps", result.n_steps).set("wall_s", result.wall_seconds);
  }
  if (layout.folder && !result.compression.empty()) {
    const std::string csv = (layout.out / "compression.csv").string();
    write_compression_csv(csv, result, observer.written());
    summary.set("compression", io::path_in_record(csv, record_dir));
    if (o.plot) {
      io::run_plot_script(io::scripts_directory(PDAMP_SOURCE_DIR) + "/plot_compression.py",
                          fmt::format("'{}' '{}'", csv, (layout.out / "compression.png").string()));
    }
  }
  io::write_text_file(layout.summary.string(), summary.dump());
  world.barrier();              // every rank keeps its checkpoint until the outputs are written
  fs::remove(checkpoint_path);  // a finished preparation cannot go on
  if (!o.quiet) {
    for (const scenario::PreparedPacking& packing : result.packings) {
      fmt::print(
          "pdamp prepare: {} particles, packing density {:.5f} (target {}), largest overlap {:.3g} m "
          "({:.2f} % of D50)\n",
          packing.n_particles, packing.packing_density, packing.params.packing_density, packing.max_overlap,
          100.0 * packing.max_overlap / config.params.distribution.d50);
    }
    fmt::print("pdamp prepare: {} in {:.1f} s; summary in {}\n", layout.folder ? "packings" : "packing",
               result.wall_seconds > 0.0 ? result.wall_seconds : result.packings.front().wall_seconds,
               layout.summary.string());
  }
  return 0;
}

}  // namespace

void add_prepare_command(CLI::App& app, Action& action, const Communicator& world) {
  auto options = std::make_shared<PrepareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "prepare",
      "Prepare a powder packing (kind: packing): settle, compress to the target density, write it");
  cmd->add_option("case", options->case_file, "Packing case (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", options->out_file,
                  "FILE|DIR: the packing file of one target, or the folder of a list of targets' packings "
                  "(default: results/<case name>.csv, or results/<case name>/ for a list)");
  cmd->add_option("--threads", options->threads, "OpenMP threads (default: the case's threads, else 1)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option(
      "--bed-cache", options->bed_cache,
      "Folder of saved beds: a deposition at its own stiffness is read from there if saved before, "
      "else saved there (docs/prepare.md)");
  cmd->add_flag("--quiet", options->quiet, "No progress line or closing message");
  cmd->add_flag("--check", options->check_only, "Validate the case and print the plan, without running");
  cmd->add_flag("--vtu", options->vtu,
                "Also write ParaView snapshots <out>_settled/_compressed/_relaxed.vtu");
  cmd->add_flag("!--no-plot", options->plot, "No compression.png");
  cmd->add_flag("--force", options->force,
                "Replace an earlier preparation at --out (removes its files only; a file pdamp did not write "
                "stays)");
  cmd->add_flag(
      "--resume", options->resume,
      "Go on from the checkpoint an interrupted preparation left beside --out (docs/reliability.md)");
  cmd->add_option("--checkpoint-minutes", options->checkpoint_minutes,
                  "Wall time between checkpoints (default 15; 0: only when stopped by a signal)")
      ->check(CLI::Range(0.0, 1.0e6));
  cmd->add_option("--stop-after-step", options->stop_after_step,
                  "Fault injection: act as if SIGINT arrived after this step (tests)")
      ->check(CLI::Range(std::int64_t{1}, std::numeric_limits<std::int64_t>::max()));
  cmd->callback(
      [options, &action, world] { action = [options, world] { return prepare(*options, world); }; });
}

}  // namespace pdamp::app
