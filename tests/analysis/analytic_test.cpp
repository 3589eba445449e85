// First-order friction models (docs/model.md section 6) against hand-computed values, their independence of
// the particle radius (contact sums of the idealised packing give the closed forms for any R), and the
// equivalent damping ratio of the dissipated work.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/analytic.hpp"
#include "core/error.hpp"

namespace pdamp::analysis {
namespace {

// The paper's cavity: 18 x 110 mm; mu = 0.4; a wall force of 2 N; phi = 1 mrad.
const ShearInput kShear{0.4, 2.0, 0.110, 1.0e-3};
const BendingInput kBending{0.4, 2.0, 0.018, 0.110, 1.0e-3};

TEST(AnalyticModels, ShearWorkMatchesHandComputedValue) {
  // W = l mu F_N,y tan(phi) = 0.110 * 0.4 * 2 * tan(1e-3) = 0.088 * 1.000000333e-3 J.
  EXPECT_NEAR(shear_dissipated_work(kShear), 8.8000029333e-5, 1e-15);
  // Linear in each of l, mu and F_N,y.
  ShearInput doubled = kShear;
  doubled.length *= 2.0;
  EXPECT_DOUBLE_EQ(shear_dissipated_work(doubled), 2.0 * shear_dissipated_work(kShear));
  doubled = kShear;
  doubled.friction *= 2.0;
  EXPECT_DOUBLE_EQ(shear_dissipated_work(doubled), 2.0 * shear_dissipated_work(kShear));
  ShearInput frictionless = kShear;
  frictionless.friction = 0.0;
  EXPECT_EQ(shear_dissipated_work(frictionless), 0.0);
}

TEST(AnalyticModels, BendingWorkMatchesHandComputedValue) {
  // dy_max = (b/2) tan(phi) = 0.009 * 1.000000333e-3 m; f = 4 dy_max / (b l) = 2 tan(phi) / l;
  // W = (f b l / 8) mu F_N,x = (b/4) tan(phi) mu F_N,x = 0.0045 * 1.000000333e-3 * 0.8 J.
  EXPECT_NEAR(bending_corner_displacement(kBending), 9.000003e-6, 1e-15);
  EXPECT_NEAR(bending_field_factor(kBending), 2.0 * std::tan(1e-3) / 0.110, 1e-15);
  EXPECT_NEAR(bending_dissipated_work(kBending), 3.6000012e-6, 1e-16);
  // Independent of the length: f falls as 1/l.
  BendingInput longer = kBending;
  longer.length = 0.5;
  EXPECT_NEAR(bending_dissipated_work(longer), bending_dissipated_work(kBending), 1e-18);
}

TEST(AnalyticModels, ContactSumsGiveTheClosedFormsForEveryRadius) {
  // R such that l / (2R) = 22 ... 1100 (even: layers symmetric about the centre) and b / (2R) = 4 ... 200.
  for (double radius : {2.5e-3, 0.5e-3, 0.25e-3, 0.125e-3, 0.05e-3}) {
    SCOPED_TRACE(radius);
    EXPECT_NEAR(shear_work_by_contacts(kShear, radius), shear_dissipated_work(kShear),
                1e-12 * shear_dissipated_work(kShear));
    BendingInput bending = kBending;
    bending.width = 0.020;  // b / (2R) integer for every radius above
    EXPECT_NEAR(bending_work_by_contacts(bending, radius), bending_dissipated_work(bending),
                1e-12 * bending_dissipated_work(bending));
  }
  EXPECT_THROW(shear_work_by_contacts(kShear, 0.3e-3), Error);  // l / (2R) = 183.3 is not a whole chain
}

TEST(AnalyticModels, EquivalentDampingRatioFromWorkPerCycle) {
  // Four strokes per cycle; zeta = W_cycle / (4 pi U): W_cycle = 4 pi U * 0.05 gives 0.05.
  EXPECT_DOUBLE_EQ(work_per_cycle(1.5e-4), 6.0e-4);
  const double strain_energy = 2.0e-3;
  EXPECT_NEAR(equivalent_damping_ratio(4.0 * std::numbers::pi * strain_energy * 0.05, strain_energy), 0.05,
              1e-15);
  EXPECT_THROW(equivalent_damping_ratio(1e-4, 0.0), Error);
}

TEST(AnalyticModels, InvalidInputsAreRefusedNamingTheInput) {
  ShearInput bad = kShear;
  bad.friction = -0.1;
  try {
    shear_dissipated_work(bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "mu: -0.1, must be >= 0");
  }
  bad = kShear;
  bad.angle = 2.0;
  EXPECT_THROW(shear_dissipated_work(bad), Error);
  BendingInput no_width = kBending;
  no_width.width = 0.0;
  EXPECT_THROW(bending_dissipated_work(no_width), Error);
}

}  // namespace
}  // namespace pdamp::analysis
