// `pdamp analyze monitor.csv`: damping ratios, frequency and per-cycle damping of a free decay (docs/model.md
// section 6), and `pdamp analytic`: the first-order friction models. Both print JSON on stdout.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>

#include "analysis/analytic.hpp"
#include "analysis/damping.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "io/config_reader.hpp"
#include "io/csv_reader.hpp"
#include "io/damping_json.hpp"
#include "io/json.hpp"

namespace pdamp::app {
namespace {

struct AnalyzeOptions {
  std::string monitor;
  std::string component = "ux";
  double from = analysis::kNotAvailable;
  double equilibrium = analysis::kNotAvailable;
  double noise_floor = analysis::DecayOptions{}.amplitude_floor_fraction;
  std::string empty;
  bool partial = false;
};

/// The release time of a run: the latest time at which a load curve of its config.resolved.yaml (beside the
/// monitor file) steps to zero and stays there. None when there is no such file or no load is released.
std::optional<double> release_time_beside(const std::filesystem::path& monitor) {
  const std::filesystem::path config = monitor.parent_path() / "config.resolved.yaml";
  if (!std::filesystem::exists(config)) return std::nullopt;
  const YAML::Node root = io::load_yaml_file(config.string());
  std::optional<double> release;
  try {
    // Runs of this version write the release time; older files only their load curves.
    const YAML::Node derived = root["derived"];
    if (derived && derived["release_time"] && derived["release_time"].as<double>() > 0.0)
      return derived["release_time"].as<double>();
    for (const YAML::Node& loads :
         {root["loads"], root["structure"] ? root["structure"]["loads"] : YAML::Node()}) {
      if (!loads || !loads.IsSequence()) continue;
      for (const YAML::Node& load : loads) {
        const YAML::Node curve = load["curve"];
        if (!curve || !curve.IsSequence() || curve.size() < 2) continue;
        std::optional<double> off;  // start of the final run of zero factors after a non-zero one
        for (std::size_t k = 1; k < curve.size(); ++k) {
          const double factor = curve[k][1].as<double>(), previous = curve[k - 1][1].as<double>();
          if (factor != 0.0) {
            off.reset();
          } else if (previous != 0.0) {
            off = curve[k][0].as<double>();
          }
        }
        if (off && (!release || *off > *release)) release = off;
      }
    }
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}: load curves: {}", config.string(), e.what()));
  }
  return release;
}

struct Monitor {
  std::vector<double> t, x;
  double start = analysis::kNotAvailable;
  std::string start_from;
};

/// Reads the time and the chosen column, and settles where the analysis starts: --from, else the release
/// time of the run, else the first sample.
Monitor read_monitor(const std::string& file, const std::string& component, double from) {
  const io::CsvTable table = io::read_csv_table(file);
  Monitor m;
  m.t = table.column("t");
  m.x = table.column(component);
  PDAMP_REQUIRE(m.t.size() >= 3, "{}: {} samples, at least 3 needed", file, m.t.size());
  if (std::isfinite(from)) {
    PDAMP_REQUIRE(from < m.t.back(), "--from: {} s is not before the last sample of {} (t = {:.9g} s)", from,
                  file, m.t.back());
    m.start = from;
    m.start_from = "--from";
  } else if (const std::optional<double> release = release_time_beside(file)) {
    PDAMP_REQUIRE(
        *release < m.t.back(),
        "{}: the release at {} s (config.resolved.yaml) is not before the last sample (t = {:.9g} s)", file,
        *release, m.t.back());
    m.start = *release;
    m.start_from = "release in config.resolved.yaml";
  } else {
    m.start = m.t.front();
    m.start_from = "first sample";
  }
  return m;
}

analysis::DampingResult analyse_monitor(const std::string& file, const AnalyzeOptions& o, const Monitor& m) {
  analysis::DecayOptions options;
  options.amplitude_floor_fraction = o.noise_floor;
  options.start_time = m.start;
  if (std::isfinite(o.equilibrium)) {
    options.equilibrium_method = analysis::EquilibriumMethod::kGiven;
    options.equilibrium = o.equilibrium;
  }
  try {
    return analysis::analyse_decay(m.t, m.x, options);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}: {}", file, o.component, e.what()));
  }
}

