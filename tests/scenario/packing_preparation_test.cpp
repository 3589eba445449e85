// Packing preparation (docs/model.md section 5, step 1; docs/prepare.md): the volume of spheres cut by planes
// against closed forms, the particle count that meets a target volume, and end to end on a small cavity of
// large particles: the target packing density is met, every particle lies inside the box, and targets out of
// reach fail with a message that says why.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include <unistd.h>

#include "core/communicator.hpp"
#include "core/error.hpp"
#include "dem/contact_law.hpp"
#include "scenario/bed_cache.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/packing_preparation.hpp"

namespace {

using namespace pdamp;
using scenario::sphere_volume_in_box;
using scenario::sphere_volume_in_slab;

constexpr double kPi = std::numbers::pi;

double cap(double r, double h) {
  return kPi * h * h * (3.0 * r - h) / 3.0;
}

TEST(SphereVolume, SlabIntegralMatchesSphereHalfAndCapFormulas) {
  const double r = 0.7e-3, z = 2.0e-3;
  const double whole = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(sphere_volume_in_slab(z, r, -1.0, 1.0), whole, 1e-15 * whole);
  EXPECT_NEAR(sphere_volume_in_slab(z, r, z, 1.0), 0.5 * whole, 1e-12 * whole);
  const double h = 0.2e-3;  // a cap of height h above the plane z + r - h
  EXPECT_NEAR(sphere_volume_in_slab(z, r, z + r - h, 1.0), cap(r, h), 1e-12 * whole);
  EXPECT_NEAR(sphere_volume_in_slab(z, r, 0.0, z + r - h), whole - cap(r, h), 1e-12 * whole);
  EXPECT_EQ(sphere_volume_in_slab(z, r, z + r, 1.0), 0.0);
  // Slices add up to the sphere.
  double sum = 0.0;
  for (int k = 0; k < 7; ++k)
    sum += sphere_volume_in_slab(z, r, z - r + k * (2 * r / 7), z - r + (k + 1) * (2 * r / 7));
  EXPECT_NEAR(sum, whole, 1e-12 * whole);
}

TEST(SphereVolume, BoxRemovesTheCapsBeyondItsFaces) {
  const double r = 1.0e-3, whole = 4.0 / 3.0 * kPi * r * r * r;
  const Vec3 lo{0, 0, 0}, hi{0.01, 0.01, 0.01};
  EXPECT_NEAR(sphere_volume_in_box({0.005, 0.005, 0.005}, r, lo, hi), whole, 1e-15);
  // Overlapping one face by 20 um, then two faces at an edge (the caps do not intersect).
  const double d = 20e-6;
  EXPECT_NEAR(sphere_volume_in_box({r - d, 0.005, 0.005}, r, lo, hi), whole - cap(r, d), 1e-12 * whole);
  EXPECT_NEAR(sphere_volume_in_box({r - d, 0.005, 0.01 - r + d}, r, lo, hi), whole - 2.0 * cap(r, d),
              1e-12 * whole);
  EXPECT_EQ(sphere_volume_in_box({-2 * r, 0.005, 0.005}, r, lo, hi), 0.0);
}

TEST(BedSurface, HeightIsTheMeanOfTheColumnsHighestTops) {
  // A 2 x 2 mm cross-section in 1 mm columns: tops at 1, 2, 3 and 4 mm (one column holds two spheres).
  const std::vector<Vec3> x = {{0.5e-3, 0.5e-3, 0.5e-3},
                               {1.5e-3, 0.5e-3, 1.5e-3},
                               {0.5e-3, 1.5e-3, 2.5e-3},
                               {1.5e-3, 1.5e-3, 3.5e-3},
                               {1.5e-3, 1.5e-3, 0.5e-3}};
  const std::vector<double> r(5, 0.5e-3);
  EXPECT_NEAR(scenario::bed_surface_height(x, r, 2e-3, 2e-3, 1e-3), 2.5e-3, 1e-15);
}

TEST(RadiiForVolume, VolumesAddUpToTheTargetWithinTheCutOffs) {
  const dem::SizeDistribution d{1.0e-3, 0.2707, 0.353414e-3, 0.707385e-3};
  for (double target : {1.0e-7, 3.3e-7, 2.0e-5}) {
    const std::vector<double> radii = scenario::radii_for_volume(d, 7, target);
    double volume = 0.0;
    for (double r : radii) {
      volume += 4.0 / 3.0 * kPi * r * r * r;
      EXPECT_GE(r, d.r_min);
      EXPECT_LE(r, d.r_max);
    }
    EXPECT_NEAR(volume, target, 1e-12 * target);
  }
  // 2e-5 m^3 of the paper's powder: the truncated distribution's mean volume is about 0.60 mm^3.
  EXPECT_NEAR(static_cast<double>(scenario::radii_for_volume(d, 7, 2.0e-5).size()), 2.0e-5 / 0.604e-9, 500.0);
  // Monodisperse: the nearest whole count.
  const dem::SizeDistribution mono{1.0e-3, 0.0, 0.5e-3, 0.5e-3};
  const double v = 4.0 / 3.0 * kPi * 0.125e-9;
  EXPECT_EQ(scenario::radii_for_volume(mono, 1, 10.4 * v).size(), 10u);
  EXPECT_EQ(scenario::radii_for_volume(mono, 1, 10.6 * v).size(), 11u);
}

TEST(CompressionMotion, PlateReachesTheCavityLengthAtRestWithoutExceedingItsSpeed) {
  // Plate at 0.3 m, bed top at 0.12 m, cavity 0.11 m, 0.05 m/s, 20 ms deceleration: 0.2 s at full speed, then
  // 0.5 mm of linear ramp-down.
  const double t0 = 0.4, dt = 1e-6, v = 0.05, t_dec = 0.02;
  const dem::WallMotion m = scenario::compression_motion(t0, dt, 0.3, 0.12, 0.11, v, t_dec);
  EXPECT_EQ(m.displacement(t0), Vec3{});
  EXPECT_NEAR(m.displacement(t0 + dt).z, 0.12 - 0.3, 1e-15) << "the jump to just above the bed";
  const double t_end = t0 + dt + (0.01 - 0.5 * v * t_dec) / v + t_dec;
  EXPECT_NEAR(m.times.back(), t_end, 1e-12);
  EXPECT_EQ(m.displacement(t_end + 1.0).z, 0.11 - 0.3) << "held exactly at the cavity's length";
  // The speed, by finite differences after the jump: v until the ramp, then falling linearly to zero.
  const double h = 1e-4;
  for (double t = t0 + 2 * dt; t + h <= t_end; t += h) {
    const double speed = (m.displacement(t).z - m.displacement(t + h).z) / h;
    EXPECT_LE(speed, v * (1 + 1e-9)) << "t = " << t;
    const double ramp_left = t_end - (t + 0.5 * h);
    if (ramp_left < t_dec) {
      EXPECT_NEAR(speed, v * ramp_left / t_dec, 0.06 * v) << "t = " << t;
    }
  }
  // A short travel: the whole of it is the ramp, from v down.
  const dem::WallMotion short_travel = scenario::compression_motion(0.0, dt, 0.3, 0.1102, 0.11, v, t_dec);
  EXPECT_NEAR(short_travel.times.back(), dt + 2 * 0.0002 / v, 1e-12);
  EXPECT_EQ(short_travel.displacements.back().z, 0.11 - 0.3);
}

/// A small, fast case: the paper's powder scaled to D50 = 2 mm (k_N and dt scale with it) in a 14 x 14 x 28
/// mm cavity, about 900 particles in the bed. A cavity much shorter than 20 particles would be too short for
/// the protocol: closing the cut at the top of the box turns a bulk layer into a wall layer, which densifies
/// the rest by about (bulk - wall layer density) r / L (docs/prepare.md).
scenario::PackingParams small_case(double phi, double preparation_friction = 0.4) {
  scenario::PackingParams p;
  const double s = 2.0;
  p.distribution = {1.0e-3 * s, 0.2707, 0.353414e-3 * s, 0.707385e-3 * s};
  p.params.density = 8000.0;
  p.params.law.normal_stiffness =
      dem::stiffness_from_penetration_rule(0.055, 0.3464, p.distribution.r_max, 8000.0, 0.0);
  p.params.law.tangential_stiffness =
      dem::tangential_stiffness_from_poisson(p.params.law.normal_stiffness, 0.27);
  p.params.law.damping_factor = dem::damping_factor_from_restitution(0.4);
  p.params.law.friction = preparation_friction;
  p.params.dt = scenario::default_time_step(p.params.law, 8000.0, p.distribution.r_min);
  p.params.skin = 0.2 * p.distribution.r_min;
  p.params.n_threads = 1;  // a few hundred particles: threads would only add synchronisation
  p.profile_slices = 4;
  p.cavity_size = {0.014, 0.014, 0.028};
  p.packing_density = phi;
  // The cut 3 r_max above the box, as the default does in the paper's cavity (0.02 of 110 mm).
  p.closing_strain = 3.0 * p.distribution.r_max / p.cavity_size.z;
  return p;
}

/// Records the phases, and the deposited bed: its box density, coordination and kinetic energy at rest.
struct Recorder : scenario::PackingObserver {
  std::vector<scenario::PackingPhase> phases;
  bool deposited = false;
  double box_density = 0.0, coordination = 0.0, kinetic_ratio = 0.0;
  std::vector<scenario::Progress> progress;
  void on_progress(const scenario::Progress& p) override { progress.push_back(p); }
  void on_phase_end(scenario::PackingPhase phase, const scenario::PrepPowder& powder) override {
    phases.push_back(phase);
    if (phase != scenario::PackingPhase::settled) return;
    const dem::DemSystem& system = *scenario::engine_of(powder);
    const dem::ParticleStore& s = system.particles();
    box_density = scenario::packing_density_in_box(s.position, s.radius, Vec3{}, system_cavity(system));
    coordination = 2.0 * static_cast<double>(system.contact_census().n_touching) / s.size();
    double kinetic = 0.0, weight_d50 = 0.0;
    for (dem::Index i = 0; i < s.size(); ++i) {
      kinetic += 0.5 * s.mass[i] * norm2(s.velocity[i]);
      weight_d50 += s.mass[i] * 9.81 * 2e-3;
    }
    kinetic_ratio = kinetic / weight_d50;
    deposited = true;
  }
  /// The cavity's cross-section from the container's side walls, its length from the test's cavity.
  Vec3 system_cavity(const dem::DemSystem& system) const {
    return {system.walls()[1].point.x, system.walls()[3].point.y, cavity_length};
  }
  double cavity_length = 0.028;
};

struct Target {
  double packing_density, preparation_friction;
};
void PrintTo(const Target& t, std::ostream* os) {
  *os << "phi " << t.packing_density << ", preparation friction " << t.preparation_friction;
}

class PackingTarget : public testing::TestWithParam<Target> {};

TEST_P(PackingTarget, ReachesTargetDensityWithinATenthOfAPercentagePointWithAllParticlesInTheBox) {
  const double target = GetParam().packing_density;
  scenario::PackingParams params = small_case(target, 0.4);
  params.compression_friction = GetParam().preparation_friction;
  Recorder recorder;
  const scenario::PreparedPacking packing = scenario::prepare_packing(params, recorder);
  // Deposited, compressed to the target, relaxed in the closed box.
  ASSERT_EQ(recorder.phases.size(), 3u);
  EXPECT_EQ(recorder.phases[0], scenario::PackingPhase::settled);
  EXPECT_EQ(recorder.phases[2], scenario::PackingPhase::relaxed);

  // Phi measured afresh from the particles: their volume inside the box (caps cut) / box volume.
  std::vector<Vec3> x;
  std::vector<double> r;
  for (const auto& q : packing.particles) {
    x.push_back(q.position);
    r.push_back(q.radius);
  }
  const Vec3 size = params.cavity_size;
  const double phi = scenario::packing_density_in_box(x, r, Vec3{}, size);
  EXPECT_NEAR(phi, target, 1e-3);
  EXPECT_NEAR(packing.packing_density, phi, 1e-12);

  // Every sphere lies inside the box up to the largest contact overlap, which is small.
  const double tolerance = packing.max_overlap + 1e-12;
  EXPECT_LT(packing.max_overlap, 0.05 * params.distribution.d50);
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(x[i][k] - r[i], -tolerance) << "particle " << packing.particles[i].id << " axis " << k;
      EXPECT_LE(x[i][k] + r[i], size[k] + tolerance)
          << "particle " << packing.particles[i].id << " axis " << k;
    }
  }
  // At rest: the floor carries the plate's force plus the weight (the side walls are frictionless).
  double mass = 0.0;
  for (double radius : r) mass += 4.0 / 3.0 * kPi * radius * radius * radius * params.params.density;
  const double weight_pressure = mass * params.gravity / (size.x * size.y);
  EXPECT_NEAR(packing.bottom_pressure - packing.top_pressure, weight_pressure,
              params.force_balance * (weight_pressure + packing.top_pressure));
  // The plate closing the box carries the bed, which fills it up to the top: no clearance under the plate,
  // whose wall layer is about as dense as the floor's.
  EXPECT_GT(packing.top_pressure, weight_pressure);
  ASSERT_EQ(packing.density_profile.size(), 4u);
  EXPECT_GT(packing.density_profile.back(), 0.9 * packing.density_profile.front())
      << "profile " << packing.density_profile[0] << " " << packing.density_profile[1] << " "
      << packing.density_profile[2] << " " << packing.density_profile[3];
}

