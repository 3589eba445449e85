// `pdamp bench dem`: throughput of the powder engine on a jammed packing of the paper's powder (issue 2,
// section 7). It builds the packing (or reuses one), runs fixed-length blocks of steps for each thread count
// and reports the median particle-steps per second. It also writes the packing as a LAMMPS data file and
// input script, so that bench/compare_lammps.sh can run the identical problem in LAMMPS.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "dem/contact_law.hpp"
#include "io/json.hpp"
#include "io/packing_files.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/jammed_box.hpp"

namespace pdamp::app {
namespace {

struct BenchOptions {
  std::size_t particles = 32000;
  int steps = 400;
  int repeats = 5;
  std::vector<int> threads = {1, 2};
  double packing_density = 0.58;
  std::string out_dir = "results/bench_dem";
  bool reuse = true;
  bool reference_kernel = false;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run_bench_dem(const BenchOptions& o) {
  const std::filesystem::path dir(o.out_dir);
  std::filesystem::create_directories(dir);
  const dem::DemParams params = scenario::paper_powder_params();
  scenario::JammedBox box;
  const bool have_packing =
      std::filesystem::exists(dir / "packing.csv") && std::filesystem::exists(dir / "packing_box.yaml");
  if (o.reuse && have_packing) {
    box = io::read_packing(dir.string());
    fmt::print("bench dem: reusing the packing in {}\n", dir.string());
  }
  if (box.particles.size() != o.particles) {
    fmt::print(
        "bench dem: building a jammed packing of {} particles at phi = {} (isotropic compression)...\n",
        o.particles, o.packing_density);
    scenario::JammedBoxParams jp;
    jp.count = o.particles;
    jp.distribution = {1.0e-3, 0.2707, 0.353414e-3, 0.707385e-3};
    jp.packing_density = o.packing_density;
    jp.params = params;
    jp.params.n_threads = *std::max_element(o.threads.begin(), o.threads.end());
    const auto t0 = std::chrono::steady_clock::now();
    box = scenario::make_jammed_box(jp, [](double f) { fmt::print(stderr, "\r  {:5.1f}%", 100.0 * f); });
    fmt::print(stderr, "\n");
    fmt::print("bench dem: packing built in {:.1f} s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    io::write_packing(dir.string(), box);
  }
  io::write_lammps_benchmark(dir.string(), box, params, o.steps * o.repeats);
  fmt::print(
      "bench dem: {} particles, phi = {:.4f}, max overlap = {:.3g} m ({:.2f} % of D50), mean coordination "
      "{:.2f}\n",
      box.particles.size(), box.packing_density, box.max_overlap, 100.0 * box.max_overlap / 1e-3,
      box.mean_coordination);

  io::JsonObject results;
  results.set("n_particles", box.particles.size()).set("packing_density", box.packing_density);
  results.set("steps_per_block", o.steps).set("blocks", o.repeats);
  for (int threads : o.threads) {
    dem::DemParams run_params = params;
    run_params.n_threads = threads;
    dem::ParticleStore store;
    for (const auto& p : box.particles) store.add(p, params.density);
    dem::DemSystem system(run_params, std::move(store), scenario::box_walls(box.lo, box.hi));
    system.use_batch_kernel(!o.reference_kernel);
    for (int s = 0; s < 50; ++s) system.step();
    std::vector<double> rates;
    for (int r = 0; r < o.repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int s = 0; s < o.steps; ++s) system.step();
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rates.push_back(static_cast<double>(o.steps) * static_cast<double>(box.particles.size()) / seconds);
    }
    const double rate = median(rates);
    fmt::print(
        "bench dem: {} kernel, threads {}: {:.4g} particle-steps/s (median of {} blocks of {} steps; min "
        "{:.4g}, max {:.4g}); "
        "{} neighbour pairs, {} contacts, {} list builds\n",
        o.reference_kernel ? "reference" : "batch", threads, rate, o.repeats, o.steps,
        *std::min_element(rates.begin(), rates.end()), *std::max_element(rates.begin(), rates.end()),
        system.n_neighbour_pairs(), system.n_touching_contacts(), system.n_list_builds());
    results.set(fmt::format("particle_steps_per_second_{}_threads", threads), rate);
  }
  io::write_text_file((dir / "bench_dem.json").string(), results.dump());
  fmt::print("bench dem: results in {}\n", (dir / "bench_dem.json").string());
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, Action& action) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  auto options = std::make_shared<BenchOptions>();
  CLI::App* dem_bench =
      bench->add_subcommand("dem", "Powder-engine throughput on a jammed packing (paper's powder)");
  dem_bench->add_option("--particles", options->particles, "Number of particles")
      ->check(CLI::Range(10, 100000000));
  dem_bench->add_option("--steps", options->steps, "Steps per timed block")->check(CLI::Range(1, 1000000));
  dem_bench->add_option("--repeats", options->repeats, "Timed blocks (the median is reported)")
      ->check(CLI::Range(1, 1000));
  dem_bench->add_option("--threads", options->threads, "Thread counts to measure")->delimiter(',');
  dem_bench->add_option("--phi", options->packing_density, "Packing density of the jammed box")
      ->check(CLI::Range(0.1, 0.7));
  dem_bench->add_option("--out", options->out_dir, "Folder for the packing, LAMMPS input and results");
  dem_bench->add_flag("!--rebuild", options->reuse, "Build a new packing even if the folder holds one");
  dem_bench->add_flag("--reference-kernel", options->reference_kernel,
                      "Use the scalar reference contact kernel instead of the SIMD batch kernel");
  dem_bench->callback([options, &action] { action = [options] { return run_bench_dem(*options); }; });
}

}  // namespace pdamp::app