int analyze(const AnalyzeOptions& o) {
  const Monitor monitor = read_monitor(o.monitor, o.component, o.from);
  analysis::DampingResult result = analyse_monitor(o.monitor, o, monitor);
  if (monitor.start_from == "first sample") {
    result.notes.push_back(
        "start: no release time found (no load curve in a config.resolved.yaml beside the file); analysed "
        "from "
        "the first sample, pass --from to start at the release");
  }
  PDAMP_REQUIRE(
      o.partial || result.n_minima >= 6,
      "{}: {}: {} local minima after t = {:.9g} s, zeta_bar_5 needs 6 (run longer, or --partial to print "
      "what is available)",
      o.monitor, o.component, result.n_minima, result.start_time);

  io::JsonObject out;
  out.set("monitor", o.monitor).set("component", o.component).set("start_from", monitor.start_from);
  io::add_damping_json(out, result);
  if (!o.empty.empty()) {
    const Monitor empty = read_monitor(o.empty, o.component, o.from);
    const analysis::DampingResult empty_result = analyse_monitor(o.empty, o, empty);
    PDAMP_REQUIRE(std::isfinite(empty_result.frequency_hz), "{}: {}: no frequency: {}", o.empty, o.component,
                  fmt::join(empty_result.notes, "; "));
    PDAMP_REQUIRE(std::isfinite(result.frequency_hz), "{}: {}: no frequency: {}", o.monitor, o.component,
                  fmt::join(result.notes, "; "));
    out.set("empty_monitor", o.empty);
    io::add_frequency_shift_json(out,
                                 analysis::frequency_shift(result.frequency_hz, empty_result.frequency_hz));
  }
  fmt::print("{}", out.dump());
  return 0;
}

struct AnalyticOptions {
  std::string model;
  double friction = 0.0, normal_force = 0.0, length = 0.0, width = analysis::kNotAvailable, angle = 0.0;
  double strain_energy = analysis::kNotAvailable;
};

/// Checks the options before the models see them, so that messages name the option.
void validate(const AnalyticOptions& o) {
  PDAMP_REQUIRE(std::isfinite(o.friction) && o.friction >= 0.0, "--mu: {}, must be >= 0", o.friction);
  PDAMP_REQUIRE(std::isfinite(o.normal_force) && o.normal_force >= 0.0, "--normal-force: {} N, must be >= 0",
                o.normal_force);
  PDAMP_REQUIRE(std::isfinite(o.length) && o.length > 0.0, "--length: {} m, must be > 0", o.length);
  PDAMP_REQUIRE(std::isfinite(o.angle) && o.angle >= 0.0 && o.angle < 0.5 * std::numbers::pi,
                "--phi: {} rad, must be in [0, pi/2)", o.angle);
  if (o.model == "shear") {
    PDAMP_REQUIRE(std::isnan(o.width), "--width: {} m, the shear model does not use the width", o.width);
  } else {
    PDAMP_REQUIRE(!std::isnan(o.width), "--width: required by the bending model");
    PDAMP_REQUIRE(std::isfinite(o.width) && o.width > 0.0, "--width: {} m, must be > 0", o.width);
  }
  PDAMP_REQUIRE(std::isnan(o.strain_energy) || (std::isfinite(o.strain_energy) && o.strain_energy > 0.0),
                "--strain-energy: {} J, must be > 0", o.strain_energy);
}