// The bed deposited from the grid with the powder's friction holds about 0.568 in the cavity's box (the
// headroom's bed above presses on it) and jams soon above that when compressed with the same friction;
// compressed with less it reaches the paper's range: 0.58 at friction 0.2, 0.60 frictionless.
INSTANTIATE_TEST_SUITE_P(TwoTargets, PackingTarget, testing::Values(Target{0.58, 0.2}, Target{0.60, 0.0}));

/// Brute-force recount of a packing: touching pairs (overlap >= 0) per particle and their largest overlap.
struct Recount {
  double coordination = 0.0, max_overlap = 0.0;
};
Recount recount(const std::vector<dem::ParticleInit>& particles) {
  Recount out;
  std::size_t touching = 0;
  for (std::size_t i = 0; i < particles.size(); ++i)
    for (std::size_t j = i + 1; j < particles.size(); ++j) {
      const double overlap =
          particles[i].radius + particles[j].radius - norm(particles[j].position - particles[i].position);
      if (overlap >= 0.0) ++touching, out.max_overlap = std::max(out.max_overlap, overlap);
    }
  out.coordination = 2.0 * static_cast<double>(touching) / static_cast<double>(particles.size());
  return out;
}

// One bed, one compression, three targets: each packing holds its target, the pressure it needs rises with
// the density, and the compression record's row of each packing agrees with a recount from its particles.
TEST(PackingPreparation, OneCompressionPassesEveryTargetAndRecordsEachPacking) {
  scenario::PackingParams params = small_case(0.57, 0.4);
  params.targets = {0.57, 0.585, 0.60};
  params.compression_friction = 0.0;
  // Frictionless, the bed at 0.57 is far below its jamming density: in the closed box it settles away from
  // the plate (4.6 Pa) and takes about 0.3 s to come to rest, more than the default limit allows.
  params.max_relaxation_time = 1.0;
  Recorder recorder;
  const scenario::PreparationResult result = scenario::prepare_packings(params, recorder);
  ASSERT_EQ(result.packings.size(), 3u);
  EXPECT_LT(result.deposited_box_density, 0.57);
  int rows = 0;
  for (const scenario::CompressionRow& row : result.compression) {
    if (row.packing < 0) continue;
    ++rows;
    const scenario::PreparedPacking& packing = result.packings[row.packing];
    EXPECT_NEAR(packing.packing_density, params.targets[row.packing], 1e-3);
    EXPECT_EQ(packing.params.packing_density, params.targets[row.packing]);
    std::vector<Vec3> x;
    std::vector<double> r;
    for (const auto& q : packing.particles) x.push_back(q.position), r.push_back(q.radius);
    EXPECT_NEAR(row.packing_density, scenario::packing_density_in_box(x, r, Vec3{}, params.cavity_size),
                1e-12);
    const Recount counted = recount(packing.particles);
    EXPECT_NEAR(row.coordination, counted.coordination, 1e-12);
    EXPECT_NEAR(row.max_overlap, counted.max_overlap, 1e-15);
    EXPECT_GE(row.sliding_fraction, 0.0);
    EXPECT_LE(row.sliding_fraction, 1.0);
    EXPECT_EQ(row.plate_pressure, packing.top_pressure);
  }
  EXPECT_EQ(rows, 3);
  for (std::size_t k = 1; k < 3; ++k) {
    EXPECT_GT(result.packings[k].top_pressure, result.packings[k - 1].top_pressure) << "target " << k;
  }
  // The bed along the compression: its density rises with time, and its rows end where the last packing
  // was taken.
  double phi = 0.0;
  for (const scenario::CompressionRow& row : result.compression) {
    if (row.packing >= 0) continue;
    EXPECT_GE(row.packing_density, phi - 1e-3);
    phi = std::max(phi, row.packing_density);
  }
  // The last packing was taken once the particles below L (1 + closing strain) held its volume.
  EXPECT_GE(phi, 0.60 / (1.0 + params.closing_strain) - 0.005);

  // One progress line through the bed's phases and the three packings' rests (which step copies of the
  // bed): its steps and its work only move forward, and once a quarter of the work is done the expected
  // total lies within a factor 1.5 of the work the preparation took.
  ASSERT_GT(recorder.progress.size(), 10u);
  for (std::size_t k = 1; k < recorder.progress.size(); ++k) {
    ASSERT_GT(recorder.progress[k].step, recorder.progress[k - 1].step) << "report " << k;
    ASSERT_GT(recorder.progress[k].work_done, recorder.progress[k - 1].work_done) << "report " << k;
  }
  const double work = recorder.progress.back().work_done;
  double worst = 1.0;
  for (const scenario::Progress& p : recorder.progress) {
    if (p.work_done < 0.25 * work) continue;
    const double ratio = p.work_total / work;
    worst = std::abs(std::log(ratio)) > std::abs(std::log(worst)) ? ratio : worst;
  }
  EXPECT_LT(std::abs(std::log(worst)), std::log(1.5)) << "expected total / work done at the end: " << worst;
  std::printf("progress: %zu reports, worst expected total / actual work after a quarter: %.3f\n",
              recorder.progress.size(), worst);
}

