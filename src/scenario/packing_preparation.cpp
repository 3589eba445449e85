#include "scenario/packing_preparation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <optional>
#include <sstream>

#include "core/error.hpp"
#include "scenario/bed_cache.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/prep/close.hpp"
#include "scenario/prep/compress.hpp"
#include "scenario/prep/cut.hpp"
#include "scenario/prep/deposit.hpp"
#include "scenario/prep/fill.hpp"
#include "scenario/prep/rest.hpp"
#include "scenario/prep/runner.hpp"
#include "scenario/prep/state.hpp"

// The settle protocol as its list of phases (docs/prepare.md, "The procedure"), each in a file of its own
// under prep/ that states what the phase guarantees at its end: deposit (deposit.hpp), compress
// (compress.hpp), and for each target cut (cut.hpp), close (close.hpp) and rest (rest.hpp) on a copy of the
// bed. This file strings them together, with the checkpoints' state and the progress line's forecast.

namespace pdamp::scenario {

using prep::sphere_volume;
constexpr double kPi = std::numbers::pi;

double sphere_volume_in_slab(double centre, double radius, double a, double b) {
  const double u1 = std::max(a, centre - radius) - centre;
  const double u2 = std::min(b, centre + radius) - centre;
  if (u2 <= u1) return 0.0;
  const double r2 = radius * radius;
  return kPi * ((r2 * u2 - u2 * u2 * u2 / 3.0) - (r2 * u1 - u1 * u1 * u1 / 3.0));
}

double sphere_volume_in_box(const Vec3& centre, double radius, const Vec3& lo, const Vec3& hi) {
  const double whole = sphere_volume(radius);
  double outside = 0.0;
  for (int k = 0; k < 3; ++k) outside += whole - sphere_volume_in_slab(centre[k], radius, lo[k], hi[k]);
  return std::max(0.0, whole - outside);
}

double packing_density_in_box(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                              const Vec3& lo, const Vec3& hi) {
  double volume = 0.0;
  for (std::size_t i = 0; i < centres.size(); ++i)
    volume += sphere_volume_in_box(centres[i], radii[i], lo, hi);
  return volume / ((hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z));
}

std::vector<double> column_tops(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                double size_x, double size_y, double cell) {
  const int nx = std::max(1, static_cast<int>(std::floor(size_x / cell)));
  const int ny = std::max(1, static_cast<int>(std::floor(size_y / cell)));
  std::vector<double> top(static_cast<std::size_t>(nx) * ny, 0.0);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const int ix = std::clamp(static_cast<int>(std::floor(centres[i].x / size_x * nx)), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(centres[i].y / size_y * ny)), 0, ny - 1);
    double& column = top[static_cast<std::size_t>(iy) * nx + ix];
    column = std::max(column, centres[i].z + radii[i]);
  }
  return top;
}

double bed_surface_height(const std::vector<Vec3>& centres, const std::vector<double>& radii, double size_x,
                          double size_y, double cell) {
  const std::vector<double> top = column_tops(centres, radii, size_x, size_y, cell);
  double sum = 0.0;
  for (double h : top) sum += h;
  return sum / static_cast<double>(top.size());
}

std::vector<double> radii_for_volume(const dem::SizeDistribution& distribution, std::uint64_t seed,
                                     double volume) {
  dem::RadiusSampler sample(distribution, seed);
  const double r_min = distribution.smallest_radius();
  const double r_max = distribution.largest_radius();
  std::vector<double> radii;
  double total = 0.0;
  while (true) {
    const double r = sample();
    const double missing = volume - total;
    if (sphere_volume(r) < missing) {
      radii.push_back(r);
      total += sphere_volume(r);
      continue;
    }
    // The last particle: its radius is whatever completes the volume, if that lies in [r_min, r_max]; if the
    // remainder is too small for a particle of its own, the previous particle grows by it instead.
    const double r_last = std::cbrt(missing / (4.0 / 3.0 * kPi));
    if (r_last >= r_min) {
      radii.push_back(r_last);
    } else if (!radii.empty() &&
               std::cbrt(radii.back() * radii.back() * radii.back() + r_last * r_last * r_last) <= r_max) {
      radii.back() = std::cbrt(radii.back() * radii.back() * radii.back() + r_last * r_last * r_last);
    } else if (missing > 0.5 * sphere_volume(r)) {
      radii.push_back(r);  // monodisperse: the nearest whole count
    }
    return radii;
  }
}

