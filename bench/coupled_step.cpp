// Cost of the coupled step on the paper's beam (docs/model.md section 5: 20 x 20 x 132 mm, 18 x 18 x 110 mm
// cavity, h = 1 mm, dt = 2.5 us) filled with a packing, against its parts measured in the same run:
//   A: the powder alone, in the cavity's six walls as DEM plane walls (DemSystem::step);
//   B: the empty structure alone under the same load (StructuralDynamics::advance);
//   C: the coupled step (CoupledSystem::step), Taylor predictor, epsilon 1e-3, with `substeps` powder steps
//   per
//      structural step (multi-rate; times are then per powder step, the coupled step's / substeps).
// The three run in interleaved rounds (so that the shared machine's noise hits them alike), each starting
// with the paper's load ramp; the overhead is median(C) - median(A) - median(B).
//
// Usage: bench_coupled_step PACKING.csv|jammed:PHI [rounds=5] [steps_per_round=20] [threads=2] [substeps=1]
// Environment: PDAMP_D50_MM scales the powder (D50 in mm, default 1: k_N and dt scale with it, docs/model.md
// section 5); PDAMP_MESH_MM sets the element size (default 1; above 1 mm the walls are one element thick);
// PDAMP_WRITE_PACKING=FILE keeps a jammed packing as a CSV; PDAMP_JAM_FRICTION sets the friction while a
// jammed packing is compressed (default the powder's 0.4; a cavity only 9 D50 wide, D50 2 mm, jams with it
// below 0.58, and the walls then push the particles 0.47 mm into each other: give 0.15, the protocol's).
// PACKING.csv: x,y,z,r (m) relative to the packing box's lower corner (pdamp prepare), put at the cavity's.
// jammed:PHI: the paper's powder (D50 1 mm) at packing density PHI, made here by isotropic compression
// without gravity: a loose lattice in a box similar to the cavity, whose six walls move onto the cavity's in
// 30 ms, then 10 ms of rest (like the DEM benchmark's jammed box); about 32,000 particles at PHI = 0.58.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "coupling/coupled_system.hpp"
#include "dem/dem_system.hpp"
#include "fem/dynamics.hpp"
#include "fem/mesh.hpp"
#include "fem/structure.hpp"
#include "io/dem_config.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/jammed_box.hpp"
#include "scenario/packing_preparation.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