// A target taken alone, with the bed counted for the densest target of a list (bed_target), gets the very
// packing the list gives it: the same bed, the same compression up to it, its rest on a copy.
TEST(PackingPreparation, ATargetAloneWithItsListsBedGetsTheListsPacking) {
  scenario::PackingParams params = small_case(0.57, 0.4);
  params.compression_friction = 0.0;
  params.max_relaxation_time = 1.0;
  params.targets = {0.57, 0.60};
  Recorder list_recorder, alone_recorder;
  const scenario::PreparationResult list = scenario::prepare_packings(params, list_recorder);
  params.targets = {0.57};
  params.bed_target = 0.60;
  const scenario::PreparationResult alone = scenario::prepare_packings(params, alone_recorder);
  ASSERT_EQ(list.packings.size(), 2u);
  ASSERT_EQ(alone.packings.size(), 1u);
  const scenario::PreparedPacking &a = list.packings[0], &b = alone.packings[0];
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles[i].id, b.particles[i].id) << "particle " << i;
    ASSERT_EQ(a.particles[i].position, b.particles[i].position) << "particle " << i;
  }
  EXPECT_EQ(a.top_pressure, b.top_pressure);
  EXPECT_EQ(a.mean_coordination, b.mean_coordination);
}

// The deposition at its own stiffness (docs/prepare.md): a powder four times as stiff, deposited at the base
// stiffness and dt, gets exactly the base powder's bed. Compressed and relaxed at its own stiffness to the
// same density, far above jamming, it has about the same overlaps (a jammed packing's overlaps are set by its
// geometry), so its contacts, and the plate, carry about four times the force.
TEST(PackingPreparation, DepositionAtItsOwnStiffnessGivesAStifferPowderTheSameBed) {
  scenario::PackingParams base = small_case(0.58, 0.4);
  base.compression_friction = 0.2;
  scenario::PackingParams stiff = base;
  stiff.params.law.normal_stiffness *= 4.0;
  stiff.params.law.tangential_stiffness *= 4.0;
  stiff.params.dt = 0.5 * base.params.dt;
  stiff.deposition_stiffness = base.params.law.normal_stiffness;
  stiff.deposition_dt = base.params.dt;
  Recorder base_recorder, stiff_recorder;
  const scenario::PreparationResult soft = scenario::prepare_packings(base, base_recorder);
  const scenario::PreparationResult hard = scenario::prepare_packings(stiff, stiff_recorder);
  EXPECT_EQ(hard.deposited_box_density, soft.deposited_box_density);
  EXPECT_EQ(hard.deposited_profile, soft.deposited_profile);
  EXPECT_EQ(hard.deposition_time, soft.deposition_time);
  const scenario::PreparedPacking &s = soft.packings[0], &h = hard.packings[0];
  EXPECT_NEAR(h.packing_density, 0.58, 1e-3);
  EXPECT_NEAR(h.max_overlap_pair / s.max_overlap_pair, 1.0, 0.3);
  EXPECT_NEAR(h.top_pressure / s.top_pressure, 4.0, 1.0);
  EXPECT_NEAR(h.mean_coordination, s.mean_coordination, 0.1);

  // The bed cache: the first preparation saves the bed, the second reads it and goes on from the switch to
  // the powder's stiffness, and both packings are the one made without the cache, bit for bit.
  const std::filesystem::path cache = std::filesystem::temp_directory_path() / "pdamp_bed_cache_test";
  std::filesystem::remove_all(cache);
  stiff.bed_cache_dir = cache.string();
  Recorder first_recorder, second_recorder;
  const scenario::PreparationResult first = scenario::prepare_packings(stiff, first_recorder);
  const scenario::PreparationResult second = scenario::prepare_packings(stiff, second_recorder);
  EXPECT_FALSE(first.bed_from_cache);
  EXPECT_TRUE(second.bed_from_cache);
  for (const scenario::PreparationResult* made : {&first, &second}) {
    const scenario::PreparedPacking& m = made->packings[0];
    const char* which = made == &first ? "saving the bed" : "reading the bed";
    EXPECT_EQ(made->deposited_box_density, hard.deposited_box_density) << which;
    EXPECT_EQ(made->deposited_profile, hard.deposited_profile) << which;
    EXPECT_EQ(made->n_steps, hard.n_steps) << which;
    ASSERT_EQ(m.particles.size(), h.particles.size()) << which;
    for (std::size_t i = 0; i < h.particles.size(); ++i) {
      ASSERT_EQ(m.particles[i].id, h.particles[i].id) << which << ", particle " << i;
      ASSERT_EQ(m.particles[i].position, h.particles[i].position) << which << ", particle " << i;
    }
    EXPECT_EQ(m.top_pressure, h.top_pressure) << which;
  }
  // Another deposition (another seed) has another key: it deposits its own bed.
  stiff.seed = 2;
  Recorder other_recorder;
  EXPECT_FALSE(scenario::prepare_packings(stiff, other_recorder).bed_from_cache);
  std::filesystem::remove_all(cache);
  std::printf(
      "4 k_N: largest overlap %.4g m against %.4g m, plate pressure %.4g Pa against %.4g Pa, "
      "coordination %.3f against %.3f\n",
      h.max_overlap_pair, s.max_overlap_pair, h.top_pressure, s.top_pressure, h.mean_coordination,
      s.mean_coordination);
}