dem::WallMotion compression_motion(double t0, double dt, double z_start, double z_approach, double z_end,
                                   double speed, double deceleration_time, double z_reference) {
  if (std::isnan(z_reference)) z_reference = z_start;
  const double travel = z_approach - z_end;
  const double t_dec = std::min(deceleration_time, 2.0 * travel / speed);
  const double cruise_time = (travel - 0.5 * speed * t_dec) / speed;
  auto at = [z_reference](double z) { return Vec3{0.0, 0.0, z - z_reference}; };
  dem::WallMotion m;
  m.kind = dem::WallMotion::Kind::displacement_table;
  m.times = {t0, t0 + dt};
  m.displacements = {at(z_start), at(z_approach)};
  if (cruise_time > 0.0) {
    m.times.push_back(t0 + dt + cruise_time);
    m.displacements.push_back(at(z_approach - speed * cruise_time));
  }
  constexpr int kRampSegments = 20;
  for (int k = 1; t_dec > 0.0 && k <= kRampSegments; ++k) {
    const double tau = t_dec * k / kRampSegments;
    m.times.push_back(t0 + dt + cruise_time + tau);
    m.displacements.push_back(at(z_approach - speed * cruise_time - speed * (tau - 0.5 * tau * tau / t_dec)));
  }
  m.displacements.back() = at(z_end);  // exactly, whatever the round-off
  return m;
}

double default_time_step(const dem::ContactLaw& law, double density, double r_min) {
  return shortest_contact_time(law, density, r_min) / 15.0;
}

double fill_expansion(const Vec3& cavity_size, double pitch, std::size_t count) {
  auto cells = [&](double s) {
    double n = 1.0;
    for (int k = 0; k < 3; ++k) n *= std::floor(s * cavity_size[k] / pitch);
    return n;
  };
  double s = 1.0;
  while (cells(s) < static_cast<double>(count)) s *= 1.001;
  return s;
}

