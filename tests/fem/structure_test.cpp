// Assembled structure: patch tests, optimised vs reference internal force, thread invariance, mass,
// loads, and the static cantilever against Timoshenko beam theory.
#include "fem/structure.hpp"
#include "fem/mesh.hpp"

#include <gtest/gtest.h>
#include <omp.h>
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>

namespace pdamp::fem {
namespace {

const SvkMaterial steel{8000.0, 175.0e9, 0.27};

/// MacNeal & Harder (1985) patch: the unit cube as 7 distorted hexes, inner nodes as given.
Mesh macneal_harder_patch() {
  Mesh mesh;
  for (int a = 0; a < 8; ++a)
    mesh.nodes.push_back(
        {0.5 * (1 + hex8_corner[a][0]), 0.5 * (1 + hex8_corner[a][1]), 0.5 * (1 + hex8_corner[a][2])});
  const double inner[8][3] = {{0.249, 0.342, 0.192}, {0.826, 0.288, 0.288}, {0.850, 0.649, 0.263},
                              {0.273, 0.750, 0.230}, {0.320, 0.186, 0.643}, {0.677, 0.305, 0.683},
                              {0.788, 0.693, 0.644}, {0.165, 0.745, 0.702}};
  for (const auto& x : inner) mesh.nodes.push_back({x[0], x[1], x[2]});
  mesh.hexes.push_back({8, 9, 10, 11, 12, 13, 14, 15});
  // Between each face of the cube and the matching face of the inner hex: inner face below, outer above.
  for (const auto& face : hex8_face_nodes)
    mesh.hexes.push_back(
        {8 + face[0], 8 + face[1], 8 + face[2], 8 + face[3], face[0], face[1], face[2], face[3]});
  return mesh;
}

Eigen::MatrixXd dense_tangent(const StructuralModel& model, std::span<const double> d) {
  std::vector<double> values(model.pattern().n_nonzeros(), 0.0);
  model.add_tangent(d, 1.0, values);
  const auto& p = model.pattern();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(p.n, p.n);
  for (int j = 0; j < p.n; ++j)
    for (int q = p.col_offsets[j]; q < p.col_offsets[j + 1]; ++q)
      K(p.row_indices[q], j) = K(j, p.row_indices[q]) = values[q];
  return K;
}

/// Displacement gradient at Gauss point g of element e.
Eigen::Matrix3d displacement_gradient(const Mesh& mesh, std::span<const double> d, int e, int g) {
  const Hex8Geometry geometry = hex8_geometry(mesh.element_coordinates(e));
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) H(i, j) += d[3 * mesh.hexes[e][a] + i] * geometry.dN_dX[g][a][j];
  return H;
}

/// The patch's element 3 (inner face y ~ 0.2 to the outer face y = 0) has a negative corner Jacobian
/// at inner node 12, although all its Gauss-point Jacobians are positive; the default mesh check
/// rejects it (MeshValidation.RejectsFoldedCornerOfMacNealHarderPatch), so the patch tests relax it.
StructureParams unconstrained() {
  StructureParams p;
  p.material = steel;
  p.dirichlet.clear();
  p.mesh_checks.corners = false;
  return p;
}

TEST(MeshValidation, RejectsFoldedCornerOfMacNealHarderPatch) {
  const Mesh mesh = macneal_harder_patch();
  try {
    validate_mesh(mesh);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("element 3 (nodes 8 9 13 12 0 1 5 4)"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("corner node 3"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(validate_mesh(mesh, MeshChecks{false}));
}

TEST(Hex8, PassesPatchTest) {
  // Linear (small-strain) patch test: the linearised problem K_0 u = 0 with u prescribed on the 8 outer
  // corners, u = 1e-3 (2x+y+z)/2, v = 1e-3 (x+2y+z)/2, w = 1e-3 (x+y+2z)/2: every element must show the
  // constant strain eps_ii = 1e-3, gamma_ij = 2 eps_ij = 1e-3 at every Gauss point.
  const StructuralModel model(macneal_harder_patch(), unconstrained());
  const Mesh& mesh = model.mesh();
  std::vector<double> d(48, 0.0);
  const auto exact = [](const Vec3& x) {
    return Vec3{1e-3 * (2 * x.x + x.y + x.z) / 2, 1e-3 * (x.x + 2 * x.y + x.z) / 2,
                1e-3 * (x.x + x.y + 2 * x.z) / 2};
  };
  for (int n = 0; n < 8; ++n)
    for (int i = 0; i < 3; ++i) d[3 * n + i] = exact(mesh.nodes[n])[i];
  const Eigen::MatrixXd K =
      dense_tangent(model, d);  // at d = 0 as well: add_tangent's d only enters through F
  const Eigen::MatrixXd K0 = dense_tangent(model, std::vector<double>(48, 0.0));
  Eigen::VectorXd ub(24);
  for (int k = 0; k < 24; ++k) ub[k] = d[k];
  const Eigen::VectorXd ui = K0.bottomRightCorner(24, 24).ldlt().solve(-K0.bottomLeftCorner(24, 24) * ub);
  for (int k = 0; k < 24; ++k) d[24 + k] = ui[k];
  for (int n = 8; n < 16; ++n)
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(d[3 * n + i], exact(mesh.nodes[n])[i], 1e-16);
  for (int e = 0; e < 7; ++e) {
    for (int g = 0; g < 8; ++g) {
      const Eigen::Matrix3d H = displacement_gradient(mesh, d, e, g);
      const Eigen::Matrix3d eps = 0.5 * (H + H.transpose());
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(eps(i, i), 1e-3, 1e-15) << "element " << e << " Gauss point " << g;
        for (int j = i + 1; j < 3; ++j) EXPECT_NEAR(2 * eps(i, j), 1e-3, 1e-15) << "element " << e;
      }
    }
  }
  (void)K;
}

TEST(Hex8, PassesNonlinearPatchTest) {
  // Total Lagrangian SVK: a homogeneous finite deformation x = F X (3 % stretch and shear plus a
  // 0.3 rad rotation) on the outer corners is reproduced exactly by Newton on the inner nodes, with
  // zero internal force there (the Green-Lagrange strain is constant, so Div P = 0).
  const StructuralModel model(macneal_harder_patch(), unconstrained());
  const Mesh& mesh = model.mesh();
  const double c = std::cos(0.3), s = std::sin(0.3);
  Eigen::Matrix3d R, U;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  U << 1.03, 0.01, 0.02, 0.01, 0.99, 0.015, 0.02, 0.015, 1.02;
  const Eigen::Matrix3d F = R * U;
  std::vector<double> d(48, 0.0), f(48);
  for (int n = 0; n < 8; ++n) {
    const Eigen::Vector3d X(mesh.nodes[n].x, mesh.nodes[n].y, mesh.nodes[n].z);
    const Eigen::Vector3d u = F * X - X;
    for (int i = 0; i < 3; ++i) d[3 * n + i] = u[i];
  }
  InternalForceWorkspace workspace;
  double residual = 0.0;
  for (int it = 0; it < 20; ++it) {
    model.internal_force(d, f, nullptr, workspace);
    Eigen::VectorXd r(24);
    for (int k = 0; k < 24; ++k) r[k] = -f[24 + k];
    residual = r.norm();
    if (residual < 1e-3) break;  // N; element forces are ~1e9 N here
    const Eigen::MatrixXd K = dense_tangent(model, d);
    const Eigen::VectorXd du = K.bottomRightCorner(24, 24).ldlt().solve(r);
    for (int k = 0; k < 24; ++k) d[24 + k] += du[k];
  }
  EXPECT_LT(residual, 1e-3);
  for (int e = 0; e < 7; ++e)
    for (int g = 0; g < 8; ++g) {
      const Eigen::Matrix3d H = displacement_gradient(mesh, d, e, g);
      EXPECT_LT((Eigen::Matrix3d::Identity() + H - F).cwiseAbs().maxCoeff(), 1e-12) << "element " << e;
    }
}

/// A 3 x 2 x 4 box with randomly moved interior nodes: distinct geometries, mixed batches.
Mesh distorted_box() {
  BoxMeshParams p;
  p.size = {0.003, 0.002, 0.004};
  p.cavities.clear();
  Mesh mesh = make_box_mesh(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> shift(-0.2e-3, 0.2e-3);
  for (Vec3& x : mesh.nodes) {
    const bool interior = x.x > 1e-9 && x.x < 0.003 - 1e-9 && x.y > 1e-9 && x.y < 0.002 - 1e-9 &&
                          x.z > 1e-9 && x.z < 0.004 - 1e-9;
    if (interior) x += Vec3{shift(rng), shift(rng), shift(rng)};
  }
  return mesh;
}

TEST(StructuralModel, OptimisedInternalForceAgreesWithReferenceAndThreadCount) {
  // Small structured, small distorted, and a beam large enough (3,080 hex) for the parallel paths.
  for (const int variant : {0, 1, 2}) {
    const bool distorted = variant == 1;
    BoxMeshParams p;
    p.size = {0.004, 0.004, 0.012};
    p.cavities = {BoxCavity{{0.001, 0.001, 0.002}, {0.002, 0.002, 0.008}}};
    if (variant == 2)
      p = BoxMeshParams{{0.020, 0.020, 0.132}, {{{0.002, 0.002, 0.002}, {0.016, 0.016, 0.110}}}, 0.002};
    StructureParams params;
    params.material = steel;
    const StructuralModel model(distorted ? distorted_box() : make_box_mesh(p), params);
    if (!distorted) EXPECT_EQ(model.n_distinct_geometries(), 1);
    if (distorted) EXPECT_GT(model.n_distinct_geometries(), 1);
    std::vector<double> d(model.n_full_dofs());
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1e-5, 1e-5);
    for (double& x : d) x = u(rng);
    std::vector<double> f(d.size()), f_ref(d.size()), f_serial(d.size());
    double energy = 0.0, energy_ref = 0.0, energy_serial = 0.0;
    InternalForceWorkspace workspace;
    model.internal_force(d, f, &energy, workspace);
    model.internal_force_reference(d, f_ref, &energy_ref);
    double scale = 0.0, err = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) scale = std::max(scale, std::abs(f_ref[k]));
    for (std::size_t k = 0; k < d.size(); ++k) err = std::max(err, std::abs(f[k] - f_ref[k]));
    EXPECT_LT(err, 1e-12 * scale);
    EXPECT_NEAR(energy, energy_ref, 1e-12 * energy_ref);
    // Bitwise identical with one thread.
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    model.internal_force(d, f_serial, &energy_serial, workspace);
    std::vector<double> k1(model.pattern().n_nonzeros(), 0.0), k2(k1.size(), 0.0);
    model.add_tangent(d, 1.0, k1);
    omp_set_num_threads(std::max(2, threads));
    model.add_tangent(d, 1.0, k2);
    model.internal_force(d, f, &energy, workspace);
    omp_set_num_threads(threads);
    EXPECT_EQ(f, f_serial);
    EXPECT_EQ(energy, energy_serial);
    EXPECT_EQ(k1, k2);
  }
}

TEST(StructuralModel, MassAndLoadsSumToTheirResultants) {
  StructureParams params;
  params.material = steel;
  SurfaceLoad load;
  load.face_set = "load";
  load.pressure = 1.0e5;
  params.surface_loads = {load};
  params.gravity = {0.0, 0.0, -9.81};
  const StructuralModel model(make_box_mesh(BoxMeshParams{}), params);
  const double volume = 0.020 * 0.020 * 0.132 - 0.018 * 0.018 * 0.110;
  EXPECT_NEAR(model.total_mass(), 8000.0 * volume, 1e-11 * 8000.0 * volume);
  std::vector<double> f(model.n_full_dofs());
  model.external_force(1.0, f);
  Vec3 total;
  for (int n = 0; n < model.n_nodes(); ++n) total += Vec3{f[3 * n], f[3 * n + 1], f[3 * n + 2]};
  EXPECT_NEAR(total.x, 264.0, 1e-9);  // q = 1e5 Pa on 20 x 132 mm, pushing +x
  EXPECT_NEAR(total.y, 0.0, 1e-9);
  EXPECT_NEAR(total.z, -9.81 * 8000.0 * volume, 1e-12);
  // The paper's curve: ramp to 1 at 5 ms, hold to 6 ms, then 0.
  const TimeCurve curve = paper_excitation_curve();
  EXPECT_DOUBLE_EQ(curve(2.5e-3), 0.5);
  EXPECT_DOUBLE_EQ(curve(5.5e-3), 1.0);
  EXPECT_DOUBLE_EQ(curve(6.0e-3), 0.0);
  EXPECT_DOUBLE_EQ(curve(7.0e-3), 0.0);
}

TEST(StructuralModel, MissingNodeSetInDirichletConditionIsReported) {
  StructureParams params;
  params.dirichlet = {DirichletCondition{"base"}};
  try {
    StructuralModel model(make_box_mesh(BoxMeshParams{{0.002, 0.002, 0.004}, {}, 0.001}), params);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("node set 'base' not found"), std::string::npos) << e.what();
  }
}

TEST(Cantilever, StaticTipDeflectionConvergesToTimoshenko) {
  // Solid 10 x 10 x 100 mm cantilever, clamped at z = 0, tip shear load P = 1 N along x on z = L.
  // Timoshenko: delta = P L^3/(3 E I) + P L/(kappa G A), kappa = 10 (1+nu)/(12+11 nu) (Cowper, square).
  const double b = 0.010, L = 0.100, P = 1.0;
  const double E = steel.youngs_modulus, nu = steel.poisson_ratio, G = steel.lame_mu();
  const double I = b * b * b * b / 12, A = b * b, kappa = 10 * (1 + nu) / (12 + 11 * nu);
  const double timoshenko = P * L * L * L / (3 * E * I) + P * L / (kappa * G * A);
  std::vector<double> ratios;
  for (const int n_across : {2, 4, 8}) {
    BoxMeshParams mesh_params{{b, b, L}, {}, b / n_across};
    StructureParams params;
    params.material = steel;
    SurfaceLoad tip;
    tip.face_set = "top";
    tip.traction = {P / A, 0.0, 0.0};
    params.surface_loads = {tip};
    const StructuralModel model(make_box_mesh(mesh_params), params);
    std::vector<double> f(model.n_full_dofs());
    model.external_force(0.0, f);
    const std::vector<double> d = linear_static_displacement(model, f);
    double tip_ux = 0.0;  // mean over the loaded face
    const auto& top = model.mesh().node_set("top");
    for (const auto n : top) tip_ux += d[3 * n] / top.size();
    ratios.push_back(tip_ux / timoshenko);
    std::printf("[ cantilever ] h = %.3f mm (%d across): tip / Timoshenko = %.4f\n", 1e3 * b / n_across,
                n_across, ratios.back());
  }
  // Full integration locks in bending on coarse meshes; refinement converges from below.
  EXPECT_LT(ratios[0], ratios[1]);
  EXPECT_LT(ratios[1], ratios[2]);
  EXPECT_LT(ratios[2], 1.0);
  EXPECT_GT(ratios[2], 0.97);
}

}  // namespace
}  // namespace pdamp::fem
