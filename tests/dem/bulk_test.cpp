// Many-particle properties: energy conservation and ledger closure, static equilibrium on a floor,
// neighbour search against brute force, and independence of the thread count and the skin.
#include <gtest/gtest.h>

#include <cmath>

#include <sstream>

#include "core/archive.hpp"
#include "dem/contact_theory.hpp"
#include "dem/particle_generation.hpp"
#include "dem_fixtures.hpp"

namespace pdamp::dem {
namespace {

using namespace testing;

constexpr double kD50 = 1.0e-3, kSigma = 0.2707, kRMin = 0.353414e-3, kRMax = 0.707385e-3;

std::vector<ParticleInit> gas(std::size_t count, Vec3 lo, Vec3 hi, double speed, std::uint64_t seed = 7) {
  GenerationParams gen;
  gen.distribution = {kD50, kSigma, kRMin, kRMax};
  gen.seed = seed;
  gen.arrangement = Arrangement::random;
  gen.region_min = lo;
  gen.region_max = hi;
  gen.count = count;
  gen.random_velocity = speed;
  return generate_particles(gen);
}

double smallest_contact_time(const ContactLaw& law) {
  return head_on_impact(law.normal_stiffness, 0.5 * sphere_mass(kRMin), law.damping_factor).contact_duration;
}

TEST(EnergyLedger, ElasticFrictionlessGasConservesTotalEnergy) {
  const Vec3 lo{0, 0, 0}, hi{12e-3, 12e-3, 12e-3};
  const ContactLaw law = make_law(1.0, 0.0);
  DemParams params = make_params(law, smallest_contact_time(law) / 60.0, {0, 0, -9.81});
  DemSystem system(params, make_store(gas(300, lo, hi, 0.3)), make_box(lo, hi));
  const double e0 = system.energy().current_total();
  double worst = 0.0;
  for (int s = 0; s < 10000; ++s) {
    system.step();
    if (s % 100 == 99) worst = std::max(worst, std::abs(system.energy().current_total() - e0));
  }
  EXPECT_GT(system.n_list_builds(), 1);
  EXPECT_LT(worst / std::abs(e0), 1e-4);
  EXPECT_LT(std::abs(system.energy().dissipated_total()), 1e-6 * std::abs(e0));
}

TEST(EnergyLedger, DissipativeGasLedgerClosesWithinOnePercentOfDissipation) {
  const Vec3 lo{0, 0, 0}, hi{10e-3, 10e-3, 10e-3};
  const ContactLaw law = make_law(0.4, 0.4);
  DemSystem system(make_params(law, 2.5e-6, {0, 0, -9.81}), make_store(gas(300, lo, hi, 0.3)),
                   make_box(lo, hi));
  for (int s = 0; s < 10000; ++s) system.step();
  const EnergyLedger ledger = system.energy();
  EXPECT_GT(ledger.dissipated_normal, 0.0);
  EXPECT_GT(ledger.dissipated_friction, 0.0);
  EXPECT_GT(ledger.dissipated_total(), 0.3 * ledger.initial_total - ledger.gravitational);
  EXPECT_LT(std::abs(ledger.closure()), 1e-2 * ledger.dissipated_total());
}

TEST(EnergyLedger, MovingWallWorkClosesTheBalance) {
  // A piston compresses a frictional powder: its work must show up as stored plus dissipated energy.
  const Vec3 lo{0, 0, 0}, hi{8e-3, 8e-3, 8e-3};
  const ContactLaw law = make_law(0.4, 0.4);
  std::vector<PlaneWall> walls = make_box(lo, hi);
  walls.back().motion.kind = WallMotion::Kind::velocity;
  walls.back().motion.velocity = {0, 0, -0.1};
  DemSystem system(make_params(law, 2.5e-6, {0, 0, -9.81}), make_store(gas(200, lo, hi, 0.05)), walls);
  for (int s = 0; s < 12000; ++s) system.step();
  const EnergyLedger ledger = system.energy();
  EXPECT_GT(ledger.wall_work, 0.0);
  EXPECT_LT(std::abs(ledger.closure()), 1e-2 * ledger.dissipated_total());
}

/// Settles 100 random particles in a 6 x 6 mm column; returns the floor's and all walls' mean vertical
/// reaction over a final window, with the weight.
struct Settled {
  double floor = 0.0, all_walls = 0.0, weight = 0.0, kinetic = 0.0;
};

Settled settle_column(double side_friction) {
  const Vec3 lo{0, 0, 0}, hi{6e-3, 6e-3, 30e-3};
  const std::vector<ParticleInit> inits = gas(100, lo, {6e-3, 6e-3, 16e-3}, 0.0, 3);
  DemSystem system(make_params(make_law(0.2, 0.4), 2.5e-6, {0, 0, -9.81}), make_store(inits),
                   make_box(lo, hi, false, side_friction));
  Settled out;
  for (double m : system.particles().mass) out.weight += 9.81 * m;
  for (int s = 0; s < 120000; ++s) system.step();
  const int window = 1000;
  for (int s = 0; s < window; ++s) {
    system.step();
    out.floor += -system.wall_force(0).z / window;
    for (std::size_t k = 0; k < system.walls().size(); ++k) out.all_walls += -system.wall_force(k).z / window;
  }
  out.kinetic = system.energy().kinetic_translational;
  return out;
}

TEST(StaticEquilibrium, FloorCarriesTheWeightOfASettledPowder) {
  // Frictionless side walls cannot carry weight, so the floor must carry all of it.
  const Settled s = settle_column(0.0);
  // Settled: the kinetic energy left is below 1e-5 of the potential energy the fall released (~1e-5 J).
  EXPECT_LT(s.kinetic, 1e-10);
  EXPECT_NEAR(s.floor, s.weight, 1e-3 * s.weight);
}

TEST(StaticEquilibrium, WallReactionsAddUpToTheWeightWithFrictionalWalls) {
  // Frictional side walls carry part of the load (Janssen), but all walls together carry the weight.
  const Settled s = settle_column(-1.0);
  EXPECT_LT(s.kinetic, 1e-10);
  EXPECT_NEAR(s.all_walls, s.weight, 1e-3 * s.weight);
  EXPECT_GT(std::abs(s.floor - s.weight), 1e-3 * s.weight);
}

TEST(NeighbourSearch, CellGridFindsExactlyTheBruteForcePairs) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    GenerationParams gen;
    gen.distribution = {kD50, kSigma, kRMin, kRMax};
    gen.seed = seed;
    gen.arrangement = Arrangement::random;
    gen.region_min = {0, 0, 0};
    gen.region_max = {10e-3, 7e-3, 9e-3};
    gen.count = 400;
    std::vector<Vec3> x;
    std::vector<double> r;
    RadiusSampler jitter(gen.distribution, seed + 100);
    for (const ParticleInit& p : generate_particles(gen)) {
      // Shift by up to a radius so that some pairs overlap, as in a compressed bed.
      x.push_back(p.position +
                  p.radius * Vec3{jitter.uniform() - 0.5, jitter.uniform() - 0.5, jitter.uniform() - 0.5});
      r.push_back(p.radius);
    }
    for (double margin : {0.0, 1e-4, 5e-4}) {
      const PairList reference = build_pair_list_brute_force(x, r, margin);
      for (int threads : {1, 2}) {
        PairList list;
        build_pair_list(x, r, margin, threads, list);
        EXPECT_EQ(list.offsets, reference.offsets) << "seed " << seed << " margin " << margin;
        EXPECT_EQ(list.partners, reference.partners) << "seed " << seed << " margin " << margin;
      }
      EXPECT_GT(reference.n_pairs(), 0u);
    }
  }
}