int analytic(const AnalyticOptions& o) {
  validate(o);
  io::JsonObject out;
  out.set("model", o.model)
      .set("mu", o.friction)
      .set("normal_force_n", o.normal_force)
      .set("length_m", o.length);
  double work = 0.0;
  if (o.model == "shear") {
    const analysis::ShearInput input{o.friction, o.normal_force, o.length, o.angle};
    out.set("phi_rad", o.angle);
    work = analysis::shear_dissipated_work(input);
  } else {
    const analysis::BendingInput input{o.friction, o.normal_force, o.width, o.length, o.angle};
    out.set("width_m", o.width)
        .set("phi_rad", o.angle)
        .set("corner_displacement_m", analysis::bending_corner_displacement(input))
        .set("field_factor_per_m", analysis::bending_field_factor(input));
    work = analysis::bending_dissipated_work(input);
  }
  const double per_cycle = analysis::work_per_cycle(work);
  out.set("dissipated_work_j", work).set("dissipated_work_per_cycle_j", per_cycle);
  if (!std::isnan(o.strain_energy)) {
    out.set("strain_energy_j", o.strain_energy)
        .set("zeta", analysis::equivalent_damping_ratio(per_cycle, o.strain_energy));
  }
  fmt::print("{}", out.dump());
  return 0;
}

}  // namespace

void add_analyze_commands(CLI::App& app, Action& action) {
  auto a = std::make_shared<AnalyzeOptions>();
  CLI::App* analyze_cmd = app.add_subcommand(
      "analyze",
      "Damping of a free decay in a monitor.csv: zeta_1, zeta_2, zeta_bar_5, frequency, zeta(A) (JSON)");
  analyze_cmd->add_option("monitor", a->monitor, "Time series with a header, e.g. monitor.csv (t,ux,uy,uz)")
      ->required();
  analyze_cmd->add_option("--component", a->component, "Column to analyse (default: ux)");
  analyze_cmd->add_option(
      "--from", a->from,
      "Start time [s] (default: the release time in config.resolved.yaml beside the file, "
      "else the first sample)");
  analyze_cmd->add_option("--empty", a->empty,
                          "monitor.csv of the empty structure: adds its frequency and the frequency shift");
  analyze_cmd->add_option("--equilibrium", a->equilibrium,
                          "Equilibrium position [m] (default: fitted to the decay of the extrema)");
  analyze_cmd->add_flag("--partial", a->partial, "Print null for what needs more minima instead of failing");
  analyze_cmd
      ->add_option("--noise-floor", a->noise_floor,
                   "Amplitudes below this fraction of the first are noise: the analysis stops there (default "
                   "0.003; 0: no floor; docs/analysis.md)")
      ->check(CLI::Range(0.0, 0.999));
  analyze_cmd->callback([a, &action] { action = [a] { return analyze(*a); }; });

  auto m = std::make_shared<AnalyticOptions>();
  CLI::App* analytic_cmd = app.add_subcommand(
      "analytic",
      "First-order friction work of the powder (docs/model.md section 6) and its damping ratio (JSON)");
  analytic_cmd
      ->add_option("--model", m->model, "shear: W = l mu F_N,y tan(phi); bending: W = (f b l / 8) mu F_N,x")
      ->required()
      ->check(CLI::IsMember({"shear", "bending"}));
  analytic_cmd->add_option("--mu", m->friction, "Coefficient of friction between particles")->required();
  analytic_cmd
      ->add_option("--normal-force", m->normal_force, "Wall normal force [N]: F_N,y (shear), F_N,x (bending)")
      ->required();
  analytic_cmd->add_option("--length", m->length, "Box length l [m]")->required();
  analytic_cmd->add_option("--width", m->width, "Box width b [m] (bending only)");
  analytic_cmd->add_option("--phi", m->angle, "Shear or bending angle phi [rad]")->required();
  analytic_cmd->add_option("--strain-energy", m->strain_energy,
                           "Peak strain energy U of the cycle [J]: adds zeta = 4 W / (4 pi U)");
  analytic_cmd->callback([m, &action] { action = [m] { return analytic(*m); }; });
}

}  // namespace pdamp::app