namespace {

using prep::Jitter;
using prep::PhaseRunner;
using prep::PrepCheckpoints;
using prep::ProtocolState;
using prep::WorkTally;

/// A packing's description (its particles are in its file); `p` gives a reader the rest of its params.
template <class Archive>
void archive_packing(Archive& a, PreparedPacking& r, const PackingParams& p) {
  double target = r.params.packing_density;
  a("prep.packing.target", target);
  if constexpr (Archive::kReading) {
    r.params = p;
    r.params.packing_density = target;
  }
  a("prep.packing.box_size", r.box_size), a("prep.packing.density", r.packing_density);
  a("prep.packing.max_overlap", r.max_overlap), a("prep.packing.max_overlap_pair", r.max_overlap_pair);
  a("prep.packing.settled_density", r.settled_packing_density);
  a("prep.packing.settled_height", r.settled_height), a("prep.packing.profile", r.density_profile);
  a("prep.packing.top_pressure", r.top_pressure), a("prep.packing.bottom_pressure", r.bottom_pressure);
  a("prep.packing.coordination", r.mean_coordination), a("prep.packing.settle_time", r.settle_time);
  a("prep.packing.compression_time", r.compression_time);
  a("prep.packing.relaxation_time", r.relaxation_time);
  a("prep.packing.container_height", r.container_height), a("prep.packing.n_steps", r.n_steps);
  a("prep.packing.wall_seconds", r.wall_seconds), a("prep.packing.sliding", r.sliding_fraction);
  a("prep.packing.kinetic_energy", r.kinetic_energy), a("prep.packing.n_particles", r.n_particles);
}

/// What the protocol has made so far and where its loops are, ahead of its engines in a checkpoint. Returns
/// whether a packing's engine follows the bed's.
template <class Archive>
bool archive_protocol(Archive& a, ProtocolState& st, Jitter& jitter, WorkTally& tally, double& wall_seconds,
                      PreparationResult& result, const PackingParams& p) {
  auto n_targets = static_cast<std::uint64_t>(p.target_list().size());
  a("prep.n_targets", n_targets);
  if constexpr (Archive::kReading) {
    if (n_targets != p.target_list().size())
      a.fail("a preparation of {} targets, this one has {}", n_targets, p.target_list().size());
  }
  a("prep.stage", st.stage), a("prep.rain_next", st.rain_next), a("prep.k", st.k);
  a("prep.last_row_phi", st.last_row_phi);
  std::uint8_t has_branch = st.branch != nullptr;
  a("prep.has_branch", has_branch);
  a("prep.branch_resting", st.branch_resting), a("prep.branch_t0", st.branch_t0);
  a("prep.branch_t1", st.branch_t1), a("prep.plan", st.plan);
  std::string rng;
  if constexpr (!Archive::kReading) {
    std::ostringstream text;
    text << jitter.engine();
    rng = text.str();
  }
  a("prep.rng", rng);
  if constexpr (Archive::kReading) {
    std::istringstream text(rng);
    text >> jitter.engine();
    if (!text) a.fail("field 'prep.rng' does not hold a random engine's state");
  }
  a("prep.tally", tally), a("prep.wall_seconds", wall_seconds);
  a("prep.compression", result.compression), a("prep.deposited_density", result.deposited_density);
  a("prep.deposited_box_density", result.deposited_box_density);
  a("prep.deposited_height", result.deposited_height);
  a("prep.deposited_coordination", result.deposited_coordination);
  a("prep.deposition_time", result.deposition_time);
  std::uint8_t from_cache = result.bed_from_cache;
  a("prep.bed_from_cache", from_cache);
  result.bed_from_cache = from_cache != 0;
  a("prep.deposited_profile", result.deposited_profile);
  auto n_packings = static_cast<std::uint64_t>(result.packings.size());
  a("prep.n_packings", n_packings);
  if constexpr (Archive::kReading) {
    if (n_packings > n_targets) a.fail("{} packings made of {} targets", n_packings, n_targets);
    result.packings.resize(n_packings);
  }
  for (PreparedPacking& made : result.packings) archive_packing(a, made, p);
  return has_branch != 0;
}

/// The packing of target k from a copy of the compressed bed: cut (the lowest particles holding the target's
/// volume), close (a plate to z = L), rest, and the packing's description. `st` holds the branch's phase and
/// plan (st.plan is the caller's) while it runs; `resumed`, if not null, is the branch's engine read from a
/// checkpoint, which goes on where st says.
PreparedPacking make_packing(const PrepPowder& bed, const PackingParams& p, double target,
                             const PreparationResult& result, PackingObserver& observer, PhaseRunner& bed_run,
                             ProtocolState& st, std::unique_ptr<PrepPowder> resumed) {
  const bool is_resumed = resumed != nullptr;
  const std::unique_ptr<PrepPowder> branch = is_resumed ? std::move(resumed) : bed.clone();
  PrepPowder& system = *branch;
  if (!is_resumed) {
    prep::cut_to_target(system, p, target);
    prep::start_closing(system, p, st);
  }
  st.branch = &system;  // from here on in the checkpoints
  PhaseRunner run = bed_run.branch(system, observer);
  const double rest_min = prep::shortest_rest(system, p);
  prep::close_box(system, p, target, run, st, rest_min);
  prep::rest_box(system, p, target, run, st, rest_min);

  PackingParams pk = p;
  pk.packing_density = target;
  const double t0 = st.branch_t0;
  PreparedPacking out;
  out.params = pk;
  out.box_size = p.cavity_size;
  out.settled_packing_density = result.deposited_density;
  out.settled_height = result.deposited_height;
  out.settle_time = result.deposition_time;
  out.compression_time = t0 - result.deposition_time;
  out.relaxation_time = system.time() - t0;
  out.container_height = bed.walls()[prep::kPlate].point.z;
  const dem::ContactCensus census = system.contact_census();
  out.sliding_fraction =
      census.n_touching > 0 ? static_cast<double>(census.n_sliding) / census.n_touching : 0.0;
  out.kinetic_energy = system.kinetic_energy();
  prep::extract_packing(system, pk, run, out);
  out.n_steps = system.step_count();
  st.branch = nullptr;  // a checkpoint from here on is the bed's alone
  observer.on_phase_end(PackingPhase::relaxed, system);
  observer.on_packing(out, system);
  return out;
}

/// The compression record's row of a packing just made, described after its rest.
CompressionRow packing_row(const PreparedPacking& made, double time, double plate_height, std::size_t k) {
  CompressionRow row;
  row.time = time;
  row.plate_height = plate_height;
  row.packing_density = made.packing_density;
  row.plate_pressure = made.top_pressure;
  row.coordination = made.mean_coordination;
  row.sliding_fraction = made.sliding_fraction;
  row.max_overlap = made.max_overlap_pair;
  row.kinetic_energy = made.kinetic_energy;
  row.packing = static_cast<int>(k);
  return row;
}

/// docs/model.md's procedure for every target (the header): deposit, compress, and a closed box per target
/// (cut, close, rest).
PreparationResult settle_and_compress(const PackingParams& p, PackingObserver& observer,
                                      const RunControl& control, const PrepPowderMaker& maker) {
  const dem::SizeDistribution& dist = p.distribution;
  const double r_min = dist.smallest_radius();
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  const std::vector<double> targets = p.target_list();
  const double headroom = p.headroom > 0.0 ? p.headroom : 5.0 * dist.d50;
  PDAMP_REQUIRE(p.gravity > 0.0, "packing: gravity {} must be > 0 to settle the bed", p.gravity);

  // The powder of the densest target's bed, L + headroom high at that density.
  const double bed_target = std::isnan(p.bed_target) ? targets.back() : p.bed_target;
  PDAMP_REQUIRE(bed_target >= targets.back() && bed_target < 1.0,
                "packing: bed_target {} must lie in [{}, 1), the densest target", bed_target, targets.back());
  const std::vector<double> radii = radii_for_volume(dist, p.seed, bed_target * area * (size.z + headroom));
  double particle_volume = 0.0;
  for (double r : radii) particle_volume += sphere_volume(r);
  const prep::LayerGrid grid = prep::layer_grid(p);
  const std::size_t n_layers = (radii.size() + grid.per_layer() - 1) / grid.per_layer();
  const double grid_height = static_cast<double>(n_layers) * grid.pitch;
  // Above the grid, or for rain above a bed of density 0.25 (looser than any deposited bed).
  const double plate_start = (p.deposition == DepositionMethod::grid ? std::max(grid_height, size.z)
                                                                     : particle_volume / (0.25 * area)) +
                             grid.pitch;

  // A deposition at its own stiffness may come from the bed cache (docs/prepare.md, "The bed cache").
  const bool cache_bed = !p.bed_cache_dir.empty() && p.deposition_differs();
  const std::string bed_key = cache_bed ? deposition_key(p) : std::string();
  const std::string bed_path =
      cache_bed ? (std::filesystem::path(p.bed_cache_dir) / bed_file_name(bed_key)).string() : std::string();
  // A checkpoint's state (docs/reliability.md, "Restart and interruption"): where the loops are, what is
  // made, the bed's engine and that of the packing being made.
  ProtocolState st;
  WorkTally tally;
  PreparationResult result;
  Jitter jitter(p.seed);
  double wall_before = 0.0;
  std::unique_ptr<PrepPowder> resumed_bed, resumed_branch;
  if (control.resume) {
    ArchiveReader& a = *control.resume;
    std::int64_t step = 0;
    archive_run_header(a, RunKind::kPreparation, 0, step);
    const bool has_branch = archive_protocol(a, st, jitter, tally, wall_before, result, p);
    resumed_bed = maker.read(a, p.params, prep::container_walls(p, plate_start));
    if (has_branch) resumed_branch = maker.read(a, p.params, prep::container_walls(p, plate_start));
    if (control.on_resumed) control.on_resumed();
    observer.on_resumed(result);
  }

  dem::ParticleStore store;
  dem::ContactState saved_contacts;
  bool from_cache =
      resumed_bed ? result.bed_from_cache : cache_bed && load_bed(bed_path, bed_key, store, saved_contacts);
  if (!resumed_bed && cache_bed) {
    // Every rank reads the file: the bed comes from the cache only if all found it (a cache on each node's
    // own disk may hold it on some only).
    from_cache = maker.on_every_rank(from_cache);
    if (!from_cache) store = dem::ParticleStore{}, saved_contacts = dem::ContactState{};
  }

  if (resumed_bed) {
    // The engine comes from the checkpoint.
  } else if (from_cache) {
    // The saved bed's particles, in the order its engine had them.
  } else if (p.deposition == DepositionMethod::grid) {
    store = prep::whole_grid(p, grid, radii, jitter);
  } else {
    st.rain_next = prep::first_rain_layer(p, grid, radii, jitter, store);
  }
  dem::DemParams params = p.params;
  params.gravity = {0.0, 0.0, -p.gravity};
  params.law = p.deposition_law();
  if (p.deposition_dt > 0.0) params.dt = p.deposition_dt;
  const std::unique_ptr<PrepPowder> bed =
      resumed_bed  ? std::move(resumed_bed)
      : from_cache ? maker.make_restored(params, std::move(store), prep::container_walls(p, plate_start),
                                         saved_contacts)
                   : maker.make(params, std::move(store), prep::container_walls(p, plate_start));
  PrepPowder& system = *bed;
  // Steps ahead at the step the system takes now (the deposition's, then the compression's).
  auto steps_for = [&system](double duration) { return prep::steps_for(duration, system.params().dt); };
  const double t_contact = shortest_contact_time(p.params.law, params.density, r_min);

  PrepCheckpoints checkpoints(control);
  checkpoints.resumed_at(tally);
  PhaseRunner run(
      system, observer, p.max_time, tally,
      std::chrono::steady_clock::now() - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(wall_before)),
      &checkpoints);
  checkpoints.state = [&](ArchiveWriter& a) {
    std::int64_t step = tally.steps;
    archive_run_header(a, RunKind::kPreparation, 0, step);
    double wall = run.seconds();
    archive_protocol(a, st, jitter, tally, wall, result, p);
    system.write_state(a);
    if (st.branch) st.branch->write_state(a);
  };