TEST(NeighbourSearch, EachPhaseIsSplitByItsOwnWork) {
  // Ten slabs, the first one heavier (a floor's wall layer): work 5, then 4 for each of the others.
  std::vector<double> prefix{0.0};
  for (int s = 0; s < 10; ++s) prefix.push_back(prefix.back() + (s == 0 ? 5.0 : 4.0));
  // Even phase (slabs 0, 2, 4, 6, 8: 5 + 4 x 4 = 21): thread 0 takes slabs 0 and 2 (9, nearer half than 13).
  EXPECT_EQ(phase_slab_boundary(prefix, 0, 0, 2), 0u);
  EXPECT_EQ(phase_slab_boundary(prefix, 0, 1, 2), 4u);
  EXPECT_EQ(phase_slab_boundary(prefix, 0, 2, 2), 10u);
  // Odd phase (1, 3, 5, 7, 9: 20): 8 and 12 lie equally near 10, the lower boundary wins.
  EXPECT_EQ(phase_slab_boundary(prefix, 1, 0, 2), 1u);
  EXPECT_EQ(phase_slab_boundary(prefix, 1, 1, 2), 5u);
  EXPECT_EQ(phase_slab_boundary(prefix, 1, 2, 2), 10u);
  // Any team: boundaries of the phase's parity, not decreasing, every slab of the phase in exactly one run.
  for (int n : {1, 2, 3, 4, 7}) {
    for (int parity : {0, 1}) {
      std::size_t previous = phase_slab_boundary(prefix, parity, 0, n), covered = 0;
      for (int k = 1; k <= n; ++k) {
        const std::size_t b = phase_slab_boundary(prefix, parity, k, n);
        EXPECT_GE(b, previous) << "n " << n << " parity " << parity << " k " << k;
        if (k < n && b < 10) EXPECT_EQ(b % 2, static_cast<std::size_t>(parity));
        for (std::size_t s = previous; s < b; s += 2) ++covered;
        previous = b;
      }
      EXPECT_EQ(covered, 5u) << "n " << n << " parity " << parity;
    }
  }
}

struct Snapshot {
  std::vector<Vec3> x, v, w;
  EnergyLedger ledger;
  std::size_t n_slabs = 0;
};

Snapshot run_powder(int threads, double skin, int steps) {
  const Vec3 lo{0, 0, 0}, hi{10e-3, 10e-3, 10e-3};
  DemParams params = make_params(make_law(0.4, 0.4), 2.5e-6, {0, 0, -9.81}, skin);
  params.n_threads = threads;
  DemSystem system(params, make_store(gas(400, lo, hi, 0.2)), make_box(lo, hi));
  for (int s = 0; s < steps; ++s) system.step();
  return {system.particles().position, system.particles().velocity, system.particles().angular_velocity,
          system.energy(), system.n_slabs()};
}

TEST(Determinism, ResultsAreBitIdenticalForAnyThreadCount) {
  const Snapshot one = run_powder(1, 1e-4, 3000);
  const Snapshot two = run_powder(2, 1e-4, 3000);
  const Snapshot again = run_powder(2, 1e-4, 3000);
  EXPECT_GT(one.n_slabs, 3u);  // so that two threads really share the work
  EXPECT_TRUE(one.x == two.x && one.v == two.v && one.w == two.w);
  EXPECT_TRUE(two.x == again.x && two.v == again.v);
  EXPECT_EQ(one.ledger.dissipated_friction, two.ledger.dissipated_friction);
}