// A saved bed reads back as written; a file with another key is not read; a file cut short is an error.
TEST(BedCache, ReadsBackWhatWasSavedUnderItsKeyOnly) {
  dem::ParticleStore s;
  s.add({7, {1e-3, 2e-3, 3e-3}, {0.1, 0.0, -0.2}, {1.0, 2.0, 3.0}, 0.5e-3, false}, 8000.0);
  s.add({3, {1.0 / 3.0, 1e-3 / 7.0, 0.1}, {}, {}, 0.7e-3, false}, 8000.0);
  s.force = {{1.0, 2.0, 3.0}, {-1.0, -2.0, -3.0}};
  s.torque = {{0.5, 0.0, 0.0}, {0.0, 0.5, 0.0}};
  dem::ContactState c;
  c.time = 1.25;
  c.step_count = 250000;
  dem::ContactHistory h;
  h.tangential = {1e-7, -2e-7, 0.0};
  h.repulsion = 0.01;
  h.gap = -1e-6;
  h.engaged = 1;
  c.pairs.push_back({3, 7, h, {}});
  c.walls.push_back({4, 7, h, {}});
  c.bodies = {{7, s.force[0], s.torque[0]}, {3, s.force[1], s.torque[1]}};
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "pdamp_bed_cache_unit.bin";
  scenario::save_bed(file.string(), "key A", s, c);
  dem::ParticleStore s2;
  dem::ContactState c2;
  EXPECT_FALSE(scenario::load_bed(file.string(), "key B", s2, c2));
  EXPECT_EQ(s2.size(), 0u);
  ASSERT_TRUE(scenario::load_bed(file.string(), "key A", s2, c2));
  ASSERT_EQ(s2.size(), 2u);
  EXPECT_EQ(s2.position, s.position);
  EXPECT_EQ(s2.angular_velocity, s.angular_velocity);
  EXPECT_EQ(s2.mass, s.mass);
  EXPECT_EQ(s2.id, s.id);
  EXPECT_EQ(c2.time, 1.25);
  EXPECT_EQ(c2.step_count, 250000);
  ASSERT_EQ(c2.pairs.size(), 1u);
  EXPECT_EQ(c2.pairs[0].id_lower, 3u);
  EXPECT_EQ(c2.pairs[0].history.tangential, h.tangential);
  EXPECT_EQ(c2.pairs[0].history.engaged, 1);
  ASSERT_EQ(c2.walls.size(), 1u);
  EXPECT_EQ(c2.walls[0].wall, 4u);
  ASSERT_EQ(c2.bodies.size(), 2u);
  EXPECT_EQ(c2.bodies[1].force, s.force[1]);
  EXPECT_EQ(scenario::bed_file_name("key A").size(), std::string("bed_0123456789abcdef.bin").size());
  EXPECT_NE(scenario::bed_file_name("key A"), scenario::bed_file_name("key B"));
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 8);
  try {
    scenario::load_bed(file.string(), "key A", s2, c2);
    ADD_FAILURE() << "a bed cut short was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut short"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
  EXPECT_FALSE(scenario::load_bed(file.string(), "key A", s2, c2)) << "no file: no bed";
}

