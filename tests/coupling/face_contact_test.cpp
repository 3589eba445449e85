// Particle-face contacts on their own (docs/model.md section 4): the closest-point projection on bilinear
// quads, one contact per physical contact at edges and corners with a continuous force across them, two
// contacts in a concave corner, and evaluations that do not advance the histories until committed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "coupling/face_contact.hpp"
#include "dem/dem_system.hpp"
#include "fem/mesh.hpp"

namespace pdamp::coupling {
namespace {

constexpr double kDensity = 8000.0;
constexpr double kStiffness = 5642.0;
constexpr double kDt = 2.5e-6;

dem::ContactLaw make_law(double friction) {
  dem::ContactLaw law;
  law.normal_stiffness = kStiffness;
  law.tangential_stiffness = dem::tangential_stiffness_from_poisson(kStiffness, 0.27);
  law.damping_factor = dem::damping_factor_from_restitution(0.4);
  law.friction = friction;
  return law;
}

FaceContactField make_field(const fem::Mesh& mesh, const std::string& set, double friction) {
  FaceContactParams params;
  params.law = make_law(friction);
  params.dt = kDt;
  params.margin = 1e-4;
  return FaceContactField(make_interface(mesh, mesh.face_set(set)), params);
}

dem::ParticleStore one_particle(Vec3 x, double r, Vec3 v = {}) {
  dem::ParticleStore store;
  dem::ParticleInit init;
  init.id = 7;
  init.position = x;
  init.velocity = v;
  init.radius = r;
  store.add(init, kDensity);
  return store;
}

TEST(QuadProjection, MatchesDenseSamplingOnAWarpedQuad) {
  // A non-planar, non-parallelogram quad; the closest point against a dense sampling of the patch refined
  // locally.
  const std::array<Vec3, 4> x{Vec3{0, 0, 0}, Vec3{1.2, -0.1, 0.2}, Vec3{1.0, 1.1, -0.15},
                              Vec3{-0.1, 0.9, 0.1}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.8, 2.0);
  int interior = 0, boundary = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 p{u(rng), u(rng), 0.6 * u(rng)};
    const QuadProjection q = project_on_quad(x, p);
    double best = INFINITY, bxi = 0, beta = 0;
    for (int a = 0; a <= 200; ++a)
      for (int b = 0; b <= 200; ++b) {
        const double xi = -1.0 + 0.01 * a, eta = -1.0 + 0.01 * b;
        const double d2 = norm2(quad_point(x, xi, eta) - p);
        if (d2 < best) best = d2, bxi = xi, beta = eta;
      }
    for (double h = 0.01; h > 1e-10; h *= 0.5) {  // local refinement on ever finer 3 x 3 stencils
      const double cx = bxi, ce = beta;
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b) {
          const double xi = std::clamp(cx + a * h, -1.0, 1.0), eta = std::clamp(ce + b * h, -1.0, 1.0);
          const double d2 = norm2(quad_point(x, xi, eta) - p);
          if (d2 < best) best = d2, bxi = xi, beta = eta;
        }
    }
    EXPECT_NEAR(std::sqrt(q.distance2), std::sqrt(best), 1e-9) << "trial " << trial;
    EXPECT_NEAR(norm(quad_point(x, q.xi, q.eta) - q.point), 0.0, 1e-12);
    (q.feature == FaceFeature::interior ? interior : boundary)++;
  }
  EXPECT_GT(interior, 20);
  EXPECT_GT(boundary, 20);
}

// The top of a 4 x 4 x 1 mm block meshed by 1 mm cubes: 16 coplanar faces with shared edges and corners.
fem::Mesh block_mesh() {
  return fem::make_box_mesh(fem::BoxMeshParams{{0.004, 0.004, 0.001}, {}, 0.001});
}