/// Positions by particle id (the engine keeps particles in its own, spatially sorted order).
std::vector<Vec3> by_id(const DemSystem& system) {
  std::vector<Vec3> out(system.particles().size());
  for (Index i = 0; i < system.particles().size(); ++i)
    out[system.particles().id[i]] = system.particles().position[i];
  return out;
}

TEST(Determinism, SkinAndParticleOrderChangeOnlyRoundOff) {
  // A different skin rebuilds (and re-sorts) at other steps, and a reversed input order starts from another
  // numbering: both only change the order of floating-point sums, so trajectories agree to round-off over a
  // short run (DEM is chaotic, so over long runs such differences grow).
  const Vec3 lo{0, 0, 0}, hi{10e-3, 10e-3, 10e-3};
  const std::vector<ParticleInit> inits = gas(400, lo, hi, 0.2);
  std::vector<ParticleInit> reversed(inits.rbegin(), inits.rend());
  auto run = [&](double skin, const std::vector<ParticleInit>& order) {
    DemSystem system(make_params(make_law(0.4, 0.4), 2.5e-6, {0, 0, -9.81}, skin), make_store(order),
                     make_box(lo, hi));
    for (int s = 0; s < 400; ++s) system.step();
    return by_id(system);
  };
  const std::vector<Vec3> reference = run(1e-4, inits);
  for (const auto& other : {run(2e-5, inits), run(3e-4, inits), run(1e-4, reversed)}) {
    double worst = 0.0;
    for (std::size_t k = 0; k < reference.size(); ++k) worst = std::max(worst, norm(other[k] - reference[k]));
    EXPECT_LT(worst, 1e-12);  // [m], against displacements of ~0.2 mm over the run
  }
}

TEST(Generation, TruncatedLogNormalHasRequestedMedianAndBounds) {
  SizeDistribution d{kD50, kSigma, kRMin, kRMax};
  RadiusSampler sample(d, 42);
  std::vector<double> diameters;
  for (int k = 0; k < 20001; ++k) diameters.push_back(2.0 * sample());
  std::nth_element(diameters.begin(), diameters.begin() + 10000, diameters.end());
  // These cut-offs are the D10/D90 percentiles, symmetric in ln D, so the median stays D50.
  EXPECT_NEAR(diameters[10000], kD50, 0.01 * kD50);
  for (double dd : diameters) {
    EXPECT_GE(dd, 2.0 * kRMin);
    EXPECT_LE(dd, 2.0 * kRMax);
  }
  EXPECT_NEAR(normal_quantile(normal_cdf(1.2345)), 1.2345, 1e-12);
}

}  // namespace
}  // namespace pdamp::dem

namespace pdamp::dem {
namespace {

TEST(BatchKernel, AgreesWithScalarReferenceKernel) {
  // The SIMD batch kernel and the scalar reference evaluate the same law; only the order of a few sums
  // differs.
  const Vec3 lo{0, 0, 0}, hi{10e-3, 10e-3, 10e-3};
  GenerationParams gen;
  gen.distribution = {1.0e-3, 0.2707, 0.353414e-3, 0.707385e-3};
  gen.seed = 11;
  gen.arrangement = Arrangement::random;
  gen.region_min = lo;
  gen.region_max = hi;
  gen.count = 400;
  gen.random_velocity = 0.3;
  const std::vector<ParticleInit> inits = generate_particles(gen);
  auto run = [&](bool batch) {
    DemSystem system(testing::make_params(testing::make_law(0.4, 0.4), 2.5e-6, {0, 0, -9.81}),
                     testing::make_store(inits), testing::make_box(lo, hi));
    system.use_batch_kernel(batch);
    for (int s = 0; s < 400; ++s) system.step();
    std::vector<Vec3> x(system.particles().size());
    for (Index i = 0; i < system.particles().size(); ++i)
      x[system.particles().id[i]] = system.particles().position[i];
    return std::make_pair(x, system.energy());
  };
  const auto [x_batch, e_batch] = run(true);
  const auto [x_reference, e_reference] = run(false);
  double worst = 0.0;
  for (std::size_t k = 0; k < x_batch.size(); ++k) worst = std::max(worst, norm(x_batch[k] - x_reference[k]));
  EXPECT_LT(worst, 1e-12);  // [m]
  EXPECT_GT(e_reference.dissipated_friction, 0.0);
  EXPECT_NEAR(e_batch.dissipated_normal, e_reference.dissipated_normal, 1e-9 * e_reference.dissipated_normal);
  EXPECT_NEAR(e_batch.dissipated_friction, e_reference.dissipated_friction,
              1e-9 * e_reference.dissipated_friction);
}

}  // namespace
}  // namespace pdamp::dem

#include <limits>
#include <random>

#include "dem/contact_batch.hpp"