// A loose bed: the cohesive powder (four times the scaled surface energy gamma_0, 1.36 J/m^2 at D50 = 2 mm),
// resisting rolling (mu_r 0.1), rained in grid layers from just above the bed, settles far looser than the
// cohesionless powder dropped from the grid, and comes to rest.
TEST(PackingPreparation, CohesiveRainSettlesALooseBedAtRest) {
  auto deposited = [](bool cohesive) {
    scenario::PackingParams params = small_case(0.66, 0.4);
    params.cavity_size = {0.018, 0.018, 0.028};
    if (cohesive) {
      params.deposition = scenario::DepositionMethod::rain;
      params.params.law.surface_energy = 1.36;
      params.params.law.adhesion_distance = 0.02 * params.distribution.r_max;
      params.params.law.rolling_friction = 0.1;
    }
    Recorder recorder;
    try {
      scenario::prepare_packings(params, recorder);
    } catch (const Error&) {
      // 0.66 is out of reach: the test wants only the deposited bed, which the recorder saw.
    }
    return recorder;
  };
  const Recorder loose = deposited(true), dense = deposited(false);
  ASSERT_TRUE(loose.deposited && dense.deposited);
  EXPECT_LT(loose.box_density, dense.box_density - 0.06);
  EXPECT_LT(loose.box_density, 0.50);
  EXPECT_LT(loose.kinetic_ratio, 1e-5);
  EXPECT_GT(loose.coordination, 3.0);
  std::printf(
      "deposited box density: cohesive rain %.4f (coordination %.2f), cohesionless grid %.4f (%.2f)\n",
      loose.box_density, loose.coordination, dense.box_density, dense.coordination);
}