TEST(FaceContact, OneContactWithAContinuousForceAcrossEdgesAndCorners) {
  const fem::Mesh mesh = block_mesh();
  const double r = 0.4e-3, overlap = 2e-6;
  for (const Vec3 direction : {Vec3{1, 0, 0}, Vec3{1, 1, 0}}) {  // across an edge; through a corner node
    FaceContactField field = make_field(mesh, "z_max", 0.4);
    const std::size_t n_nodes = field.surface().n_nodes();
    const std::vector<Vec3> steps(n_nodes, Vec3{});
    const Vec3 unit = (1.0 / norm(direction)) * direction;
    const double speed = 0.2;  // m/s, sliding: the Coulomb limit holds the tangential force
    const Vec3 start{0.0012, 0.0012, 0.001 + r - overlap};
    Vec3 previous;
    double largest_jump = 0.0;
    int steps_taken = 0;
    for (double s = 0.0; s <= 1.6e-3; s += speed * kDt) {
      dem::ParticleStore p = one_particle(start + s * unit, r, speed * unit);
      field.evaluate(p, field.surface().reference, steps, kDt);
      field.commit();
      ASSERT_EQ(field.n_touching(), 1u) << "at s = " << s;
      const Vec3 f = field.particle_force()[0];
      EXPECT_NEAR(f.z, kStiffness * overlap, 1e-9 * kStiffness * overlap);  // the dashpot sees no normal rate
      if (steps_taken > 100) largest_jump = std::max(largest_jump, norm(f - previous));
      previous = f;
      ++steps_taken;
    }
    // Sliding at constant overlap: the force is constant, |f_t| = mu k delta; no jump where faces change.
    EXPECT_NEAR(std::hypot(previous.x, previous.y), 0.4 * kStiffness * overlap, 1e-9 * kStiffness * overlap);
    EXPECT_LT(largest_jump, 1e-9 * kStiffness * overlap) << "direction " << direction.x << "," << direction.y;
  }
}

TEST(FaceContact, NodeForcesAreEqualAndOppositeWithTheShapeFunctions) {
  const fem::Mesh mesh = block_mesh();
  FaceContactField field = make_field(mesh, "z_max", 0.4);
  const double r = 0.4e-3, overlap = 3e-6;
  const Vec3 x{0.00137, 0.00211, 0.001 + r - overlap};
  dem::ParticleStore p = one_particle(x, r, {0.05, -0.02, 0.0});
  const std::vector<Vec3> steps(field.surface().n_nodes(), Vec3{});
  field.evaluate(p, field.surface().reference, steps, kDt);
  Vec3 total, moment;
  const auto& surface = field.surface();
  for (std::size_t k = 0; k < surface.n_nodes(); ++k) {
    total += field.node_force()[k];
    moment += cross(surface.reference[k], field.node_force()[k]);
  }
  const Vec3 f = field.particle_force()[0];
  EXPECT_LT(norm(total + f), 1e-15 * norm(f));
  // The nodal forces also carry the force's moment about any point (here the origin) at the contact point.
  const Vec3 contact{x.x, x.y, 0.001};
  EXPECT_LT(norm(moment + cross(contact, f)), 1e-12 * norm(f) * 0.003);
}

TEST(FaceContact, ConcaveCornerKeepsOneContactPerWall) {
  // A particle in the lower corner of a cavity touches the floor and two side walls.
  const fem::Mesh mesh = fem::make_box_mesh(fem::BoxMeshParams{
      {0.006, 0.006, 0.006}, {fem::BoxCavity{{0.001, 0.001, 0.001}, {0.004, 0.004, 0.004}}}, 0.001});
  FaceContactField field = make_field(mesh, "cavity", 0.0);
  const double r = 0.5e-3, d1 = 1e-6, d2 = 2e-6, d3 = 3e-6;
  dem::ParticleStore p = one_particle({0.001 + r - d1, 0.001 + r - d2, 0.001 + r - d3}, r);
  const std::vector<Vec3> steps(field.surface().n_nodes(), Vec3{});
  field.evaluate(p, field.surface().reference, steps, kDt);
  field.commit();
  EXPECT_EQ(field.n_touching(), 3u);
  const Vec3 f = field.particle_force()[0];
  EXPECT_NEAR(f.x, kStiffness * d1, 1e-9 * kStiffness * d1);
  EXPECT_NEAR(f.y, kStiffness * d2, 1e-9 * kStiffness * d2);
  EXPECT_NEAR(f.z, kStiffness * d3, 1e-9 * kStiffness * d3);
  // Exactly on a face edge of the floor, away from the side walls: still one contact.
  dem::ParticleStore q = one_particle({0.003, 0.002, 0.001 + r - d1}, r);
  FaceContactField fresh = make_field(mesh, "cavity", 0.0);
  fresh.evaluate(q, fresh.surface().reference, steps, kDt);
  fresh.commit();
  EXPECT_EQ(fresh.n_touching(), 1u);
  EXPECT_NEAR(fresh.particle_force()[0].z, kStiffness * d1, 1e-9 * kStiffness * d1);
}

