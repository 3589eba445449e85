#pragma once
// First-order analytical models of the friction work of a powder-filled cavity (docs/model.md section 6):
// particles of equal radius R always in contact, sliding friction between particles, no slip at the walls, in
// a b x l box whose walls carry the normal forces F_N,x and F_N,y. SI units throughout: m, N, rad, J.
// docs/analysis.md derives the contact sums behind them.

namespace pdamp::analysis {

struct ShearInput {
  double friction = 0.0;      ///< mu [-]
  double normal_force = 0.0;  ///< F_N,y [N]
  double length = 0.0;        ///< l [m]
  double angle = 0.0;         ///< shear angle phi [rad], 0 <= phi < pi/2
};

struct BendingInput {
  double friction = 0.0;      ///< mu [-]
  double normal_force = 0.0;  ///< F_N,x [N]
  double width = 0.0;         ///< b [m]
  double length = 0.0;        ///< l [m]
  double angle = 0.0;         ///< rotation phi [rad] giving the corner displacement, 0 <= phi < pi/2
};

/// Throw pdamp::Error naming the input and its value unless mu >= 0, F_N >= 0, l > 0 (b > 0), 0 <= phi <
/// pi/2.
void validate(const ShearInput& input);
void validate(const BendingInput& input);

/// Pure shear by phi: W = l mu F_N,y tan(phi) [J], independent of R (each of the l / (2R) contacts of a
/// chain slips 2R tan(phi)). The work of one stroke 0 -> phi.
double shear_dissipated_work(const ShearInput& input);

/// Corner displacement of pure bending: dy_max = (b/2) tan(phi) [m].
double bending_corner_displacement(const BendingInput& input);
/// f = 4 dy_max / (b l) [1/m]: the bilinear displacement field u_y = f x z of the box centred at the origin
/// has the corner displacement dy_max.
double bending_field_factor(const BendingInput& input);
/// Pure bending: W = (f b l / 8) mu F_N,x [J] = (b/4) tan(phi) mu F_N,x, independent of R. One stroke 0 ->
/// phi.
double bending_dissipated_work(const BendingInput& input);

/// The same works as sums over the contacts of the idealised packing of equal spheres of radius R (see
/// docs/analysis.md); they equal the closed forms whenever l / (2R) and b / (2R) are even integers, whatever
/// R, which is the R-independence docs/model.md states.
double shear_work_by_contacts(const ShearInput& input, double radius);
double bending_work_by_contacts(const BendingInput& input, double radius);

/// Work per cycle of amplitude phi when friction slides throughout: 4 strokes of phi
/// (0 -> phi -> 0 -> -phi -> 0), each dissipating the one-stroke work [J].
double work_per_cycle(double stroke_work);

/// Equivalent viscous damping ratio zeta = W_cycle / (4 pi U) [-] of a cycle dissipating W_cycle [J] with the
/// peak strain energy U [J] of the cycle (Chopra, Dynamics of Structures, section 3.9).
double equivalent_damping_ratio(double work_per_cycle, double strain_energy);

}  // namespace pdamp::analysis