// The loose end of the protocol in a tall column (the paper's 110 mm, D50 2 mm, a 10 mm wide cavity): with
// gravity during the compression the weakened compression law cannot carry the overburden, the bed slumps and
// the 0.50 packing is a denser bed under an empty top; compressed and closed without gravity, at rest with
// gravity and the deposition's law, the packing fills the box evenly.
TEST(PackingPreparation, WeightlessCompressionFillsATallBoxEvenlyAtALooseTarget) {
  auto prepared = [](bool weightless) {
    scenario::PackingParams params = small_case(0.50, 0.4);
    params.cavity_size = {0.010, 0.010, 0.110};
    params.closing_strain = 0.02;
    params.profile_slices = 10;
    params.deposition = scenario::DepositionMethod::rain;
    params.params.law.surface_energy = 1.36;
    params.params.law.adhesion_distance = 0.02 * params.distribution.r_max;
    params.params.law.rolling_friction = 0.1;
    params.compression_friction = 0.15;
    params.compression_surface_energy = 1.36;
    params.compression_rolling_friction = 0.03;
    params.compression_gravity = !weightless;
    params.relax_with_deposition_law = weightless;
    params.max_relaxation_time = 1.0;
    params.max_time = 8.0;  // the rain into a 110 mm column takes about 2 s
    Recorder recorder;
    return scenario::prepare_packings(params, recorder).packings.at(0);
  };
  const scenario::PreparedPacking even = prepared(true), slumped = prepared(false);
  ASSERT_EQ(even.density_profile.size(), 10u);
  EXPECT_NEAR(even.packing_density, 0.50, 1e-3);
  EXPECT_NEAR(slumped.packing_density, 0.50, 1e-3);
  // Every slice but the two end slices (the wall layers at floor and plate) within 0.04 of the target, the
  // slice under the plate within 0.06.
  for (std::size_t k = 1; k + 1 < 10; ++k) EXPECT_NEAR(even.density_profile[k], 0.50, 0.04) << "slice " << k;
  EXPECT_GT(even.density_profile[9], 0.44);
  EXPECT_GT(even.top_pressure, 0.0);
  // Slumped, the slice under the plate is far below the even packing's (measured: 0.35 against 0.48).
  EXPECT_LT(slumped.density_profile[9], even.density_profile[9] - 0.08);
  std::printf(
      "0.50 in a tall box, top slice: weightless compression %.3f (plate %.3g Pa), with gravity %.3f\n",
      even.density_profile[9], even.top_pressure, slumped.density_profile[9]);
}

// The weight put back onto a weightlessly compressed box along a ramp (preparation.gravity_ramp,
// docs/prepare.md "The rests"). Both rests end at rest under the whole weight (the floor carries it and the
// plate's force; a ramp that stopped short would fail this), with the same packing: in this 28 mm column the
// step's ringing is short, so the two rests differ only by the ramp's gentler load (measured: plate 34.05
// / 34.00 kPa, coordination 4.847 / 4.859). Where the ramp saves time, in the 110 mm column of the studies,
// is measured by validation/prep_shortcuts/ (docs/prepare.md).
TEST(PackingPreparation, GravityRampPutsTheWholeWeightBackAndKeepsThePacking) {
  auto prepared = [](double ramp) {
    scenario::PackingParams params = small_case(0.58, 0.4);
    params.compression_friction = 0.2;
    params.compression_gravity = false;
    params.relax_with_deposition_law = true;
    params.max_relaxation_time = 1.0;
    params.gravity_ramp = ramp;
    Recorder recorder;
    return scenario::prepare_packing(params, recorder);
  };
  const scenario::PreparedPacking step = prepared(0.0), ramped = prepared(0.01);
  for (const scenario::PreparedPacking* p : {&step, &ramped}) {
    EXPECT_NEAR(p->packing_density, 0.58, 1e-3);
    double mass = 0.0;
    for (const auto& q : p->particles) mass += 4.0 / 3.0 * kPi * q.radius * q.radius * q.radius * 8000.0;
    const double weight_pressure = mass * 9.81 / (0.014 * 0.014);
    EXPECT_NEAR(p->bottom_pressure - p->top_pressure, weight_pressure,
                0.01 * (weight_pressure + p->top_pressure));
  }
  EXPECT_GT(ramped.relaxation_time, 0.01) << "the rest lasts at least the ramp";
  EXPECT_NEAR(ramped.top_pressure, step.top_pressure, 0.02 * step.top_pressure);
  EXPECT_NEAR(ramped.mean_coordination, step.mean_coordination, 0.03);
  EXPECT_NEAR(ramped.sliding_fraction, step.sliding_fraction, 0.01);
  std::printf(
      "rest (closing included): step %.4f s, ramp %.4f s; plate %.4g / %.4g Pa; coordination %.4f / %.4f\n",
      step.relaxation_time, ramped.relaxation_time, step.top_pressure, ramped.top_pressure,
      step.mean_coordination, ramped.mean_coordination);
}

TEST(PackingPreparation, DensityAboveJammingFailsNamingTheOverlapLimit) {
  Recorder recorder;
  try {
    scenario::prepare_packing(small_case(0.70), recorder);
    FAIL() << "Phi = 0.70 must be out of reach";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("packing_density 0.7 is out of reach"), std::string::npos) << message;
    EXPECT_NE(message.find("preparation.max_overlap"), std::string::npos) << message;
    EXPECT_NE(message.find("lower preparation.compression.friction"), std::string::npos) << message;
  }
  EXPECT_EQ(recorder.phases.size(), 1u) << "it settles, then fails while compressing";
}

