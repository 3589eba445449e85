#include "analysis/analytic.hpp"

#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace pdamp::analysis {
namespace {

void validate_common(double friction, double normal_force, double length, double angle) {
  PDAMP_REQUIRE(std::isfinite(friction) && friction >= 0.0, "mu: {}, must be >= 0", friction);
  PDAMP_REQUIRE(std::isfinite(normal_force) && normal_force >= 0.0, "F_N: {} N, must be >= 0", normal_force);
  PDAMP_REQUIRE(std::isfinite(length) && length > 0.0, "l: {} m, must be > 0", length);
  PDAMP_REQUIRE(std::isfinite(angle) && angle >= 0.0 && angle < 0.5 * std::numbers::pi,
                "phi: {} rad, must be in [0, pi/2)", angle);
}

/// n = extent / (2R) as an integer; throws unless it is one (to 1e-9) and, if asked, even.
long contact_count(double extent, double radius, const char* name, bool even) {
  PDAMP_REQUIRE(std::isfinite(radius) && radius > 0.0, "R: {} m, must be > 0", radius);
  const double n = extent / (2.0 * radius);
  const long rounded = std::lround(n);
  PDAMP_REQUIRE(rounded >= 1 && std::abs(n - static_cast<double>(rounded)) <= 1e-9 * n,
                "{} / (2R) = {}, must be a positive integer", name, n);
  PDAMP_REQUIRE(!even || rounded % 2 == 0, "{} / (2R) = {}, must be even", name, rounded);
  return rounded;
}

}  // namespace

void validate(const ShearInput& input) {
  validate_common(input.friction, input.normal_force, input.length, input.angle);
}

void validate(const BendingInput& input) {
  validate_common(input.friction, input.normal_force, input.length, input.angle);
  PDAMP_REQUIRE(std::isfinite(input.width) && input.width > 0.0, "b: {} m, must be > 0", input.width);
}

double shear_dissipated_work(const ShearInput& input) {
  validate(input);
  return input.length * input.friction * input.normal_force * std::tan(input.angle);
}

double bending_corner_displacement(const BendingInput& input) {
  validate(input);
  return 0.5 * input.width * std::tan(input.angle);
}

double bending_field_factor(const BendingInput& input) {
  return 4.0 * bending_corner_displacement(input) / (input.width * input.length);
}

double bending_dissipated_work(const BendingInput& input) {
  const double f = bending_field_factor(input);
  return f * input.width * input.length / 8.0 * input.friction * input.normal_force;
}

double shear_work_by_contacts(const ShearInput& input, double radius) {
  validate(input);
  // A chain of l / (2R) contacts transmits F_N,y; shearing by phi slides each contact by 2R tan(phi).
  const long n_contacts = contact_count(input.length, radius, "l", false);
  const double slip = 2.0 * radius * std::tan(input.angle);
  double work = 0.0;
  for (long j = 0; j < n_contacts; ++j) work += input.friction * input.normal_force * slip;
  return work;
}

double bending_work_by_contacts(const BendingInput& input, double radius) {
  const double f = bending_field_factor(input);
  // l / (2R) chains across the width, at heights z_j of the centred box, share F_N,x; each chain has b / (2R)
  // contacts in series. In the field u_y = f x z neighbouring centres move 2R f z apart, and the particles
  // turn with the field's rotation f z / 2, which takes up half of it: each contact slides R f |z_j|.
  const long n_chains = contact_count(input.length, radius, "l", true);
  const long n_series = contact_count(input.width, radius, "b", false);
  const double chain_force = input.normal_force / static_cast<double>(n_chains);
  double work = 0.0;
  for (long j = 0; j < n_chains; ++j) {
    const double z = -0.5 * input.length + (static_cast<double>(j) + 0.5) * 2.0 * radius;
    for (long k = 0; k < n_series; ++k) work += input.friction * chain_force * radius * f * std::abs(z);
  }
  return work;
}

double work_per_cycle(double stroke_work) {
  PDAMP_REQUIRE(std::isfinite(stroke_work) && stroke_work >= 0.0, "W: {} J, must be >= 0", stroke_work);
  return 4.0 * stroke_work;
}

double equivalent_damping_ratio(double work_per_cycle, double strain_energy) {
  PDAMP_REQUIRE(std::isfinite(work_per_cycle) && work_per_cycle >= 0.0, "W per cycle: {} J, must be >= 0",
                work_per_cycle);
  PDAMP_REQUIRE(std::isfinite(strain_energy) && strain_energy > 0.0, "U: {} J, must be > 0", strain_energy);
  return work_per_cycle / (4.0 * std::numbers::pi * strain_energy);
}

}  // namespace pdamp::analysis
