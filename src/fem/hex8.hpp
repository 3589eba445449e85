#pragma once
// The trilinear 8-node hexahedron (hex8) of docs/model.md section 3: total Lagrangian kinematics,
// Saint Venant-Kirchhoff material, 2x2x2 Gauss integration, consistent mass.
//
// Element routines in the manner of MFEM's integrators: element geometry (reference nodal coordinates,
// or the per-Gauss-point data precomputed from them) and element displacements in, element vector and
// matrix out. Three implementations of the same internal force exist on purpose:
//  - hex8_internal_force_reference: the textbook Voigt B-matrix form (Bathe, Finite Element Procedures,
//    2nd ed., sec. 6.3.2, total Lagrangian), recomputing the Jacobian at every Gauss point; the plain
//    reference the tests compare against;
//  - hex8_internal_force: the same quantities in compact tensor form on precomputed dN/dX, used for the
//    tangent assembly;
//  - hex8_internal_force_batch: force and energy only, for 8 elements at once with the elements in the
//    SIMD lanes; the hot loop of every Newton iteration.
// Node order: Gmsh / VTK hexahedron (nodes 0-3 on zeta = -1 counter-clockwise about +zeta, 4-7 above).
#include "core/vec3.hpp"
#include "fem/material.hpp"

#include <Eigen/Core>

#include <array>

namespace pdamp::fem {

inline constexpr int n_hex8_nodes = 8;
inline constexpr int n_hex8_dofs = 24;
inline constexpr int n_hex8_gauss_points = 8;

/// Reference coordinates (xi, eta, zeta) of the corner nodes.
inline constexpr double hex8_corner[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                             {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
/// Local nodes of the six faces, ordered so that the right-hand rule gives the element's outward normal.
inline constexpr int hex8_face_nodes[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                              {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};

using Hex8Coords = std::array<Vec3, 8>;
using Hex8Vector = Eigen::Matrix<double, 24, 1>;  ///< element DOFs, node-major: (u_0x, u_0y, u_0z, u_1x, ...)
using Hex8Matrix = Eigen::Matrix<double, 24, 24>;
using Hex8ScalarMass = Eigen::Matrix<double, 8, 8>;

/// Shape functions N_a = (1 + xi xi_a)(1 + eta eta_a)(1 + zeta zeta_a)/8 and their derivatives.
struct Hex8ShapeValues {
  double N[8];
  double dN_dxi[8][3];
};
Hex8ShapeValues hex8_shape(double xi, double eta, double zeta);

/// Gauss point g (0..7) of the 2x2x2 rule: coordinates +-1/sqrt(3), weight 1.
std::array<double, 3> hex8_gauss_point(int g);

/// det(dX/dxi) at a reference point [m^3 per unit reference volume].
double hex8_jacobian_determinant(const Hex8Coords& X, double xi, double eta, double zeta);

/// Smallest det J over the 8 Gauss points and the 8 corners, divided by the element's mean det J
/// (volume / 8); <= 0 means inverted or degenerate. `worst_point` receives the worst point: 0-7 the
/// Gauss points, 8-15 the corner nodes 0-7. With include_corners = false only the Gauss points count.
double hex8_min_scaled_jacobian(const Hex8Coords& X, int* worst_point = nullptr, bool include_corners = true);

/// Reference-configuration data of one element at its Gauss points.
struct Hex8Geometry {
  double dN_dX[8][8][3];  ///< [Gauss point][node][direction], 1/m
  double w_detJ[8];       ///< Gauss weight times det J, m^3
  double volume;          ///< m^3
};
/// Precomputes dN/dX and w det J. Throws pdamp::Error if det J <= 0 at a Gauss point.
Hex8Geometry hex8_geometry(const Hex8Coords& X);

/// Internal force f_{a i} = int_V0 P_{iJ} dN_a/dX_J dV (P = F S, S of SVK, F = I + Grad u) [N], the
/// consistent tangent K = df/du (material part with the SVK elasticity tensor, plus the geometric part
/// (dN_a/dX . S dN_b/dX) delta_ik) [N/m] if `tangent` is non-null, and the strain energy
/// int_V0 (S:E)/2 dV [J] if `strain_energy` is non-null.
void hex8_internal_force(const Hex8Geometry& geometry, double lambda, double mu, const Hex8Vector& u,
                         Hex8Vector& force, Hex8Matrix* tangent, double* strain_energy);

struct Hex8Result {
  Hex8Vector force;
  Hex8Matrix tangent;
  double strain_energy = 0.0;
};
/// Reference implementation of hex8_internal_force (Voigt B-matrices, Jacobian recomputed from X).
Hex8Result hex8_internal_force_reference(const Hex8Coords& X, const SvkMaterial& material,
                                         const Hex8Vector& u);

/// Consistent mass, scalar part m_ab = int_V0 rho N_a N_b dV [kg]; the 24x24 mass is m_ab delta_ij.
Hex8ScalarMass hex8_scalar_mass(const Hex8Geometry& geometry, double density);

/// Number of elements evaluated together by hex8_internal_force_batch (one per SIMD lane).
inline constexpr int n_hex8_lanes = 8;

/// Gauss-point data of n_hex8_lanes elements, lane index last so that the lanes are contiguous.
struct alignas(64) Hex8GeometryBatch {
  double dN_dX[8][8][3][n_hex8_lanes];
  double w_detJ[8][n_hex8_lanes];
};
/// Places `geometry` in lane `lane`. A lane with all-zero data contributes nothing (padding).
void set_lane(Hex8GeometryBatch& batch, int lane, const Hex8Geometry& geometry);

/// Element displacements in, element forces and strain energies out, lanes last.
struct alignas(64) Hex8BatchData {
  double u[8][3][n_hex8_lanes];
  double force[8][3][n_hex8_lanes];
  double strain_energy[n_hex8_lanes];
};
/// hex8_internal_force without the tangent, for n_hex8_lanes elements at once.
void hex8_internal_force_batch(const Hex8GeometryBatch& geometry, double lambda, double mu,
                               Hex8BatchData& data);

/// Consistent nodal forces of a uniform traction t [Pa] on a bilinear face in the reference
/// configuration (dead load): f_a = int_A0 N_a t dA [N], 2x2 Gauss.
std::array<Vec3, 4> quad4_traction_load(const std::array<Vec3, 4>& X, const Vec3& traction);
/// Consistent nodal forces of a uniform pressure p [Pa] acting against the face normal n (right-hand
/// rule of the node order) on the reference face: f_a = -p int_A0 N_a n dA [N], 2x2 Gauss (exact for
/// a bilinear face's normal field up to the rule's order).
std::array<Vec3, 4> quad4_pressure_load(const std::array<Vec3, 4>& X, double pressure);
/// int_A0 n dA of a bilinear face [m^2], n by the right-hand rule of the node order.
Vec3 quad4_area_vector(const std::array<Vec3, 4>& X);

}  // namespace pdamp::fem