TEST(PackingPreparation, DensityBelowTheSettledBedFailsNamingTheSettledDensity) {
  Recorder recorder;
  try {
    scenario::prepare_packing(small_case(0.45), recorder);
    FAIL() << "Phi = 0.45 is below what settling reaches";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("packing_density 0.45: below the density the bed settles into"), std::string::npos)
        << message;
    EXPECT_NE(message.find("preparation.surface_energy"), std::string::npos) << message;
    EXPECT_NE(message.find("preparation.method: fill"), std::string::npos) << message;
  }
}

/// Mean over unit vectors of their largest |component|: 1 for the axes of a cubic lattice; for directions
/// uniform on the sphere, 0.8312 (by quadrature of the density of max |u_i|, and by sampling).
double mean_largest_component(const std::vector<Vec3>& directions) {
  double sum = 0.0;
  for (const Vec3& u : directions) sum += std::max({std::abs(u.x), std::abs(u.y), std::abs(u.z)}) / norm(u);
  return sum / static_cast<double>(directions.size());
}

/// Uniform along the length: the inner slices (7 mm, 3.5 D50) hold the target within 0.03; the end slices are
/// poorer by the wall layer (no sphere centre within r of the wall) but hold more than 0.85 of it.
void expect_uniform(const scenario::PreparedPacking& packing, double target) {
  ASSERT_EQ(packing.density_profile.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const double phi = packing.density_profile[k];
    if (k == 1 || k == 2) {
      EXPECT_NEAR(phi, target, 0.03) << "slice " << k;
    } else {
      EXPECT_GT(phi, 0.85 * target) << "slice " << k;
    }
  }
}

// The gas fill, for targets below the settled density: 0.45 in a 14 x 14 x 28 mm box of the D50 = 2 mm
// powder (the settling of small_case reaches only 0.537 in the cube, and refuses 0.45 above).
TEST(GasFill, ReachesALooseTargetUniformlyWithRandomlyOrientedNeighbours) {
  scenario::PackingParams params = small_case(0.45);
  params.cavity_size = {0.014, 0.014, 0.028};
  params.method = scenario::PackingMethod::fill;
  Recorder recorder;
  const scenario::PreparedPacking packing = scenario::prepare_packing(params, recorder);
  ASSERT_EQ(recorder.phases.size(), 1u);
  EXPECT_EQ(recorder.phases[0], scenario::PackingPhase::filled);
  EXPECT_GT(packing.fill_expansion, 1.2) << "the gas starts in a larger box";

  std::vector<Vec3> x;
  std::vector<double> r;
  for (const auto& q : packing.particles) {
    x.push_back(q.position);
    r.push_back(q.radius);
    EXPECT_EQ(q.velocity, Vec3{}) << "put at rest";
  }
  const Vec3 size = params.cavity_size;
  EXPECT_NEAR(scenario::packing_density_in_box(x, r, Vec3{}, size), 0.45, 1e-3);
  // A thermostatted gas at 0.2 m/s: its collisions overlap by less than 2 % of D50.
  EXPECT_LT(packing.max_overlap, 0.02 * params.distribution.d50);
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(x[i][k] - r[i], -packing.max_overlap - 1e-12) << "particle " << i << " axis " << k;
      EXPECT_LE(x[i][k] + r[i], size[k] + packing.max_overlap + 1e-12) << "particle " << i << " axis " << k;
    }
  }
  expect_uniform(packing, 0.45);
  // A random arrangement, not the starting grid: the directions to the nearest neighbours are isotropic.
  std::vector<Vec3> nearest;
  for (std::size_t i = 0; i < x.size(); ++i) {
    double best = 1e9;
    Vec3 direction;
    for (std::size_t j = 0; j < x.size(); ++j) {
      const double gap = norm(x[j] - x[i]) - r[i] - r[j];
      if (j != i && gap < best) {
        best = gap;
        direction = x[j] - x[i];
      }
    }
    nearest.push_back(direction);
  }
  EXPECT_NEAR(mean_largest_component(nearest), 0.8312, 0.03);
}

// A fast fill: the end walls move in at 0.4 m/s, twice the gas's random speed. Walls alone would sweep the
// particles into dense layers at the faces; moving with the converging flow, the gas stays uniform.
TEST(GasFill, FastFillStaysUniform) {
  scenario::PackingParams params = small_case(0.45);
  params.cavity_size = {0.014, 0.014, 0.028};
  params.method = scenario::PackingMethod::fill;
  params.fill_time = 0.01;
  Recorder recorder;
  const scenario::PreparedPacking packing = scenario::prepare_packing(params, recorder);
  EXPECT_NEAR(packing.packing_density, 0.45, 1e-3);
  expect_uniform(packing, 0.45);
}

TEST(GasFill, DensityAboveJammingFailsNamingTheOverlapLimit) {
  scenario::PackingParams params = small_case(0.72);
  params.method = scenario::PackingMethod::fill;
  Recorder recorder;
  try {
    scenario::prepare_packing(params, recorder);
    FAIL() << "Phi = 0.72 must be out of reach";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("packing_density 0.72 is out of reach of the gas fill"), std::string::npos)
        << message;
    EXPECT_NE(message.find("preparation.max_overlap"), std::string::npos) << message;
  }
}

}  // namespace