template <typename F>
void time_steps(int n, std::vector<double>& out, F&& step) {
  for (int k = 0; k < n; ++k) {
    const auto t0 = Clock::now();
    step();
    out.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
}

/// The paper's powder at packing density phi in the box [0, size], compressed isotropically (see the header).
/// The paper's powder scaled to D50 `size_scale` mm (docs/model.md section 5): r_min, r_max, k_N and dt scale
/// with the size, so that relative overlaps and the steps per contact stay.
pdamp::dem::DemParams scaled_powder_params(double size_scale) {
  pdamp::dem::DemParams dp = pdamp::scenario::paper_powder_params();
  dp.law.normal_stiffness *= size_scale;
  dp.law.tangential_stiffness *= size_scale;
  dp.dt *= size_scale;
  dp.skin *= size_scale;
  return dp;
}

std::vector<pdamp::dem::ParticleInit> jammed_cavity_packing(double phi, pdamp::Vec3 size, int threads,
                                                            double size_scale) {
  using namespace pdamp;
  dem::SizeDistribution dist{1.0e-3 * size_scale, 0.2707, 0.353414e-3 * size_scale, 0.707385e-3 * size_scale};
  const std::vector<double> radii = scenario::radii_for_volume(dist, 1, phi * size.x * size.y * size.z);
  // A lattice of pitch 2 r_max in a box of the cavity's proportions holding every particle.
  const double pitch = 2.0 * dist.r_max;
  double scale =
      std::cbrt(static_cast<double>(radii.size()) * pitch * pitch * pitch / (size.x * size.y * size.z));
  std::vector<dem::ParticleInit> particles;
  for (;; scale *= 1.02) {
    const int nx = static_cast<int>(scale * size.x / pitch), ny = static_cast<int>(scale * size.y / pitch),
              nz = static_cast<int>(scale * size.z / pitch);
    if (static_cast<std::size_t>(nx) * ny * nz < radii.size()) continue;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> jitter(-0.05, 0.05);
    for (std::size_t k = 0; k < radii.size(); ++k) {
      const std::size_t i = k % nx, j = (k / nx) % ny, l = k / (static_cast<std::size_t>(nx) * ny);
      dem::ParticleInit p;
      p.id = k;
      p.radius = radii[k];
      p.position = Vec3{(i + 0.5) * pitch, (j + 0.5) * pitch, (l + 0.5) * pitch};
      p.velocity = {jitter(rng), jitter(rng), jitter(rng)};
      particles.push_back(p);
    }
    break;
  }
  Vec3 hi0{};
  for (const auto& p : particles)
    for (int c = 0; c < 3; ++c) hi0[c] = std::max(hi0[c], p.position[c] + 0.5 * pitch);
  const Vec3 lo0{0, 0, 0};
  const Vec3 centre = 0.5 * (lo0 + hi0);
  const Vec3 lo = centre - 0.5 * size, hi = centre + 0.5 * size;
  std::vector<dem::PlaneWall> walls = scenario::box_walls(lo0, hi0);
  for (dem::PlaneWall& w : walls) {
    const Vec3 target = dot(w.normal, Vec3{1, 1, 1}) > 0 ? lo : hi;
    w.motion.kind = dem::WallMotion::Kind::displacement_table;
    w.motion.times = {0.0, 0.03};
    w.motion.displacements = {Vec3{}, dot(target - w.point, w.normal) * w.normal};
  }
  dem::DemParams dp = scaled_powder_params(size_scale);
  dp.gravity = {};  // compressed without gravity
  // PDAMP_JAM_FRICTION: the friction while compressing (default the powder's 0.4).
  if (const char* mu = std::getenv("PDAMP_JAM_FRICTION")) dp.law.friction = std::atof(mu);
  dp.n_threads = threads;
  dem::ParticleStore store;
  for (const auto& p : particles) store.add(p, dp.density);
  dem::DemSystem system(dp, std::move(store), walls);
  const auto t0 = Clock::now();
  // 30 ms of compression and 10 ms of rest, in steps of the scaled dt.
  const int n_compress = static_cast<int>(std::lround(0.04 / dp.dt));
  for (int k = 0; k < n_compress; ++k) system.step();
  std::vector<dem::ParticleInit> out;
  for (dem::Index i = 0; i < system.particles().size(); ++i) {
    dem::ParticleInit p;
    p.id = system.particles().id[i];
    p.radius = system.particles().radius[i];
    p.position = system.particles().position[i] - lo;
    out.push_back(p);  // at rest
  }
  fmt::print("jammed packing: {} particles at phi {:.4f} in {:.0f} s, largest overlap {:.3g} m\n", out.size(),
             phi, std::chrono::duration<double>(Clock::now() - t0).count(), system.max_overlap());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pdamp;
  if (argc < 2) {
    fmt::print(stderr,
               "usage: bench_coupled_step PACKING.csv|jammed:PHI [rounds=5] [steps_per_round=20] [threads=2] "
               "[substeps=1]\n");
    return 2;
  }
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 5;
  const int per_round = argc > 3 ? std::atoi(argv[3]) : 20;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 2;
  const int substeps = argc > 5 ? std::atoi(argv[5]) : 1;
  omp_set_num_threads(threads);
  try {
    // PDAMP_MESH_MM: the element size in mm (default 1). The 1 mm wall cannot be meshed coarser, so above 1
    // mm the side walls are one element thick and the cavity narrower (2 mm: 16 x 16 x 110 mm).
    const double h = (std::getenv("PDAMP_MESH_MM") ? std::atof(std::getenv("PDAMP_MESH_MM")) : 1.0) * 1e-3;
    const double wall = std::max(0.001, h);
    const Vec3 cavity_lo{wall, wall, 0.002}, cavity_hi{0.020 - wall, 0.020 - wall, 0.112};
    fem::BoxMeshParams mesh_params;
    mesh_params.element_size = h;
    mesh_params.cavities = {fem::BoxCavity{cavity_lo, cavity_hi - cavity_lo}};
    const std::string source = argv[1];
    std::vector<dem::ParticleInit> particles;
    // D50 in mm through PDAMP_D50_MM (default 1): the powder, k_N and dt scaled with it.
    const double size_scale = std::getenv("PDAMP_D50_MM") ? std::atof(std::getenv("PDAMP_D50_MM")) : 1.0;
    if (source.rfind("jammed:", 0) == 0) {
      particles =
          jammed_cavity_packing(std::atof(source.c_str() + 7), cavity_hi - cavity_lo, threads, size_scale);
      // PDAMP_WRITE_PACKING=FILE keeps the packing, as a CSV that `packing: {file: FILE}` reads.
      if (const char* path = std::getenv("PDAMP_WRITE_PACKING")) {
        std::FILE* f = std::fopen(path, "w");
        if (f == nullptr) throw Error(fmt::format("cannot write {}", path));
        fmt::print(f, "id,x,y,z,r\n");
        for (const auto& p : particles)
          fmt::print(f, "{},{:.17g},{:.17g},{:.17g},{:.17g}\n", p.id, p.position.x, p.position.y,
                     p.position.z, p.radius);
        std::fclose(f);
      }
    } else {
      particles = io::read_particle_csv(source);
    }
    double r_min = 1.0, phi = 0.0;
    for (auto& p : particles) {
      p.position += cavity_lo;
      r_min = std::min(r_min, p.radius);
      phi += 4.0 / 3.0 * M_PI * p.radius * p.radius * p.radius;
    }
    phi /= (cavity_hi.x - cavity_lo.x) * (cavity_hi.y - cavity_lo.y) * (cavity_hi.z - cavity_lo.z);

    dem::DemParams dp = scaled_powder_params(size_scale);
    dp.skin = 0.2 * r_min;
    dp.n_threads = threads;
    auto store = [&] {
      dem::ParticleStore s;
      for (const auto& p : particles) s.add(p, dp.density);
      return s;
    };

    fem::StructureParams sp = fem::paper_beam_params();
    sp.gravity = {0, 0, -9.81};
    const fem::StructuralModel model(fem::make_box_mesh(mesh_params), sp);
    fem::DynamicsParams dyn;
    dyn.dt = dp.dt;

    // A: powder alone.
    dem::DemSystem powder_alone(dp, store(), scenario::box_walls(cavity_lo, cavity_hi));
    // B: structure alone.
    fem::StructuralDynamics structure_alone(model, dyn);
    // C: coupled.
    fem::DynamicsParams dyn_c = dyn;
    dyn_c.dt = substeps * dp.dt;
    fem::StructuralDynamics structure(model, dyn_c);
    dem::DemSystem powder(dp, store(), {});
    coupling::CouplingParams cp;
    cp.substeps = substeps;
    coupling::CoupledSystem coupled(
        powder, structure, coupling::make_interface(model.mesh(), model.mesh().face_set("cavity")), cp);
    fmt::print("paper beam: {} free DOFs, {} interface DOFs; {} particles, phi {:.4f}; {} threads\n",
               model.n_free_dofs(), coupled.faces().surface().n_dofs(), particles.size(), phi, threads);

    std::vector<double> a, b, c;
    for (int k = 0; k < 10; ++k) {  // warm-up
      powder_alone.step();
      structure_alone.advance();
      coupled.step();
    }
    coupled.reset_statistics();
    structure.reset_statistics();
    for (int r = 0; r < rounds; ++r) {
      time_steps(per_round, a, [&] { powder_alone.step(); });
      time_steps(per_round, b, [&] { structure_alone.advance(); });
      time_steps(std::max(1, per_round / substeps), c, [&] { coupled.step(); });
    }
    const double ma = median(a), mb = median(b), mc = median(c) / substeps;
    const coupling::CouplingStatistics& s = coupled.statistics();
    const double n = static_cast<double>(s.n_steps) * substeps;  // powder steps
    fmt::print(
        "median ms per step over {} steps each: powder alone {:.2f}, structure alone {:.2f}, sum {:.2f}; "
        "coupled {:.2f}\n",
        a.size(), 1e3 * ma, 1e3 * mb, 1e3 * (ma + mb), 1e3 * mc);
    fmt::print("overhead of the coupled step: {:.2f} ms ({:+.1f} % of the sum); coupled / sum = {:.3f}\n",
               1e3 * (mc - ma - mb), 100.0 * (mc - ma - mb) / (ma + mb), mc / (ma + mb));
    fmt::print(
        "coupled, {} powder steps per structural step; per structural step {:.3f} coupling iterations, "
        "{:.3f} "
        "Newton iterations; per powder step: particles {:.2f} ms, faces {:.2f} ms, structure {:.2f} ms "
        "(internal force {:.2f}, solve {:.2f}), restore {:.2f} ms; {} face contacts at the end, {} near-wall "
        "particles\n",
        substeps, s.mean_iterations(), structure.statistics().n_iterations / static_cast<double>(s.n_steps),
        1e3 * s.particle_seconds / n, 1e3 * s.face_seconds / n, 1e3 * s.structure_seconds / n,
        1e3 * structure.statistics().internal_force_seconds / n,
        1e3 * structure.statistics().solve_seconds / n, 1e3 * s.restore_seconds / n,
        coupled.faces().n_touching(), coupled.faces().near_wall_particles().size());
    const coupling::FaceContactTimings& ft = coupled.faces().timings();
    fmt::print(
        "faces, per powder step: list builds {:.3f} ms ({} builds, engine {}), geometry {:.3f} ms, contacts "
        "{:.3f} ms, reduction {:.3f} ms; {} candidate faces\n",
        1e3 * ft.list_seconds / n, coupled.faces().n_list_builds(), powder.n_list_builds(),
        1e3 * ft.geometry_seconds / n, 1e3 * ft.contact_seconds / n, 1e3 * ft.reduction_seconds / n,
        coupled.faces().n_candidates());
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_coupled_step: {}\n", e.what());
    return 1;
  }
  return 0;
}