namespace pdamp::dem {
namespace {

/// Random chunks of pairs in every regime (apart, new contact, sticking, sliding, separating, a history
/// tilted out of the tangent plane), evaluated by a chunk kernel and lane by lane by evaluate_contact.
template <typename Kernel>
void expect_chunk_kernel_matches_reference(Kernel kernel) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const ContactLaw law = testing::make_law(0.4, 0.4);
  const double dt = 2.5e-6;
  constexpr int kParticles = 2 * kPairLanes;
  std::vector<double> x(3 * kParticles), v(3 * kParticles), w(3 * kParticles), r(kParticles);
  int regimes[4] = {0, 0, 0, 0};  // apart, sticking, sliding, separated during the step
  for (int trial = 0; trial < 400; ++trial) {
    alignas(64) Index owner[kPairLanes], partner[kPairLanes];
    alignas(64) double damping[kPairLanes], gtx[kPairLanes], gty[kPairLanes], gtz[kPairLanes];
    alignas(64) double ftx[kPairLanes], fty[kPairLanes], ftz[kPairLanes], repulsion[kPairLanes],
        gap[kPairLanes];
    std::vector<ContactHistory> before(kPairLanes);
    for (int l = 0; l < kPairLanes; ++l) {
      const int a = 2 * l, b = 2 * l + 1;
      owner[l] = static_cast<Index>(a), partner[l] = static_cast<Index>(b);
      r[a] = 0.5e-3 * (1.0 + 0.4 * uniform(rng)), r[b] = 0.5e-3 * (1.0 + 0.4 * uniform(rng));
      Vec3 n{uniform(rng), uniform(rng), uniform(rng)};
      n = (1.0 / norm(n)) * n;
      const double g = 2e-5 * uniform(rng);  // overlaps up to 2 % of D50, or apart
      for (int c = 0; c < 3; ++c) {
        x[3 * a + c] = 1e-3 * uniform(rng);
        x[3 * b + c] = x[3 * a + c] + (r[a] + r[b] + g) * n[c];
        v[3 * a + c] = 0.05 * uniform(rng), v[3 * b + c] = 0.05 * uniform(rng);
        w[3 * a + c] = 50.0 * uniform(rng), w[3 * b + c] = 50.0 * uniform(rng);
      }
      damping[l] = normal_damping(law, 0.5 * 4.0e-6);
      ContactHistory h;
      if (uniform(rng) > -0.4) {  // was in contact at the last step
        h.touching = 1;
        h.gap = std::min(g + 1e-7 * uniform(rng), -1e-10);  // touching means gap <= 0
        h.repulsion = 0.1 * (1.0 + uniform(rng));
        const double scale = uniform(rng) > 0.0 ? 1e-5 : 1e-8;  // large ones slide
        h.tangential = {scale * uniform(rng), scale * uniform(rng), scale * uniform(rng)};
        h.tangential_force = {0.01 * uniform(rng), 0.01 * uniform(rng), 0.01 * uniform(rng)};
      }
      if (!h.touching) {  // the kernel takes the gap at the last step from the history, touching or not
        Vec3 d_before;
        for (int c = 0; c < 3; ++c)
          d_before[c] = x[3 * b + c] - x[3 * a + c] - dt * (v[3 * b + c] - v[3 * a + c]);
        h.gap = norm(d_before) - (r[a] + r[b]);
      }
      before[l] = h;
      gtx[l] = h.tangential.x, gty[l] = h.tangential.y, gtz[l] = h.tangential.z;
      ftx[l] = h.tangential_force.x, fty[l] = h.tangential_force.y, ftz[l] = h.tangential_force.z;
      repulsion[l] = h.repulsion, gap[l] = h.gap;
    }
    const ParticleArrays arrays{x.data(), v.data(), w.data(), r.data()};
    ChunkResult out;
    const unsigned mask =
        kernel(arrays, PairChunk{owner, partner, damping, gtx, gty, gtz, ftx, fty, ftz, repulsion, gap}, law,
               dt, out);
    for (int l = 0; l < kPairLanes; ++l) {
      const Index a = owner[l], b = partner[l];
      const Vec3 xa{x[3 * a], x[3 * a + 1], x[3 * a + 2]}, xb{x[3 * b], x[3 * b + 1], x[3 * b + 2]};
      const Vec3 va{v[3 * a], v[3 * a + 1], v[3 * a + 2]}, vb{v[3 * b], v[3 * b + 1], v[3 * b + 2]};
      const Vec3 wa{w[3 * a], w[3 * a + 1], w[3 * a + 2]}, wb{w[3 * b], w[3 * b + 1], w[3 * b + 2]};
      const Vec3 d = xb - xa;
      const double dist = norm(d), touch = r[a] + r[b];
      ContactGeometry geo;
      geo.normal = (1.0 / dist) * d;
      geo.gap = dist - touch;
      geo.lever_i = r[a] + 0.5 * geo.gap;
      geo.lever_j = r[b] + 0.5 * geo.gap;
      geo.relative_velocity =
          va - vb + cross(wa, geo.lever_i * geo.normal) + cross(wb, geo.lever_j * geo.normal);
      geo.relative_spin = wa - wb;
      geo.damping = damping[l];
      ContactHistory h = before[l];
      const double gap_before = h.touching ? h.gap : norm(d - dt * (vb - va)) - touch;
      const ContactResult ref = evaluate_contact<false, false, true>(geo, law, h, nullptr, gap_before, dt);
      const bool touches = geo.gap <= 0.0;
      ASSERT_EQ(((mask >> l) & 1u) != 0, touches) << "lane " << l;
      ASSERT_EQ(gap[l] <= 0.0, touches);
      EXPECT_NEAR(gap[l], geo.gap, 16.0 * std::numeric_limits<double>::epsilon() * touch) << "stored gap";
      if (!touches) ++regimes[before[l].touching ? 3 : 0];
      if (touches) ++regimes[norm(h.tangential_force) < 0.999 * law.friction * h.repulsion ? 1 : 2];
      auto near = [](double got, double want, double scale) { return std::abs(got - want) <= 1e-11 * scale; };
      const double f_scale = 1e-12 + norm(ref.force_on_i), t_scale = 1e-15 + norm(ref.torque_on_i);
      EXPECT_TRUE(near(out.fx[l], ref.force_on_i.x, f_scale) && near(out.fy[l], ref.force_on_i.y, f_scale) &&
                  near(out.fz[l], ref.force_on_i.z, f_scale))
          << "force, lane " << l;
      EXPECT_TRUE(near(out.tix[l], ref.torque_on_i.x, t_scale) &&
                  near(out.tjz[l], ref.torque_on_j.z, t_scale));
      const double g_scale = 1e-20 + norm(h.tangential);
      EXPECT_TRUE(near(gtx[l], h.tangential.x, g_scale) && near(gty[l], h.tangential.y, g_scale) &&
                  near(gtz[l], h.tangential.z, g_scale))
          << "tangential history, lane " << l;
      EXPECT_TRUE(near(repulsion[l], h.repulsion, 1e-12 + h.repulsion));
      // The normal dissipation is a small difference of the stored energies k g^2 / 2 before and after: its
      // rounding is set by the rounding of the gaps, which are computed from distances of order r_i + r_j.
      const double e_scale = 1e-18 + std::abs(ref.dissipated.normal) + std::abs(ref.dissipated.friction);
      const double gap_rounding = 16.0 * std::numeric_limits<double>::epsilon() * touch;
      const double normal_rounding = (law.normal_stiffness * (std::abs(geo.gap) + std::abs(gap_before)) +
                                      before[l].repulsion + h.repulsion) *
                                     gap_rounding;
      EXPECT_LE(std::abs(out.dissipated_normal[l] - ref.dissipated.normal), 1e-11 * e_scale + normal_rounding)
          << "lane " << l;
      EXPECT_TRUE(near(out.dissipated_friction[l], ref.dissipated.friction, e_scale)) << "lane " << l;
    }
  }
  // Every regime was exercised.
  for (int k = 0; k < 4; ++k) EXPECT_GT(regimes[k], 50) << "regime " << k;
}

TEST(PairChunkKernel, PortableFormMatchesReferenceLawLaneByLane) {
  expect_chunk_kernel_matches_reference(evaluate_pair_chunk_portable<true>);
}

TEST(PairChunkKernel, Avx512FormMatchesReferenceLawLaneByLane) {
#if PDAMP_PAIR_KERNEL_AVX512
  expect_chunk_kernel_matches_reference(evaluate_pair_chunk_avx512<true>);
#else
  GTEST_SKIP() << "built without AVX-512";
#endif
}

}  // namespace
}  // namespace pdamp::dem