// The protocol over the powder decomposed on ranks (scenario/prep_powder.hpp), here on the serial
// communicator: one rank whose engine is rebuilt at every redistribution instead of rebuilding its own list.
// Every packing and the compression record are the one engine's to the last bit, for a cohesive rain with
// its own deposition stiffness (the operations: add, remove, law, stiffness, gravity, wall motion, copies of
// the bed) and for the gas fill (its thermostat's drag between the step's halves); a bed the decomposed
// powder saves to the bed cache and reads back gives the same packings as the one engine's deposited bed.
namespace {

scenario::PackingParams cohesive_rain() {
  scenario::PackingParams p = small_case(0.51, 0.4);
  p.cavity_size = {0.010, 0.010, 0.020};
  p.targets = {0.51, 0.53};
  p.deposition = scenario::DepositionMethod::rain;
  p.params.law.surface_energy = 0.34;
  p.params.law.adhesion_distance = 0.02 * p.distribution.r_max;
  p.params.law.rolling_friction = 0.1;
  p.deposition_stiffness = 0.5 * p.params.law.normal_stiffness;
  p.compression_friction = 0.1;
  p.closing_strain = 0.15;
  p.tolerance = 0.004;
  return p;
}

void expect_same_preparation(const scenario::PreparationResult& a, const scenario::PreparationResult& b) {
  ASSERT_EQ(a.packings.size(), b.packings.size());
  for (std::size_t k = 0; k < a.packings.size(); ++k) {
    const scenario::PreparedPacking &x = a.packings[k], &y = b.packings[k];
    ASSERT_EQ(x.particles.size(), y.particles.size()) << "packing " << k;
    for (std::size_t i = 0; i < x.particles.size(); ++i) {
      EXPECT_EQ(x.particles[i].id, y.particles[i].id);
      EXPECT_EQ(x.particles[i].position, y.particles[i].position) << "packing " << k << ", particle " << i;
      EXPECT_EQ(x.particles[i].radius, y.particles[i].radius);
    }
    EXPECT_EQ(x.packing_density, y.packing_density);
    EXPECT_EQ(x.max_overlap, y.max_overlap);
    EXPECT_EQ(x.mean_coordination, y.mean_coordination);
    EXPECT_EQ(x.top_pressure, y.top_pressure);
    EXPECT_EQ(x.density_profile, y.density_profile);
    EXPECT_EQ(x.n_steps, y.n_steps);
  }
  ASSERT_EQ(a.compression.size(), b.compression.size());
  for (std::size_t r = 0; r < a.compression.size(); ++r) {
    EXPECT_EQ(a.compression[r].time, b.compression[r].time) << "row " << r;
    EXPECT_EQ(a.compression[r].packing_density, b.compression[r].packing_density) << "row " << r;
    EXPECT_EQ(a.compression[r].coordination, b.compression[r].coordination) << "row " << r;
    // The one quantity summed over the particles in the engine's order, which differs after a rank's
    // rebuild from the one engine's own reordering: the states are the same bits, the sum's rounding is not.
    EXPECT_NEAR(a.compression[r].kinetic_energy, b.compression[r].kinetic_energy,
                1e-12 * a.compression[r].kinetic_energy)
        << "row " << r;
  }
  EXPECT_EQ(a.deposited_height, b.deposited_height);
  EXPECT_EQ(a.deposited_box_density, b.deposited_box_density);
  EXPECT_EQ(a.deposited_profile, b.deposited_profile);
  EXPECT_EQ(a.n_steps, b.n_steps);
}

}  // namespace

TEST(PreparationOnRanks, OneRankIsTheEnginesPreparationBitForBit) {
  const scenario::PackingParams params = cohesive_rain();
  scenario::PackingObserver quiet;
  const scenario::PreparationResult one = scenario::prepare_packings(params, quiet, {});
  const scenario::RankPowderMaker ranks(Communicator{}, dem::DecompositionParams{});
  const scenario::PreparationResult decomposed = scenario::prepare_packings(params, quiet, {}, ranks);
  ASSERT_EQ(one.packings.size(), 2u);
  expect_same_preparation(one, decomposed);
  EXPECT_GT(one.packings[1].n_particles, 100u);
}

TEST(PreparationOnRanks, GasFillOnOneRankIsTheEnginesBitForBit) {
  scenario::PackingParams params = small_case(0.45);
  params.cavity_size = {0.010, 0.010, 0.020};
  params.method = scenario::PackingMethod::fill;
  scenario::PackingObserver quiet;
  const scenario::RankPowderMaker ranks(Communicator{}, dem::DecompositionParams{});
  expect_same_preparation(scenario::prepare_packings(params, quiet, {}),
                          scenario::prepare_packings(params, quiet, {}, ranks));
}

TEST(PreparationOnRanks, BedSavedByTheRanksGivesTheEnginesPackings) {
  scenario::PackingParams params = cohesive_rain();
  params.bed_cache_dir =
      (std::filesystem::temp_directory_path() / ("pdamp_bed_ranks_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(params.bed_cache_dir);
  scenario::PackingObserver quiet;
  const scenario::RankPowderMaker ranks(Communicator{}, dem::DecompositionParams{});
  const scenario::PreparationResult deposited = scenario::prepare_packings(params, quiet, {}, ranks);
  EXPECT_FALSE(deposited.bed_from_cache);
  const scenario::PreparationResult engine_read = scenario::prepare_packings(params, quiet, {});
  const scenario::PreparationResult ranks_read = scenario::prepare_packings(params, quiet, {}, ranks);
  std::filesystem::remove_all(params.bed_cache_dir);
  EXPECT_TRUE(engine_read.bed_from_cache && ranks_read.bed_from_cache);
  expect_same_preparation(deposited, ranks_read);
  // On one rank the file holds the engine's order, so the one engine reads it bit for bit too.
  expect_same_preparation(deposited, engine_read);
}