  // The work still ahead, for the progress line's ETA (particle-steps): the compression from plate height
  // plate_z to the last target's (about (L + headroom)(1 + closing strain), where the bed below the closing
  // height holds the last target's volume), and the closing and rest of each target from k on, as long as
  // the mean of the packings made so far (before the first, a quarter of max_relaxation_time, or the shortest
  // rest's guess if longer: the rests of the paper's cavity take 0.13 to 0.36 s of the protocol's 1 s,
  // docs/prepare.md).
  const auto n_total = static_cast<double>(radii.size());
  const double mean_particle_volume = particle_volume / n_total;
  const double relax_guess =
      2.0 * (p.min_relaxation_time > 0.0 ? p.min_relaxation_time : 50.0 * t_contact) + 0.03;
  const double last_plate = (size.z + headroom) * (1.0 + p.closing_strain);
  auto rest_estimate = [&] {
    if (result.packings.empty()) return std::max(relax_guess, 0.25 * p.max_relaxation_time);
    double sum = 0.0;
    for (const PreparedPacking& made : result.packings) sum += made.relaxation_time;
    return sum / static_cast<double>(result.packings.size());
  };
  auto work_ahead = [&](std::size_t k_from, double plate_z) {
    double work = n_total * steps_for((plate_z - last_plate) / p.compression_speed);
    const auto rest_steps = static_cast<double>(steps_for(rest_estimate()));
    for (std::size_t j = k_from; j < targets.size(); ++j)
      work += std::min(n_total, targets[j] * area * size.z / mean_particle_volume) * rest_steps;
    return work;
  };
  auto plate_height = [&] { return system.walls()[prep::kPlate].point_at(system.time()).z; };

