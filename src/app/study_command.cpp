// `pdamp study STUDY.yaml`: runs every variant of a parameter study as its own `pdamp run`, several side by
// side, skips the ones finished before, and gathers the results into tables and plots (docs/study.md).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

#include "app/commands.hpp"
#include "app/process_pool.hpp"
#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "io/checkpoint_file.hpp"
#include "io/config_reader.hpp"
#include "io/json.hpp"
#include "io/output_path.hpp"
#include "io/packing_config.hpp"
#include "io/plot.hpp"
#include "io/progress.hpp"
#include "io/record_path.hpp"
#include "io/study_config.hpp"
#include "io/study_results.hpp"
#include "runs/packing_cache.hpp"

namespace pdamp::app {
namespace {

namespace fs = std::filesystem;

struct StudyOptions {
  std::string study_file;
  std::string out_dir;
  int jobs = 1;
  int threads = 0;  ///< per variant; 0: the cores shared out among the jobs
  bool dry_run = false;
  bool plot = true;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// The last non-empty line of a log, which is where pdamp puts its error message.
std::string last_line(const std::string& text) {
  std::size_t end = text.find_last_not_of("\n\r ");
  if (end == std::string::npos) return "";
  const std::size_t begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1,
                     end + 1 - (begin == std::string::npos ? 0 : begin + 1));
}

std::string strip_prefix(std::string text, const std::string& prefix) {
  if (text.rfind(prefix, 0) == 0) text.erase(0, prefix.size());
  return text;
}

std::string describe(const io::StudyConfig& config, const io::StudyVariant& variant) {
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < config.varied_keys.size(); ++k)
    parts.push_back(fmt::format("{} = {}", config.varied_keys[k], variant.values[k]));
  if (variant.seed) parts.push_back(fmt::format("{} = {}", config.seed_key, *variant.seed));
  return fmt::format("{}", fmt::join(parts, ", "));
}

/// A scratch folder removed when it goes out of scope.
class ScratchFolder {
 public:
  explicit ScratchFolder(fs::path path) : path_(std::move(path)) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// `pdamp check` of every variant, before anything is written: a value the case's own rules refuse (a
/// negative friction, a face set the mesh lacks) stops the study with the variant's label and the message.
void check_variants(const io::StudyConfig& config, const std::string& executable, int jobs) {
  const ScratchFolder scratch(fs::temp_directory_path() / fmt::format("pdamp_study_check_{}", ::getpid()));
  std::vector<ChildProcess> checks;
  for (const io::StudyVariant& variant : config.variants) {
    const fs::path file = scratch.path() / (variant.label + ".yaml");
    io::write_text_file(file.string(), variant.case_text);
    checks.push_back(
        {{executable, "check", file.string()}, (scratch.path() / (variant.label + ".log")).string()});
  }
  std::vector<std::string> problems;
  run_processes(checks, jobs, [&](std::size_t index, const ChildOutcome& outcome) {
    if (outcome.exit_code == 0) return;
    const io::StudyVariant& variant = config.variants[index];
    std::string message = strip_prefix(last_line(read_text(checks[index].log_file)), "pdamp: error: ");
    message = strip_prefix(message, checks[index].argv[2] + ": ");
    problems.push_back(fmt::format("variant {} ({}): {}", variant.label, describe(config, variant), message));
  });
  if (!problems.empty()) {
    std::sort(problems.begin(), problems.end());
    const std::size_t n_problems = problems.size(), n_shown = 10;
    if (n_problems > n_shown) {
      problems.resize(n_shown);
      problems.push_back(fmt::format("... and {} more", n_problems - n_shown));
    }
    throw Error(fmt::format("{}: {} of {} variants are not valid cases:\n  {}", config.file, n_problems,
                            config.variants.size(), fmt::join(problems, "\n  ")));
  }
}

/// A variant is done when its summary.json says ok and its case.yaml says what the study would write now.
bool is_done(const fs::path& folder, const io::StudyVariant& variant) {
  const std::optional<std::string> status = io::summary_status((folder / "summary.json").string());
  return status && *status == "ok" && fs::is_regular_file(folder / "case.yaml") &&
         io::same_case_text(read_text(folder / "case.yaml"), variant.case_text);
}

/// An unfinished variant goes on from its checkpoint when the study's case for it is unchanged.
bool can_resume(const fs::path& folder, const io::StudyVariant& variant) {
  return fs::is_regular_file(folder / io::kCheckpointName) && fs::is_regular_file(folder / "case.yaml") &&
         io::same_case_text(read_text(folder / "case.yaml"), variant.case_text);
}

/// Renders decay.png and trend.png where their data exist; returns the plots written.
std::vector<std::string> plot_study(const io::StudyConfig& config,
                                    const std::vector<io::VariantResult>& results, const fs::path& out_dir) {
  const auto ok = [](const io::VariantResult& r) { return r.status == "ok"; };
  const bool decay = std::any_of(results.begin(), results.end(),
                                 [&](const io::VariantResult& r) { return ok(r) && r.has_monitor; });
  bool trend = false;
  for (const std::string& y : config.plot.y) {
    const std::size_t column = static_cast<std::size_t>(
        std::find(config.collect.begin(), config.collect.end(), y) - config.collect.begin());
    for (const io::VariantResult& r : results) trend = trend || (ok(r) && !r.collected[column].empty());
  }
  std::vector<std::string> xs{config.plot.x};
  xs.insert(xs.end(), config.plot.more_x.begin(), config.plot.more_x.end());
  auto trend_png = [&](std::size_t k) {
    return out_dir / (k == 0 ? std::string("trend.png") : fmt::format("trend_{}.png", k + 1));
  };
  fs::remove(out_dir / "decay.png");  // a plot of an earlier run must not pass for this one's
  for (std::size_t k = 0; k < xs.size(); ++k) fs::remove(trend_png(k));
  if (!decay && !trend) return {};
  std::vector<std::string> written;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    // One line per combination of the other varied keys; zipped keys move together, so they make one line,
    // and a key given one value splits nothing. Against a collected x, the first varied key with more than
    // one value is taken as the one that moves it.
    const bool x_varied =
        std::find(config.varied_keys.begin(), config.varied_keys.end(), xs[k]) != config.varied_keys.end();
    auto n_values = [&](std::size_t v) {
      std::set<std::string> seen;
      for (const io::StudyVariant& variant : config.variants) seen.insert(variant.values[v]);
      return seen.size();
    };
    std::vector<std::string> others;
    bool mover_found = x_varied;
    for (std::size_t v = 0; v < config.varied_keys.size(); ++v) {
      const std::string& key = config.varied_keys[v];
      if (config.combine != "product" || key == xs[k] || n_values(v) < 2) continue;
      if (!mover_found) {
        mover_found = true;
        continue;
      }
      others.push_back(key);
    }
    std::string arguments = fmt::format(
        "{} {} --x {} --component {}", shell_quoted((out_dir / "study.csv").string()),
        shell_quoted((out_dir / "variants").string()), shell_quoted(xs[k]), config.plot.component);
    if (!others.empty()) arguments += " --group " + shell_quoted(fmt::format("{}", fmt::join(others, ",")));
    if (decay && k == 0) {
      arguments += " --decay " + shell_quoted((out_dir / "decay.png").string());
      written.push_back((out_dir / "decay.png").string());
    }
    if (trend) {
      arguments +=
          fmt::format(" --y {} --trend {}", shell_quoted(fmt::format("{}", fmt::join(config.plot.y, ","))),
                      shell_quoted(trend_png(k).string()));
      written.push_back(trend_png(k).string());
    }
    io::run_plot_script(io::scripts_directory(PDAMP_SOURCE_DIR) + "/plot_study.py", arguments);
  }
  std::erase_if(written, [](const std::string& png) { return !fs::is_regular_file(png); });
  return written;
}

/// What the study's preparation did.
enum class Preparation { kDoneBefore, kRan, kFailed, kInterrupted };

/// The study's `prepare:` case, run once into `folder` (pdamp prepare); done before when its summary says ok
/// and the case says what the one prepared then said (kept as folder/case.yaml; comments and layout do not
/// count). A preparation interrupted before (its checkpoint in the folder, docs/reliability.md) goes on from
/// its checkpoint when the case is unchanged. A failure prints the reason.
Preparation prepare_packings(const io::StudyConfig& config, const fs::path& folder,
                             const std::string& executable, int threads, bool dry_run, int& stop_signal) {
  const std::string case_text = read_text(config.prepare_file);
  const std::optional<std::string> status = io::summary_status((folder / "summary.json").string());
  const bool finished = status && *status == "ok" && fs::is_regular_file(folder / "case.yaml");
  const bool done = finished && io::same_case_text(read_text(folder / "case.yaml"), case_text);
  auto check_case = [&] {
    std::vector<ChildProcess> check{
        {{executable, "prepare", config.prepare_file, "--check"},
         (fs::temp_directory_path() / fmt::format("pdamp_prepare_check_{}.log", ::getpid())).string()}};
    bool valid = false;
    run_processes(check, 1,
                  [&](std::size_t, const ChildOutcome& outcome) { valid = outcome.exit_code == 0; });
    const std::string log = read_text(check[0].log_file);
    fs::remove(check[0].log_file);
    if (!valid) throw Error(fmt::format("{}: prepare: {}", config.file, last_line(log)));
  };
  if (dry_run) {
    // The packing case is checked; the variants, which read its files, can be checked only once they exist.
    check_case();
    fmt::print("  {:<8} packings of {} into {}\n", done ? "done" : "prepare", config.prepare_file,
               folder.string());
    return done ? Preparation::kDoneBefore : Preparation::kRan;
  }
  if (done) {
    fmt::print(stderr, "pdamp study: skip the preparation (done before, case unchanged): {}\n",
               folder.string());
    return Preparation::kDoneBefore;
  }
  // An edited case that is not valid must not cost the packings prepared before: it is checked first.
  check_case();
  const bool resumable = fs::is_regular_file(folder / io::kCheckpointName) &&
                         fs::is_regular_file(folder / "case.yaml") &&
                         io::same_case_text(read_text(folder / "case.yaml"), case_text);
  if (finished) {
    fmt::print(stderr,
               "pdamp study: {} changed since the packings in {} were prepared: preparing them again, and "
               "running every variant again\n",
               config.prepare_file, folder.string());
  }
  if (!resumable) {
    fs::remove_all(folder);
    fs::create_directories(folder);
    // The case being prepared, so that a preparation interrupted later can go on from its checkpoint.
    io::write_text_file((folder / "case.yaml").string(), case_text);
  }
  ChildProcess prepare;
  prepare.argv = {executable,      "prepare",   config.prepare_file,    "--out",
                  folder.string(), "--threads", std::to_string(threads)};
  if (resumable) {
    prepare.argv.push_back("--resume");
    prepare.append_log = true;
    fmt::print(stderr, "pdamp study: the preparation goes on from its checkpoint in {}\n", folder.string());
  }
  // A deposition at its own stiffness is saved in, or read from, the packing cache, beside the beds the
  // damper runs' own preparations save (docs/prepare.md, "The bed cache").
  if (io::read_packing_case(io::load_yaml_file(config.prepare_file)).params.deposition_differs()) {
    prepare.argv.push_back("--bed-cache");
    prepare.argv.push_back(runs::packing_cache().string());
  }
  prepare.log_file = (folder.parent_path() / "packings.log").string();
  fmt::print(stderr, "pdamp study: preparing the packings of {} (log: {})\n", config.prepare_file,
             prepare.log_file);
  std::vector<ChildProcess> one{prepare};
  bool ok = false, stopped = false;
  const StopSignals signals;  // passed on to the preparation, which checkpoints
  run_processes(
      one, 1,
      [&](std::size_t, const ChildOutcome& outcome) {
        const std::optional<std::string> after = io::summary_status((folder / "summary.json").string());
        ok = outcome.exit_code == 0 && after && *after == "ok";
        stopped = after && *after == "interrupted";
        if (stopped) {
          fmt::print(
              stderr,
              "pdamp study: preparation interrupted after {:.1f} s and checkpointed: run the study again "
              "to go on with it\n",
              outcome.wall_seconds);
        } else {
          fmt::print(stderr, "pdamp study: preparation {} in {:.1f} s\n",
                     ok ? "ok" : "FAILED, see " + prepare.log_file, outcome.wall_seconds);
        }
      },
      [] { return StopSignals::requested(); });
  stop_signal = StopSignals::requested();
  if (stopped) return Preparation::kInterrupted;
  return ok ? Preparation::kRan : Preparation::kFailed;
}

int run_study(const StudyOptions& options) {
  const fs::path out_dir = options.out_dir.empty() ? fs::path("results") / fs::path(options.study_file).stem()
                                                   : fs::path(options.out_dir);
  // The variants' case files name their files relative to their folders (docs/workflow.md, "Paths in
  // records"), so that a study committed with its results goes on from any clone.
  io::StudyConfig config = io::read_study_file(options.study_file, (out_dir / "variants").string());
  // The same variants with absolute file names, for `pdamp check` in a scratch folder.
  io::StudyConfig checked = io::read_study_file(options.study_file);
  if (fs::exists(out_dir) && !fs::is_directory(out_dir))
    throw Error(
        fmt::format("--out {}: a file of that name exists; a study writes a folder", out_dir.string()));
  io::check_output_folder(out_dir, "--out");
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int threads = options.threads > 0 ? options.threads : std::max(1, cores / options.jobs);
  const std::string executable = fs::read_symlink("/proc/self/exe").string();
  // The prepared packings' folder in the variants' values.
  const fs::path prepared = fs::absolute(out_dir / "packings").lexically_normal();
  // As a variant's case names it: from the variant's folder.
  const std::string prepared_name = io::path_in_record(prepared, out_dir / "variants" / "variant");
  auto name_prepared = [](io::StudyConfig& study, const std::string& name) {
    const std::string placeholder = io::kPreparedPlaceholder;
    for (io::StudyVariant& variant : study.variants) {
      for (std::size_t at = variant.case_text.find(placeholder); at != std::string::npos;
           at = variant.case_text.find(placeholder, at + name.size())) {
        variant.case_text.replace(at, placeholder.size(), name);
      }
    }
  };
  name_prepared(config, prepared_name);
  name_prepared(checked, prepared.string());
  // Packings prepared anew invalidate every variant run on the earlier ones, although their case files (which
  // only name the folder) are unchanged.
  bool packings_new = false;
  if (!config.prepare_file.empty()) {
    if (options.dry_run) fmt::print("{}: prepares once before its variants:\n", config.file);
    int stop_signal = 0;
    const Preparation done =
        prepare_packings(config, prepared, executable, threads * options.jobs, options.dry_run, stop_signal);
    if (done == Preparation::kFailed) return kExitRunFailed;
    if (done == Preparation::kInterrupted) return 128 + (stop_signal != 0 ? stop_signal : SIGINT);
    packings_new = done == Preparation::kRan;
  }
  if (!options.dry_run || config.prepare_file.empty()) check_variants(checked, executable, options.jobs);

  const std::size_t n_variants = config.variants.size();
  std::vector<bool> done(n_variants);
  for (std::size_t v = 0; v < n_variants; ++v)
    done[v] = !packings_new && is_done(out_dir / "variants" / config.variants[v].label, config.variants[v]);
  const std::size_t n_done_before = static_cast<std::size_t>(std::count(done.begin(), done.end(), true));

  if (options.dry_run) {
    fmt::print(
        "{}: {} variants of the {} case {}, {} done; would run {} ({} at a time, {} threads each) into {}\n",
        config.file, n_variants, config.base_kind, config.base_file, n_done_before,
        n_variants - n_done_before, options.jobs, threads, out_dir.string());
    for (std::size_t v = 0; v < n_variants; ++v) {
      fmt::print("  {:<8} {}  ({})\n", done[v] ? "done" : "run", config.variants[v].label,
                 describe(config, config.variants[v]));
    }
    return 0;
  }

  fs::create_directories(out_dir / "variants");
  YAML::Node resolved = YAML::Clone(config.resolved);  // its files named from the study's folder
  resolved["base"] = io::path_in_record(config.base_file, out_dir);
  if (!config.prepare_file.empty()) resolved["prepare"] = io::path_in_record(config.prepare_file, out_dir);
  io::write_yaml_file((out_dir / "study.resolved.yaml").string(), resolved);
  std::vector<ChildProcess> runs;
  std::vector<std::size_t> run_variant;  // the variant of each run
  std::vector<std::size_t> resumed;      // variants that go on from their checkpoints
  for (std::size_t v = 0; v < n_variants; ++v) {
    const io::StudyVariant& variant = config.variants[v];
    const fs::path folder = out_dir / "variants" / variant.label;
    if (done[v]) {
      fmt::print(stderr, "pdamp study: skip {} (done before, case unchanged)\n", variant.label);
      continue;
    }
    ChildProcess run;
    // Not --quiet: without a terminal the progress line prints every 10 s, so run.log shows how far a
    // long variant has come (and how its packing is being prepared).
    if (!packings_new && can_resume(folder, variant)) {
      // An interrupted run of the same case goes on from its checkpoint; its log goes on too.
      fmt::print(stderr, "pdamp study: {} goes on from its checkpoint\n", variant.label);
      run.argv = {executable, "run", "--resume", folder.string(), "--threads", std::to_string(threads)};
      run.append_log = true;
      resumed.push_back(v);
    } else {
      // A clean folder: files of an earlier, different or failed run must not mix with the new ones.
      fs::remove_all(folder);
      fs::create_directories(folder);
      io::write_text_file((folder / "case.yaml").string(), variant.case_text);
      run.argv = {executable,      "run",       (folder / "case.yaml").string(), "--out",
                  folder.string(), "--threads", std::to_string(threads)};
    }
    if (!options.plot) run.argv.push_back("--no-plot");
    run.log_file = (folder / "run.log").string();
    runs.push_back(std::move(run));
    run_variant.push_back(v);
  }
  fmt::print(
      stderr,
      "pdamp study: {} variants, {} done before; running {} ({} going on from checkpoints; {} at a time, {} "
      "thread{} each) into {}\n",
      n_variants, n_done_before, runs.size(), resumed.size(), options.jobs, threads, threads == 1 ? "" : "s",
      out_dir.string());

  const auto start = std::chrono::steady_clock::now();
  std::size_t n_finished = 0, n_failed = 0, n_interrupted = 0;
  const StopSignals signals;  // passed on to the running variants, which checkpoint
  run_processes(
      runs, options.jobs,
      [&](std::size_t index, const ChildOutcome& outcome) {
        const std::size_t v = run_variant[index];
        const io::StudyVariant& variant = config.variants[v];
        const fs::path folder = out_dir / "variants" / variant.label;
        const std::optional<std::string> status = io::summary_status((folder / "summary.json").string());
        const bool ok = outcome.exit_code == 0 && status && *status == "ok";
        ++n_finished;
        n_failed += !ok;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double eta = elapsed / n_finished * (runs.size() - n_finished);
        const bool stopped = status && *status == "interrupted";
        n_failed -= stopped;
        n_interrupted += stopped;
        const std::string how = ok ? "ok"
                                : stopped
                                    ? fmt::format("interrupted, checkpointed (exit {})", outcome.exit_code)
                                    : fmt::format("FAILED ({}), see {}",
                                                  outcome.signal ? fmt::format("signal {}", outcome.signal)
                                                                 : fmt::format("exit {}", outcome.exit_code),
                                                  runs[index].log_file);
        fmt::print(stderr, "pdamp study: [{}/{}] {} {} in {:.1f} s{} | ETA {}\n", n_done_before + n_finished,
                   n_variants, variant.label, how, outcome.wall_seconds,
                   n_failed ? fmt::format(" | {} failed", n_failed) : "",
                   io::ProgressLine::format_duration(eta));
      },
      [] { return StopSignals::requested(); });
  if (const int signal = StopSignals::requested(); signal != 0) {
    fmt::print(
        stderr,
        "pdamp study: stopped by {} after {} of {} runs; {} interrupted with checkpoints. Run the same "
        "command again to go on.\n",
        signal_name(signal), n_finished - n_interrupted, runs.size(), n_interrupted);
    return 128 + signal;
  }

  std::vector<io::VariantResult> results;
  std::vector<std::string> failed;
  for (std::size_t v = 0; v < n_variants; ++v) {
    const fs::path folder = out_dir / "variants" / config.variants[v].label;
    results.push_back(io::collect_variant(config, folder.string(), "failed"));
    if (results.back().status != "ok") failed.push_back(config.variants[v].label);
  }
  io::write_text_file((out_dir / "study.csv").string(), io::study_csv(config, results));
  io::write_text_file((out_dir / "study.md").string(), io::study_markdown(config, results, out_dir));
  const std::vector<std::string> plots =
      options.plot ? plot_study(config, results, out_dir) : std::vector<std::string>{};
  if (options.plot && plots.empty())
    fmt::print(stderr, "pdamp study: no plots (no data, or see above); the tables are written\n");

  fmt::print("pdamp study: {} of {} variants ok{}\n", n_variants - failed.size(), n_variants,
             failed.empty() ? "" : fmt::format("; failed: {}", fmt::join(failed, ", ")));
  fmt::print("pdamp study: tables {} and {}{}\n", (out_dir / "study.csv").string(),
             (out_dir / "study.md").string(),
             plots.empty() ? "" : fmt::format("; plots {}", fmt::join(plots, ", ")));
  return failed.empty() ? 0 : kExitRunFailed;
}

}  // namespace

void add_study_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* study = app.add_subcommand(
      "study", "Run a parameter study (kind: study): every variant of a base case, then tables and plots");
  study->add_option("study", options->study_file, "Study file (YAML)")->required()->check(CLI::ExistingFile);
  study->add_option("--out", options->out_dir, "Output folder (default: results/<study name>)");
  study->add_option("--jobs", options->jobs, "Variants run side by side (default 1)")
      ->check(CLI::Range(1, 256));
  study
      ->add_option("--threads", options->threads,
                   "OpenMP threads of each variant (default: the cores divided among the jobs)")
      ->check(CLI::Range(1, 1024));
  study->add_flag("--dry-run", options->dry_run,
                  "Validate, list the variants and what would run; write nothing");
  study->add_flag("!--no-plot", options->plot, "Render no PNG plots (neither the study's nor the variants')");
  study->callback([options, &action] { action = [options] { return run_study(*options); }; });
}

}  // namespace pdamp::app