TEST(FaceContact, EvaluationsDoNotAdvanceHistoriesUntilCommitted) {
  const fem::Mesh mesh = block_mesh();
  FaceContactField field = make_field(mesh, "z_max", 0.4);
  const double r = 0.4e-3, overlap = 2e-6;
  dem::ParticleStore p = one_particle({0.0015, 0.0015, 0.001 + r - overlap}, r, {0.001, 0.0, 0.0});
  const std::vector<Vec3> steps(field.surface().n_nodes(), Vec3{});
  field.evaluate(p, field.surface().reference, steps, kDt);
  const Vec3 first = field.particle_force()[0];
  for (int k = 0; k < 5; ++k) field.evaluate(p, field.surface().reference, steps, kDt);
  EXPECT_EQ(field.particle_force()[0], first);  // the same trial from the same committed state
  field.commit();
  field.evaluate(p, field.surface().reference, steps, kDt);
  const Vec3 second = field.particle_force()[0];
  // Sticking: the tangential spring has grown by exactly one more step of slip, k_T dt v.
  const double k_t = dem::tangential_stiffness_from_poisson(kStiffness, 0.27);
  EXPECT_NEAR(second.x - first.x, -k_t * kDt * 0.001, 1e-9 * k_t * kDt * 0.001);
}

TEST(FaceContact, WallVelocityIsInterpolatedAtTheContactPoint) {
  // Faces moving up under a resting particle: the dashpot sees the interpolated wall velocity.
  const fem::Mesh mesh = block_mesh();
  FaceContactField field = make_field(mesh, "z_max", 0.0);
  const double r = 0.4e-3, overlap = 2e-6, speed = 0.01;
  const Vec3 x{0.00163, 0.00241, 0.001 + r - overlap};
  dem::ParticleStore p = one_particle(x, r);
  const auto& surface = field.surface();
  std::vector<Vec3> steps(surface.n_nodes());
  // Node velocity varying linearly in x: v_z = speed * x / 1 mm, so at the contact point 1.63 speed.
  for (std::size_t k = 0; k < surface.n_nodes(); ++k)
    steps[k] = {0, 0, speed * kDt * surface.reference[k].x / 0.001};
  field.evaluate(p, surface.reference, steps, kDt);
  const double damping = dem::normal_damping(make_law(0.0), p.mass[0]);
  EXPECT_NEAR(field.particle_force()[0].z, kStiffness * overlap + damping * speed * 1.63,
              1e-9 * kStiffness * overlap);
}