  // 1. Deposition (prep/deposit.hpp), then rest: for the grid no earlier than the free-fall time of its top.
  const double fall_time = std::sqrt(2.0 * grid_height / p.gravity);
  const double expected_bed = particle_volume / (0.5 * area);
  if (p.deposition == DepositionMethod::rain && !from_cache && st.stage == ProtocolState::kRain) {
    const double rain_time = static_cast<double>(n_layers) * grid.pitch / p.rain_speed;
    // The particles in the container grow about linearly during the rain.
    prep::rain_layers(
        system, p, grid, radii, jitter, run, plate_start,
        [&] {
          const double falling = 0.5 * (static_cast<double>(system.n_particles()) + n_total);
          return falling * steps_for(rain_time - system.time()) + work_ahead(0, expected_bed);
        },
        st.rain_next);
  }
  if (st.stage == ProtocolState::kRain) st.stage = ProtocolState::kSettle;
  const double min_settle = p.deposition == DepositionMethod::grid ? fall_time : 0.0;
  if (!from_cache) {
    // The rest after the deposition: for the grid about half its fall time more; past that, a fifth longer
    // than so far.
    prep::settle_bed(system, p, run, st, min_settle, [&] {
      return n_total * steps_for(std::max(1.5 * min_settle, 1.2 * system.time()) - system.time()) +
             work_ahead(0, expected_bed);
    });
  }
  // The deposited bed; once the compression runs, a checkpoint's resume goes on from there.
  const double z_end = prep::compression_end(p, headroom);
  if (st.stage != ProtocolState::kCompress) {
    if (cache_bed && !from_cache) {
      std::filesystem::create_directories(p.bed_cache_dir);
      system.save_bed(bed_path, bed_key);
    }
    result.deposition_time = system.time();
    result.bed_from_cache = from_cache;
    observer.on_phase_end(PackingPhase::settled, system);
    prep::describe_deposit(system, p, grid, particle_volume, params.law, result);
    // 2. Compression (prep/compress.hpp): through every target, the last one first to stop it.
    prep::start_compression(system, p, plate_start, z_end);
    st.stage = ProtocolState::kCompress;
  }