namespace pdamp::dem {
namespace {

/// The general chunk kernel (adhesion, rolling resistance) lane by lane against evaluate_contact, on random
/// pairs in every regime: apart, sticking, sliding, separating, held in the adhesive tail, snapping off, and
/// rolling that sticks or slips. Each regime must occur more than 50 times.
template <bool kAdhesion, bool kRolling, bool kAvx512>
void expect_general_kernel_matches_reference() {
  std::mt19937_64 rng(kAdhesion * 2 + kRolling + 7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  ContactLaw law = testing::make_law(0.4, 0.4);
  if (kAdhesion) law.surface_energy = 0.34, law.adhesion_distance = 1.4e-5;
  if (kRolling) law.rolling_friction = 0.1;
  const double dt = 2.5e-6;
  constexpr int kParticles = 2 * kPairLanes;
  std::vector<double> x(3 * kParticles), v(3 * kParticles), w(3 * kParticles), r(kParticles);
  // apart, sticking, sliding, separated, adhesive tail, snap-off, rolling sticks, rolling slips
  int regimes[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int trial = 0; trial < 600; ++trial) {
    alignas(64) Index owner[kPairLanes], partner[kPairLanes];
    alignas(64) double damping[kPairLanes], col[14][kPairLanes];
    alignas(64) std::uint8_t engaged[kPairLanes];
    std::vector<ContactHistory> before(kPairLanes);
    std::vector<RollingHistory> rolling_before(kPairLanes);
    for (int l = 0; l < kPairLanes; ++l) {
      const int a = 2 * l, b = 2 * l + 1;
      owner[l] = static_cast<Index>(a), partner[l] = static_cast<Index>(b);
      r[a] = 0.5e-3 * (1.0 + 0.4 * uniform(rng)), r[b] = 0.5e-3 * (1.0 + 0.4 * uniform(rng));
      Vec3 n{uniform(rng), uniform(rng), uniform(rng)};
      n = (1.0 / norm(n)) * n;
      // overlaps up to 2 % of D50, or apart; with adhesion often inside or just beyond the tail
      const double g =
          kAdhesion && uniform(rng) > 0.3 ? 2e-5 * (0.5 + 0.6 * uniform(rng)) : 2e-5 * uniform(rng);
      for (int c = 0; c < 3; ++c) {
        x[3 * a + c] = 1e-3 * uniform(rng);
        x[3 * b + c] = x[3 * a + c] + (r[a] + r[b] + g) * n[c];
        v[3 * a + c] = 0.05 * uniform(rng), v[3 * b + c] = 0.05 * uniform(rng);
        w[3 * a + c] = 50.0 * uniform(rng), w[3 * b + c] = 50.0 * uniform(rng);
      }
      damping[l] = normal_damping(law, 0.5 * 4.0e-6);
      ContactHistory h;
      RollingHistory roll;
      if (uniform(rng) > -0.4) {  // was in contact at the last step
        h.touching = 1;
        h.gap = std::min(g + 1e-7 * uniform(rng), -1e-10);
        h.repulsion = 0.1 * (1.0 + uniform(rng));
        const double scale = uniform(rng) > 0.0 ? 1e-5 : 1e-8;  // large ones slide
        h.tangential = {scale * uniform(rng), scale * uniform(rng), scale * uniform(rng)};
        h.tangential_force = {0.01 * uniform(rng), 0.01 * uniform(rng), 0.01 * uniform(rng)};
        const double angle = uniform(rng) > 0.0 ? 1e-1 : 1e-5;  // large ones roll and slip
        roll.angle = {angle * uniform(rng), angle * uniform(rng), angle * uniform(rng)};
        roll.torque = {1e-6 * uniform(rng), 1e-6 * uniform(rng), 1e-6 * uniform(rng)};
      }
      if (kAdhesion) h.engaged = h.touching || uniform(rng) > 0.0;  // touched before, still in range
      if (!h.touching) {
        Vec3 d_before;
        for (int c = 0; c < 3; ++c)
          d_before[c] = x[3 * b + c] - x[3 * a + c] - dt * (v[3 * b + c] - v[3 * a + c]);
        h.gap = norm(d_before) - (r[a] + r[b]);
        if (kAdhesion && h.engaged && h.gap <= 0.0) h.gap = 1e-9;  // engaged apart: in the tail
      }
      before[l] = h;
      rolling_before[l] = roll;
      const double values[14] = {
          h.tangential.x,       h.tangential.y, h.tangential.z, h.tangential_force.x, h.tangential_force.y,
          h.tangential_force.z, h.repulsion,    h.gap,          roll.angle.x,         roll.angle.y,
          roll.angle.z,         roll.torque.x,  roll.torque.y,  roll.torque.z};
      for (int c = 0; c < 14; ++c) col[c][l] = values[c];
      engaged[l] = h.engaged;
    }
    const ParticleArrays arrays{x.data(), v.data(), w.data(), r.data()};
    PairChunk chunk{owner, partner, damping, col[0], col[1], col[2], col[3], col[4], col[5], col[6], col[7]};
    chunk.engaged = engaged;
    chunk.rax = col[8], chunk.ray = col[9], chunk.raz = col[10];
    chunk.rmx = col[11], chunk.rmy = col[12], chunk.rmz = col[13];
    ChunkResult out;
    unsigned mask = 0;
    if constexpr (kAvx512) {
#if PDAMP_PAIR_KERNEL_AVX512
      mask = evaluate_pair_chunk_general_avx512<kAdhesion, kRolling, true>(arrays, chunk, law, dt, out);
#endif
    } else {
      mask = evaluate_pair_chunk_general<kAdhesion, kRolling, true>(arrays, chunk, law, dt, out);
    }
    for (int l = 0; l < kPairLanes; ++l) {
      const Index a = owner[l], b = partner[l];
      const Vec3 xa{x[3 * a], x[3 * a + 1], x[3 * a + 2]}, xb{x[3 * b], x[3 * b + 1], x[3 * b + 2]};
      const Vec3 va{v[3 * a], v[3 * a + 1], v[3 * a + 2]}, vb{v[3 * b], v[3 * b + 1], v[3 * b + 2]};
      const Vec3 wa{w[3 * a], w[3 * a + 1], w[3 * a + 2]}, wb{w[3 * b], w[3 * b + 1], w[3 * b + 2]};
      const Vec3 d = xb - xa;
      const double dist = norm(d), touch = r[a] + r[b];
      ContactGeometry geo;
      geo.normal = (1.0 / dist) * d;
      geo.gap = dist - touch;
      geo.lever_i = r[a] + 0.5 * geo.gap;
      geo.lever_j = r[b] + 0.5 * geo.gap;
      geo.relative_velocity =
          va - vb + cross(wa, geo.lever_i * geo.normal) + cross(wb, geo.lever_j * geo.normal);
      geo.relative_spin = wa - wb;
      geo.damping = damping[l];
      geo.effective_radius = r[a] * r[b] / touch;
      ContactHistory h = before[l];
      RollingHistory roll = rolling_before[l];
      const ContactResult ref =
          evaluate_contact<kAdhesion, kRolling, true>(geo, law, h, &roll, before[l].gap, dt);
      const bool touches = geo.gap <= 0.0;
      ASSERT_EQ(((mask >> l) & 1u) != 0, touches || h.engaged != 0) << "lane " << l;
      if (kAdhesion) ASSERT_EQ(engaged[l], h.engaged) << "lane " << l;
      if (!touches) ++regimes[before[l].touching ? 3 : 0];
      if (touches) ++regimes[norm(h.tangential_force) < 0.999 * law.friction * h.repulsion ? 1 : 2];
      if (!touches && h.engaged) ++regimes[4];
      if (!touches && before[l].engaged && !h.engaged) ++regimes[5];
      if (touches && kRolling)
        ++regimes[norm(roll.torque) < 0.999 * law.rolling_friction * geo.effective_radius * h.repulsion ? 6
                                                                                                        : 7];
      auto near = [](double got, double want, double scale) { return std::abs(got - want) <= 1e-11 * scale; };
      // Rounding that no order of operations avoids: the gap, a difference of distances of order r_i + r_j,
      // is rounded to about 16 eps (r_i + r_j), which the adhesive tail's slope F_po / d_adh turns into a
      // force; the spin's tangential part, s - (s . n) n, to about eps |s|, which the rolling spring turns
      // into a torque over a step.
      const double gap_rounding = 16.0 * std::numeric_limits<double>::epsilon() * touch;
      const double tail_slope =
          kAdhesion ? 4.0 * 3.15 * law.surface_energy * geo.effective_radius / law.adhesion_distance : 0.0;
      const double spin = norm(geo.relative_spin);
      const double k_r = law.tangential_stiffness * geo.effective_radius * geo.effective_radius;
      const double f_scale = 1e-12 + norm(ref.force_on_i) + 1e11 * tail_slope * gap_rounding;
      const double t_scale = 1e-15 + norm(ref.torque_on_i) + (kRolling ? k_r * dt * spin : 0.0);
      EXPECT_TRUE(near(out.fx[l], ref.force_on_i.x, f_scale) && near(out.fy[l], ref.force_on_i.y, f_scale) &&
                  near(out.fz[l], ref.force_on_i.z, f_scale))
          << "force, lane " << l;
      EXPECT_TRUE(
          near(out.tix[l], ref.torque_on_i.x, t_scale) && near(out.tiy[l], ref.torque_on_i.y, t_scale) &&
          near(out.tjz[l], ref.torque_on_j.z, t_scale - norm(ref.torque_on_i) + norm(ref.torque_on_j)))
          << "torque, lane " << l;
      // The history advances by dt v_T, v_T = v_rel - (v_rel . n) n: when the normal part dominates, the
      // difference is rounded to about eps |v_rel| in each form, whatever the order of its operations.
      const double g_scale = 1e-20 + norm(h.tangential) + dt * norm(geo.relative_velocity);
      EXPECT_TRUE(near(col[0][l], h.tangential.x, g_scale) && near(col[1][l], h.tangential.y, g_scale) &&
                  near(col[2][l], h.tangential.z, g_scale))
          << "tangential history, lane " << l;
      if (kRolling) {
        const double a_scale = 1e-20 + norm(roll.angle) + dt * spin;
        const double m_scale = 1e-20 + norm(roll.torque) + k_r * dt * spin;
        EXPECT_TRUE(near(col[8][l], roll.angle.x, a_scale) && near(col[10][l], roll.angle.z, a_scale) &&
                    near(col[11][l], roll.torque.x, m_scale) && near(col[13][l], roll.torque.z, m_scale))
            << "rolling history, lane " << l;
      }
      const double e_scale = 1e-18 + std::abs(ref.dissipated.normal) + std::abs(ref.dissipated.friction) +
                             std::abs(ref.dissipated.rolling) + std::abs(ref.dissipated.adhesion);
      const double rounding =
          (law.normal_stiffness * (std::abs(geo.gap) + std::abs(before[l].gap)) + before[l].repulsion +
           h.repulsion + (kAdhesion ? 4.0 * 3.15 * law.surface_energy * geo.effective_radius : 0.0)) *
          gap_rounding;
      EXPECT_LE(std::abs(out.dissipated_normal[l] - ref.dissipated.normal), 1e-11 * e_scale + rounding)
          << "lane " << l;
      EXPECT_TRUE(near(out.dissipated_friction[l], ref.dissipated.friction, e_scale)) << "lane " << l;
      if (kRolling)
        EXPECT_TRUE(near(out.dissipated_rolling[l], ref.dissipated.rolling, e_scale)) << "lane " << l;
      if (kAdhesion)
        EXPECT_LE(std::abs(out.dissipated_adhesion[l] - ref.dissipated.adhesion), 1e-11 * e_scale + rounding)
            << "lane " << l;
    }
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(regimes[k], 50) << "regime " << k;
  if (kAdhesion) {
    EXPECT_GT(regimes[4], 50);
    EXPECT_GT(regimes[5], 50);
  }
  if (kRolling) {
    EXPECT_GT(regimes[6], 50);
    EXPECT_GT(regimes[7], 50);
  }
}

TEST(PairChunkKernel, GeneralFormMatchesReferenceLawLaneByLane) {
  expect_general_kernel_matches_reference<false, false, false>();
  expect_general_kernel_matches_reference<true, false, false>();
  expect_general_kernel_matches_reference<false, true, false>();
  expect_general_kernel_matches_reference<true, true, false>();
}

#if PDAMP_PAIR_KERNEL_AVX512
TEST(PairChunkKernel, GeneralAvx512FormMatchesReferenceLawLaneByLane) {
  expect_general_kernel_matches_reference<false, false, true>();
}
TEST(PairChunkKernel, GeneralAvx512FormWithAdhesionMatchesReferenceLawLaneByLane) {
  expect_general_kernel_matches_reference<true, false, true>();
}
TEST(PairChunkKernel, GeneralAvx512FormWithRollingMatchesReferenceLawLaneByLane) {
  expect_general_kernel_matches_reference<false, true, true>();
}
TEST(PairChunkKernel, GeneralAvx512FormWithAdhesionAndRollingMatchesReferenceLawLaneByLane) {
  expect_general_kernel_matches_reference<true, true, true>();
}
#endif

// The engine with the general chunk kernel against the scalar reference kernel, on a cohesive bed that
// resists rolling: the same trajectories to round-off and the same dissipation by kind.
TEST(BatchKernel, GeneralKernelAgreesWithScalarReferenceOnACohesiveRollingBed) {
  const Vec3 lo{0, 0, 0}, hi{10e-3, 10e-3, 10e-3};
  GenerationParams gen;
  gen.distribution = {1.0e-3, 0.2707, 0.353414e-3, 0.707385e-3};
  gen.seed = 12;
  gen.arrangement = Arrangement::random;
  gen.region_min = lo;
  gen.region_max = hi;
  gen.count = 400;
  gen.random_velocity = 0.3;
  const std::vector<ParticleInit> inits = generate_particles(gen);
  ContactLaw law = testing::make_law(0.4, 0.4);
  law.surface_energy = 0.34;
  law.adhesion_distance = 1.4e-5;
  law.rolling_friction = 0.1;
  auto run = [&](bool batch) {
    DemSystem system(testing::make_params(law, 2.5e-6, {0, 0, -9.81}), testing::make_store(inits),
                     testing::make_box(lo, hi));
    system.use_batch_kernel(batch);
    for (int s = 0; s < 400; ++s) system.step();
    std::vector<Vec3> x(system.particles().size());
    for (Index i = 0; i < system.particles().size(); ++i)
      x[system.particles().id[i]] = system.particles().position[i];
    return std::make_pair(x, system.energy());
  };
  const auto [x_batch, e_batch] = run(true);
  const auto [x_reference, e_reference] = run(false);
  double worst = 0.0;
  for (std::size_t k = 0; k < x_batch.size(); ++k) worst = std::max(worst, norm(x_batch[k] - x_reference[k]));
  EXPECT_LT(worst, 1e-12);  // [m]
  EXPECT_GT(e_reference.dissipated_rolling, 0.0);
  EXPECT_GT(e_reference.dissipated_adhesion, 0.0);
  for (auto [got, want] : {std::pair{e_batch.dissipated_normal, e_reference.dissipated_normal},
                           std::pair{e_batch.dissipated_friction, e_reference.dissipated_friction},
                           std::pair{e_batch.dissipated_rolling, e_reference.dissipated_rolling},
                           std::pair{e_batch.dissipated_adhesion, e_reference.dissipated_adhesion}})
    EXPECT_NEAR(got, want, 1e-9 * std::abs(want));
  EXPECT_LT(std::abs(e_batch.closure()), 1e-3 * e_batch.dissipated_total());
}

}  // namespace
}  // namespace pdamp::dem

namespace pdamp::dem {
namespace {

// The largest overlap read from the stored gaps after a step equals the one the geometry gives (to
// round-off), through a dense, settling bed (pairs and walls), step after step.
TEST(MaxOverlap, FromStoredGapsEqualsTheGeometrysAfterEveryStep) {
  const ContactLaw law = make_law(0.4, 0.4);
  DemParams params = make_params(law, 2.5e-6, {0, 0, -9.81});
  DemSystem system(params, make_store(gas(300, {0, 0, 0.0004}, {0.006, 0.006, 0.012}, 0.3)),
                   make_box({0, 0, 0}, {0.006, 0.006, 0.02}));
  double largest = 0.0;
  for (int s = 0; s < 3000; ++s) {
    system.step();
    if (s % 50 == 0) {
      // The kernels form the gap in another order than the geometry does: equal to round-off of the positions
      // (1e-3 m x 1e-16), measured 2e-19 m.
      EXPECT_NEAR(system.max_overlap_evaluated(), system.max_overlap(), 1e-17) << "step " << s;
      largest = std::max(largest, system.max_overlap());
    }
  }
  EXPECT_GT(largest, 1e-7);  // the bed did collide
}

// An engine given another's archived state steps on bit for bit, whatever its own history was: here a fresh
// engine built from the initial particles takes the state of one that has run 1,500 steps.
TEST(Archive, AnEngineGivenAnArchivedStateStepsOnBitForBit) {
  ContactLaw law = make_law(0.4, 0.4);
  law.surface_energy = 0.085;
  law.adhesion_distance = 1e-5;
  law.rolling_friction = 0.1;
  const DemParams params = make_params(law, 2.5e-6, {0, 0, -9.81});
  const std::vector<ParticleInit> start = gas(300, {0, 0, 0.0004}, {0.006, 0.006, 0.010}, 0.3);
  DemSystem reference(params, make_store(start), make_box({0, 0, 0}, {0.006, 0.006, 0.02}));
  for (int s = 0; s < 1500; ++s) reference.step();
  std::stringstream buffer;
  ArchiveWriter writer(buffer);
  reference.archive_state(writer);
  DemSystem resumed(params, make_store(start), make_box({0, 0, 0}, {0.006, 0.006, 0.02}));
  ArchiveReader reader(buffer, "buffer");
  resumed.archive_state(reader);
  for (int s = 0; s < 1500; ++s) reference.step(), resumed.step();
  EXPECT_TRUE(reference.particles().position == resumed.particles().position);
  EXPECT_TRUE(reference.particles().angular_velocity == resumed.particles().angular_velocity);
  EXPECT_EQ(reference.energy().dissipated_friction, resumed.energy().dissipated_friction);
  EXPECT_EQ(reference.energy().dissipated_rolling, resumed.energy().dissipated_rolling);
  EXPECT_GT(reference.n_list_builds(), 2);
  // A reader meeting another layout names the field.
  std::stringstream other;
  ArchiveWriter other_writer(other);
  double x = 1.0;
  other_writer("something.else", x);
  ArchiveReader other_reader(other, "other.bin");
  try {
    resumed.archive_state(other_reader);
    ADD_FAILURE() << "another layout was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("expected field 'particle.position', found 'something.else'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pdamp::dem