// The near-wall list against its reference, a search of every face for every particle at every evaluation: a
// cohesive, rolling gas of a few hundred particles under gravity rattles in a 4 x 4 x 6 mm cavity whose walls
// bulge and shear (nodes moving by up to 0.3 mm, so that the list also goes stale by the faces' motion). The
// powder is driven by the listed field's forces; both fields must give the same forces, node forces,
// dissipation and wall work bit for bit at every step, through list builds of the engine and of the faces.
TEST(FaceContact, NearWallListEqualsTheSearchOfEveryFace) {
  const fem::Mesh mesh = fem::make_box_mesh(
      fem::BoxMeshParams{{0.006, 0.006, 0.008}, {{{0.001, 0.001, 0.001}, {0.004, 0.004, 0.006}}}, 0.001});
  dem::DemParams dp;
  dp.law = make_law(0.4);
  dp.law.surface_energy = 0.3;
  dp.law.adhesion_distance = 1e-5;
  dp.law.rolling_friction = 0.1;
  dp.density = kDensity;
  dp.gravity = {0.0, 0.0, -9.81};
  dp.dt = kDt;
  dp.skin = 5e-5;
  dem::ParticleStore store;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uint64_t id = 0;
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b)
      for (int c = 0; c < 10; ++c) {
        dem::ParticleInit q;
        q.id = 1000 - id++;  // ids not in index order
        q.radius = 0.2e-3 + 0.05e-3 * u(rng);
        q.position = {0.0013 + 0.00057 * a, 0.0013 + 0.00057 * b, 0.0013 + 0.00057 * c};
        q.velocity = {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)};
        store.add(q, kDensity);
      }
  dem::DemSystem powder(dp, std::move(store), {});
  FaceContactParams fp;
  fp.law = dp.law;
  fp.dt = kDt;
  fp.margin = dp.skin;
  fp.n_threads = 2;
  const InterfaceSurface surface = make_interface(mesh, mesh.face_set("cavity"));
  FaceContactField listed(surface, fp), reference(surface, fp);
  const std::size_t n_nodes = surface.n_nodes();
  std::vector<Vec3> x(n_nodes), step(n_nodes), previous = surface.reference;
  auto node_at = [&](std::size_t k, double t) {
    const Vec3 x0 = surface.reference[k];
    const double s = std::sin(2.0 * std::numbers::pi * t / 0.004);
    return x0 + Vec3{3e-4 * s * std::sin(1000.0 * x0.z), 1e-4 * s * std::cos(700.0 * x0.x), 5e-5 * s};
  };
  std::int64_t touching_steps = 0;
  const int n_steps = 3000;
  for (int s = 1; s <= n_steps; ++s) {
    powder.begin_step();
    for (std::size_t k = 0; k < n_nodes; ++k) {
      x[k] = node_at(k, powder.time());
      step[k] = x[k] - previous[k];
    }
    listed.evaluate(powder.particles(), x, step, kDt, powder.n_list_builds());
    reference.evaluate(powder.particles(), x, step, kDt);
    ASSERT_TRUE(listed.particle_force() == reference.particle_force()) << "step " << s;
    ASSERT_TRUE(listed.particle_torque() == reference.particle_torque()) << "step " << s;
    ASSERT_TRUE(listed.node_force() == reference.node_force()) << "step " << s;
    ASSERT_EQ(listed.dissipated().friction, reference.dissipated().friction) << "step " << s;
    ASSERT_EQ(listed.dissipated().adhesion, reference.dissipated().adhesion) << "step " << s;
    ASSERT_EQ(listed.wall_work(), reference.wall_work()) << "step " << s;
    const auto& f = listed.particle_force();
    const auto& t = listed.particle_torque();
    for (const dem::Index i : listed.near_wall_particles()) powder.add_force(i, f[i], t[i]);
    powder.finish_step();
    listed.commit();
    reference.commit();
    touching_steps += listed.n_touching() > 0;
    previous = x;
  }
  EXPECT_EQ(listed.n_touching(), reference.n_touching());
  EXPECT_GT(touching_steps, n_steps * 9 / 10);
  EXPECT_GT(powder.n_list_builds(), 5);
  // The kept list was rebuilt with the engine's list and by the faces' motion, far less often than evaluated.
  EXPECT_GT(listed.n_list_builds(), powder.n_list_builds());
  EXPECT_LT(listed.n_list_builds(), n_steps / 5);
  EXPECT_EQ(reference.n_list_builds(), n_steps);
  EXPECT_LT(listed.near_wall_particles().size(), powder.particles().size());
}

}  // namespace
}  // namespace pdamp::coupling

namespace pdamp::coupling {
namespace {

TEST(FaceContact, AdhesionPullOffForceIsFourPiGammaR) {
  // A particle pressed onto the faces, then pulled away slowly across a face edge region: the largest
  // pulling force is the DMT pull-off force of a sphere on a wall, 4 pi gamma r (r_eff = r for walls).
  const fem::Mesh mesh = block_mesh();
  FaceContactParams params;
  params.law = make_law(0.4);
  params.law.surface_energy = 0.085;
  params.law.adhesion_distance = 1e-6;
  params.dt = kDt;
  params.margin = 1e-4;
  FaceContactField field(make_interface(mesh, mesh.face_set("z_max")), params);
  const double r = 0.4e-3;
  const std::vector<Vec3> steps(field.surface().n_nodes(), Vec3{});
  const double speed = 1e-3;  // m/s, slow: the dashpot's share is negligible
  double largest_pull = 0.0;
  bool released = false;
  for (int k = 0; k < 6000; ++k) {
    const double z = 0.001 + r - 2e-6 + speed * kDt * k;  // from 2 um overlap to 13 um apart
    dem::ParticleStore p = one_particle({0.002, 0.0021, z}, r, {0, 0, speed});
    field.evaluate(p, field.surface().reference, steps, kDt);
    field.commit();
    largest_pull = std::max(largest_pull, -field.particle_force()[0].z);
    if (z - 0.001 - r > 1.5e-6) released = released || field.particle_force()[0] == Vec3{};
  }
  const double pull_off = 4.0 * std::numbers::pi * 0.085 * r;
  EXPECT_NEAR(largest_pull, pull_off, 0.01 * pull_off);
  EXPECT_TRUE(released);  // snapped off beyond the adhesion distance
}

}  // namespace
}  // namespace pdamp::coupling