  // 3 to 5, at each target: the packings of every target whose volume the bed below the closing height
  // holds, each cut, closed and rested on a copy of the bed; the first goes on from `branch` when a
  // checkpoint held it.
  auto take_packings = [&](double below, std::unique_ptr<PrepPowder> branch) {
    while (st.k < targets.size() && (branch || below >= targets[st.k] * area * size.z)) {
      if (!branch) {
        observer.on_phase_end(PackingPhase::compressed, system);
        st.plan = prep::RestPlan{rest_estimate(), work_ahead(st.k + 1, plate_height())};
      }
      result.packings.push_back(
          make_packing(system, p, targets[st.k], result, observer, run, st, std::move(branch)));
      branch = nullptr;
      result.compression.push_back(packing_row(result.packings.back(), system.time(), size.z, st.k));
      ++st.k;
    }
    prep::require_reachable(system, p, st, z_end);
  };
  if (resumed_branch) take_packings(system.volume_below(prep::closing_height(p)), std::move(resumed_branch));
  prep::compress(
      system, p, run, st, result, [&] { return work_ahead(st.k, plate_height()); },
      [&](double below) { take_packings(below, nullptr); });
  result.n_steps = system.step_count();
  result.wall_seconds = run.seconds();
  return result;
}

}  // namespace

PreparationResult prepare_packings(const PackingParams& p, PackingObserver& observer,
                                   const RunControl& control) {
  return prepare_packings(p, observer, control, EnginePowderMaker{});
}

PreparationResult prepare_packings(const PackingParams& p, PackingObserver& observer,
                                   const RunControl& control, const PrepPowderMaker& maker) {
  const dem::SizeDistribution& dist = p.distribution;
  const double pitch = 2.0 * dist.largest_radius();
  const Vec3 size = p.cavity_size;
  PDAMP_REQUIRE(size.x >= pitch && size.y >= pitch && size.z >= pitch,
                "packing: the cavity {} x {} x {} m is narrower than the largest particle ({} m)", size.x,
                size.y, size.z, pitch);
  const std::vector<double> targets = p.target_list();
  PDAMP_REQUIRE(!targets.empty(), "packing: no target density");
  for (std::size_t k = 0; k < targets.size(); ++k) {
    PDAMP_REQUIRE(targets[k] > 0.0 && targets[k] < 1.0, "packing: density {} outside (0, 1)", targets[k]);
    PDAMP_REQUIRE(k == 0 || targets[k] > targets[k - 1], "packing: the targets must ascend ({} after {})",
                  targets[k], targets[k - 1]);
  }
  if (p.method == PackingMethod::settle) return settle_and_compress(p, observer, control, maker);
  PDAMP_REQUIRE(!control.resume, "packing: the gas fill has no checkpoints to go on from");
  PreparationResult result;
  for (double target : targets) {
    PackingParams one = p;
    one.packing_density = target;
    one.targets.clear();
    result.packings.push_back(prep::fill_packing(one, observer, control, maker));
    result.n_steps += result.packings.back().n_steps;
    result.wall_seconds += result.packings.back().wall_seconds;
  }
  return result;
}

PreparedPacking prepare_packing(const PackingParams& p, PackingObserver& observer) {
  PackingParams one = p;
  one.targets.clear();
  return prepare_packings(one, observer).packings.front();
}

}  // namespace pdamp::scenario
