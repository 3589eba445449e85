// Input validation of powder-only cases (`kind: dem`): every malformed case is rejected when it is loaded,
// with a message of its own that names the key path, the bad value and what was expected (STYLE.md, "Errors
// at the boundary"). Each malformed case is one edit of a valid base case, so the edit alone explains the
// message.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "dem/contact_theory.hpp"
#include "io/config_reader.hpp"
#include "io/dem_config.hpp"
#include "scratch_folder.hpp"

namespace {

using pdamp::io::read_dem_case;

// examples/demo_dem.yaml with 50 particles and 1 ms; poisson, neighbour and series_interval are left to their
// defaults so that the resolved tree must fill them in.
const std::string kGeneratedBase = R"(kind: dem
time:
  dt: 2.5e-6
  duration: 1.0e-3
gravity: [0, 0, -9.81]
powder:
  density: 8000
  stiffness: 5642
  restitution: 0.4
  friction: 0.4
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    arrangement: random
    count: 50
    region: {min: [0, 0, 0.002], max: [0.012, 0.012, 0.03]}
    seed: 1
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0]}
  - {name: x_max, point: [0.012, 0, 0], normal: [-1, 0, 0]}
  - {name: y_min, point: [0, 0, 0], normal: [0, 1, 0]}
  - {name: y_max, point: [0, 0.012, 0], normal: [0, -1, 0]}
output:
  snapshot_interval: 5.0e-4
  trace: [0, 49]
)";

// Three explicit particles of radius 0.5 mm, 1.5 mm apart: no contact at the start.
const std::string kListedBase = R"(kind: dem
time:
  dt: 2.5e-6
  duration: 1.0e-3
powder:
  stiffness: 5642
  restitution: 0.4
  friction: 0.4
particles:
  list:
    - {id: 3, position: [0.0, 0, 0.001], radius: 0.5e-3}
    - {id: 7, position: [0.0015, 0, 0.001], radius: 0.5e-3}
    - {id: 9, position: [0.003, 0, 0.001], radius: 0.5e-3}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
)";

/// `base` with the one occurrence of `from` replaced by `to`. A pattern that is absent or ambiguous yields a
/// text whose own parse error cannot match any expected message, so a stale table row fails instead of
/// passing.
std::string edited(const std::string& base, const std::string& from, const std::string& to) {
  const std::size_t at = base.find(from);
  if (at == std::string::npos || base.find(from, at + 1) != std::string::npos) {
    return "table row error: pattern '" + from + "' is not unique in the base case";
  }
  std::string out = base;
  out.replace(at, from.size(), to);
  return out;
}

/// The listed base case with its particles read from `file` instead.
std::string with_particle_file(const std::string& file) {
  const std::size_t begin = kListedBase.find("particles:\n"), end = kListedBase.find("walls:\n");
  return kListedBase.substr(0, begin) + "particles:\n  file: " + file + "\n" + kListedBase.substr(end);
}

struct MalformedCase {
  std::string name;
  std::string yaml;
  std::string expected;  ///< substring of the message
};

void PrintTo(const MalformedCase& c, std::ostream* os) {
  *os << c.name;
}

std::string message_of(const std::string& yaml) {
  try {
    read_dem_case(YAML::Load(yaml), PDAMP_SOURCE_DIR);
  } catch (const pdamp::Error& e) {
    return e.what();
  }
  return "(accepted)";
}

const std::vector<MalformedCase>& malformed_cases() {
  const std::string& g = kGeneratedBase;
  const std::string& l = kListedBase;
  static const std::vector<MalformedCase> cases = {
      {"MissingFriction", edited(g, "  friction: 0.4\n", ""), "powder.friction: missing, expected a number"},
      {"FrictionNotANumber", edited(g, "friction: 0.4", "friction: abc"),
       "powder.friction: 'abc', expected a number"},
      {"GravityScalar", edited(g, "gravity: [0, 0, -9.81]", "gravity: 5"),
       "gravity: 5, expected a list of 3 numbers [x, y, z]"},
      {"GravityTwoComponents", edited(g, "gravity: [0, 0, -9.81]", "gravity: [0, -9.81]"),
       "gravity: a list of 2, expected a list of 3 numbers [x, y, z]"},
      {"GravityComponentNotANumber", edited(g, "gravity: [0, 0, -9.81]", "gravity: [0, 0, down]"),
       "gravity[2]: 'down', expected a number"},
      {"MisspeltFriction", edited(g, "  friction: 0.4\n", "  friction: 0.4\n  frction: 0.4\n"),
       "powder.frction: unknown key; allowed here: adhesion_distance, density, friction, poisson, "
       "restitution, "
       "rolling_friction, stiffness, stiffness_rule, surface_energy"},
      {"UnknownTopLevelKey", g + "gravty: [0, 0, -9.81]\n", "gravty: unknown key; allowed here:"},
      {"UnknownWallKey", edited(g, "{name: floor,", "{name: floor, frictoin: 0.3,"),
       "walls[0].frictoin: unknown key; allowed here: friction, "},
      // The optional `motion` belongs in the list even when the wall has none: it is what a user who typed
      // `moton` needs to see.
      {"MisspeltWallMotion",
       edited(g, "normal: [0, 0, 1]}", "normal: [0, 0, 1], moton: {velocity: [0, 0, 1]}}"),
       "walls[0].moton: unknown key; allowed here: friction, motion, name, normal, point"},
      {"MisspeltMotionTimes",
       edited(g, "normal: [0, 0, 1]}", "normal: [0, 0, 1], motion: {velocity: [0, 0, 1], tmes: [0, 1]}}"),
       "walls[0].motion.tmes: unknown key; allowed here: displacements, times, velocity"},
      {"MissingTimeSection", edited(g, "time:\n  dt: 2.5e-6\n  duration: 1.0e-3\n", ""),
       "time: missing, expected a mapping"},
      {"NegativeListedRadius", edited(l, "[0.0, 0, 0.001], radius: 0.5e-3", "[0.0, 0, 0.001], radius: -1e-3"),
       "particles.list[0].radius: -1e-3, must be > 0"},
      {"ListedPositionMissing", edited(l, "{id: 7, position: [0.0015, 0, 0.001],", "{id: 7,"),
       "particles.list[1].position: missing, expected a list of 3 numbers"},
      {"RminAboveRmax", edited(g, "r_min: 0.353414e-3", "r_min: 0.8e-3"),
       "particles.generate.distribution.r_min: 0.0008, must be < r_max (0.000707385)"},
      {"NegativeSigma", edited(g, "sigma: 0.2707", "sigma: -0.2"),
       "particles.generate.distribution.sigma: -0.2, must be >= 0"},
      {"RegionMaxBelowMin", edited(g, "max: [0.012, 0.012, 0.03]", "max: [0.012, 0.012, 0.001]"),
       "particles.generate.region.max: [0.012, 0.012, 0.001], must exceed min in every component"},
      {"ArrangementNotKnown", edited(g, "arrangement: random", "arrangement: hexagonal"),
       "particles.generate.arrangement: 'hexagonal', expected one of: grid, random"},
      {"RandomCountZero", edited(g, "count: 50", "count: 0"),
       "particles.generate.count: 0, must be > 0 for random"},
      {"RandomRegionTooSmallForCount",
       edited(g, "region: {min: [0, 0, 0.002], max: [0.012, 0.012, 0.03]}",
              "region: {min: [0, 0, 0], max: [0.0015, 0.0015, 0.0015]}"),
       // Refused before any placement is tried: 50 particles cannot fill 8.9 times the region.
       "particles.generate.count: 50: those particles would fill 8.93 of the region's volume, more than "
       "spheres "
       "can (0.64"},
      {"ListedParticlesOverlap", edited(l, "[0.0015, 0, 0.001], radius", "[0.0008, 0, 0.001], radius"),
       "particles: particles 3 and 7 overlap by 0.0002 m (0.4 of the smaller radius), more than "
       "particles.max_initial_overlap = 0.1"},
      {"ParticlesGivenTwoWays",
       edited(g, "    seed: 1\n", "    seed: 1\n  list:\n    - {position: [0, 0, 0.005], radius: 5e-4}\n"),
       "particles.generate: give exactly one of generate, list or file (2 given)"},
      {"ParticlesGivenNoWay", edited(l, "  list:\n", "  lst:\n"),
       "particles.generate: give exactly one of generate, list or file (0 given)"},
      {"ParticleFileMissing", with_particle_file("no_such_particles.csv"),
       "no_such_particles.csv: cannot open particle file"},
      {"TimeStepAboveContactTime", edited(g, "dt: 2.5e-6", "dt: 1e-3"), "time.dt: 0.001, must be <= "},
      {"NegativeDuration", edited(g, "duration: 1.0e-3", "duration: -1"), "time.duration: -1, must be > 0"},
      {"RestitutionAboveOne", edited(g, "restitution: 0.4", "restitution: 1.5"),
       "powder.restitution: 1.5, must be in [0, 1]"},
      {"RestitutionNegative", edited(g, "restitution: 0.4", "restitution: -0.2"),
       "powder.restitution: -0.2, must be in [0, 1]"},
      {"NegativeFriction", edited(g, "friction: 0.4", "friction: -0.1"),
       "powder.friction: -0.1, must be >= 0"},
      {"ZeroDensity", edited(g, "density: 8000", "density: 0"), "powder.density: 0, must be > 0"},
      {"PoissonAboveHalf", edited(g, "friction: 0.4\n", "friction: 0.4\n  poisson: 0.6\n"),
       "powder.poisson: 0.6, must be in [0, 0.5]"},
      {"StiffnessAndRule",
       edited(g, "stiffness: 5642\n",
              "stiffness: 5642\n  stiffness_rule: {penetration: 0.01, max_velocity: 1}\n"),
       "powder.stiffness: give either stiffness (k_N in N/m) or stiffness_rule, not both"},
      {"StiffnessMissing", edited(g, "  stiffness: 5642\n", ""),
       "powder.stiffness: missing, expected a number"},
      {"WallZeroNormal",
       edited(g, "point: [0, 0, 0], normal: [0, 0, 1]", "point: [0, 0, 0], normal: [0, 0, 0]"),
       "walls[0].normal: [0, 0, 0], must be a non-zero vector"},
      {"WallNegativeFriction", edited(g, "{name: x_min,", "{name: x_min, friction: -0.3,"),
       "walls[1].friction: -0.3, must be >= 0"},
      {"WallMotionTimesDisplacementsMismatch",
       edited(g, "normal: [0, 0, 1]}",
              "normal: [0, 0, 1], motion: {times: [0, 1e-3], displacements: [[0, 0, 0]]}}"),
       "walls[0].motion.displacements: 1 entries, must match times (2 entries, at least 1)"},
      {"WallMotionTimesNotIncreasing",
       edited(g, "normal: [0, 0, 1]}",
              "normal: [0, 0, 1], motion: {times: [1e-3, 0], displacements: [[0, 0, 0], [0, 0, 1e-4]]}}"),
       "walls[0].motion.times: must be strictly increasing"},
      {"WallMotionVelocityAndTable",
       edited(g, "normal: [0, 0, 1]}",
              "normal: [0, 0, 1], motion: {velocity: [0, 0, 1], times: [0], displacements: [[0, 0, 0]]}}"),
       "walls[0].motion.velocity: give either velocity"},
      {"KindNotRecognised", edited(g, "kind: dem", "kind: fluid"),
       "kind: 'fluid', expected one of: dem, structure, damper"},
      {"KindNotPowderOnly", edited(g, "kind: dem", "kind: damper"),
       "kind: 'damper' is not a powder-only case"},
      {"KindMissing", edited(g, "kind: dem\n", ""), "kind: missing, expected a text value"},
      {"TraceOfMissingParticle", edited(g, "trace: [0, 49]", "trace: [0, 50]"),
       "output.trace: particle id 50 does not exist"},
      {"TraceOfMissingListedId", l + "output: {trace: [3, 4]}\n",
       "output.trace: particle id 4 does not exist"},
      {"NegativeSnapshotInterval", edited(g, "snapshot_interval: 5.0e-4", "snapshot_interval: -1"),
       "output.snapshot_interval: -1, must be >= 0"},
      {"ZeroSkin", g + "neighbour: {skin: 0}\n", "neighbour.skin: 0, must be > 0"},
      {"ZeroThreads", g + "threads: 0\n", "threads: 0, must be >= 1"},
      {"ThreadsNotAnInteger", g + "threads: two\n", "threads: 'two', expected an integer"},
      {"PowderNotAMapping", edited(g, "powder:\n", "powder: steel\nunused:\n"),
       "powder: steel, expected a mapping of keys to values"},
  };
  return cases;
}

class MalformedDemCase : public testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedDemCase, IsRejectedWithKeyPathValueAndExpectation) {
  const MalformedCase& c = GetParam();
  const std::string message = message_of(c.yaml);
  EXPECT_NE(message.find(c.expected), std::string::npos)
      << "case " << c.name << "\n  expected a message containing: " << c.expected << "\n  got: " << message
      << "\n  input:\n"
      << c.yaml;
}

INSTANTIATE_TEST_SUITE_P(ConfigErrors, MalformedDemCase, testing::ValuesIn(malformed_cases()),
                         [](const testing::TestParamInfo<MalformedCase>& info) { return info.param.name; });

// The table is only meaningful if the edits alone cause the errors, and if no two cases share a message.
TEST(ConfigErrors, BaseCasesAreValid) {
  EXPECT_NO_THROW(read_dem_case(YAML::Load(kGeneratedBase), PDAMP_SOURCE_DIR));
  EXPECT_NO_THROW(read_dem_case(YAML::Load(kListedBase), PDAMP_SOURCE_DIR));
}

TEST(ConfigErrors, EveryMalformedCaseHasItsOwnMessage) {
  std::vector<std::string> messages;
  for (const MalformedCase& c : malformed_cases()) {
    const std::string message = message_of(c.yaml);
    for (std::size_t k = 0; k < messages.size(); ++k) {
      EXPECT_NE(message, messages[k])
          << c.name << " and " << malformed_cases()[k].name << " give the same message";
    }
    messages.push_back(message);
  }
}

TEST(ConfigErrors, OverlapBelowLimitIsAccepted) {
  // 0.2 mm of 0.5 mm radius is 0.4, accepted once the limit is raised to 0.5.
  const std::string yaml = edited(kListedBase, "[0.0015, 0, 0.001], radius", "[0.0008, 0, 0.001], radius");
  const std::string raised = edited(yaml, "particles:\n", "particles:\n  max_initial_overlap: 0.5\n");
  EXPECT_NO_THROW(read_dem_case(YAML::Load(raised), PDAMP_SOURCE_DIR));
}

double resolved_number(const YAML::Node& resolved, std::initializer_list<const char*> path) {
  YAML::Node node = YAML::Clone(resolved);
  std::string where;
  for (const char* key : path) {
    where += std::string(where.empty() ? "" : ".") + key;
    if (!node.IsMap() || !node[key]) {
      ADD_FAILURE() << "resolved tree lacks " << where;
      return std::nan("");
    }
    node = node[key];
  }
  return node.as<double>();
}

TEST(ResolvedConfig, FillsEveryDefaultAndDerivedQuantity) {
  const pdamp::io::DemCaseConfig config = read_dem_case(YAML::Load(kGeneratedBase), PDAMP_SOURCE_DIR);
  const YAML::Node& resolved = config.resolved;
  EXPECT_EQ(config.dem_case.particles.size(), 50u);

  // Given values echo unchanged.
  EXPECT_EQ(resolved["kind"].as<std::string>(), "dem");
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"time", "dt"}), 2.5e-6);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"powder", "stiffness"}), 5642.0);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"output", "snapshot_interval"}), 5e-4);

  // Defaults, as documented.
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"powder", "poisson"}), 0.27);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"powder", "surface_energy"}), 0.0);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"powder", "adhesion_distance"}), 0.0);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"powder", "rolling_friction"}), 0.0);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"particles", "max_initial_overlap"}), 0.1);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"particles", "generate", "random_velocity"}), 0.0);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"threads"}), 1.0);
  // series_interval defaults to max(dt, duration / 1000) = max(2.5e-6, 1e-6).
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"output", "series_interval"}), 2.5e-6);
  EXPECT_DOUBLE_EQ(config.dem_case.series_interval, 2.5e-6);
  ASSERT_TRUE(resolved["walls"].IsSequence());
  ASSERT_EQ(resolved["walls"].size(), 5u);
  EXPECT_EQ(resolved["walls"][2]["name"].as<std::string>(), "x_max");
  // A wall without a friction of its own shows none (it takes the powder's), not a placeholder.
  EXPECT_FALSE(resolved["walls"][2]["friction"].IsDefined());
  ASSERT_TRUE(resolved["gravity"].IsSequence());
  EXPECT_DOUBLE_EQ(resolved["gravity"][2].as<double>(), -9.81);

  // Derived quantities.
  const double r_min = resolved_number(resolved, {"derived", "r_min"});
  const double r_max = resolved_number(resolved, {"derived", "r_max"});
  EXPECT_GE(r_min, 0.353414e-3);
  EXPECT_LE(r_max, 0.707385e-3);
  EXPECT_LT(r_min, r_max);
  // skin defaults to a fifth of the smallest radius.
  EXPECT_NEAR(resolved_number(resolved, {"neighbour", "skin"}), 0.2 * r_min, 1e-15);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"derived", "n_particles"}), 50.0);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"derived", "n_steps"}), 400.0);
  EXPECT_DOUBLE_EQ(resolved_number(resolved, {"derived", "normal_stiffness"}), 5642.0);
  // k_T from Poisson's ratio: k_T / k_N = 2 (1 - nu) / (2 - nu) = 1.46 / 1.73.
  EXPECT_NEAR(resolved_number(resolved, {"derived", "tangential_stiffness"}), 5642.0 * 1.46 / 1.73, 1e-9);
  // beta = 2 |ln e| / sqrt(ln^2 e + pi^2) for e = 0.4.
  const double ln_e = std::log(0.4);
  EXPECT_NEAR(resolved_number(resolved, {"derived", "damping_factor"}),
              2.0 * std::abs(ln_e) / std::sqrt(ln_e * ln_e + std::numbers::pi * std::numbers::pi), 1e-14);
  // Shortest contact: two particles of radius r_min, reduced mass m / 2, under the model's exact impact.
  const double m = 4.0 / 3.0 * std::numbers::pi * 8000.0 * r_min * r_min * r_min;
  const double beta = resolved_number(resolved, {"derived", "damping_factor"});
  const double t_contact = pdamp::dem::head_on_impact(5642.0, 0.5 * m, beta).contact_duration;
  EXPECT_NEAR(resolved_number(resolved, {"derived", "shortest_contact_time"}), t_contact, 1e-12 * t_contact);
  // An undamped contact lasts pi sqrt(m_eff / k); damping shortens the force-positive phase, never doubles
  // it.
  const double t_undamped = std::numbers::pi * std::sqrt(0.5 * m / 5642.0);
  EXPECT_GT(t_contact, 0.5 * t_undamped);
  EXPECT_LT(t_contact, 1.5 * t_undamped);
  EXPECT_NEAR(resolved_number(resolved, {"derived", "steps_per_shortest_contact"}), t_contact / 2.5e-6,
              1e-9 * t_contact / 2.5e-6);
  EXPECT_EQ(config.traced_ids, (std::vector<std::uint64_t>{0, 49}));
}

// config.resolved.yaml is meant to reproduce the run: read back (without its `derived` section), it resolves
// to the same tree.
TEST(ResolvedConfig, ReadsBackToTheSameTree) {
  for (const std::string& base : {kGeneratedBase, kListedBase}) {
    const pdamp::io::DemCaseConfig first = read_dem_case(YAML::Load(base), PDAMP_SOURCE_DIR);
    YAML::Node echoed = YAML::Clone(first.resolved);
    echoed.remove("derived");
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << echoed;
    const pdamp::io::DemCaseConfig second = read_dem_case(YAML::Load(out.c_str()), PDAMP_SOURCE_DIR);
    YAML::Emitter a, b;
    a.SetDoublePrecision(17);
    b.SetDoublePrecision(17);
    a << first.resolved;
    b << second.resolved;
    EXPECT_EQ(std::string(a.c_str()), std::string(b.c_str()));
    ASSERT_EQ(first.dem_case.particles.size(), second.dem_case.particles.size());
    for (std::size_t i = 0; i < first.dem_case.particles.size(); ++i) {
      EXPECT_EQ(first.dem_case.particles[i].radius, second.dem_case.particles[i].radius);
      EXPECT_EQ(first.dem_case.particles[i].position.z, second.dem_case.particles[i].position.z);
    }
  }
}

class ParticleCsv : public ScratchFolder {
 protected:
  std::string message_of(const std::string& path) {
    try {
      pdamp::io::read_particle_csv(path);
    } catch (const pdamp::Error& e) {
      return e.what();
    }
    return "(accepted)";
  }
};

TEST_F(ParticleCsv, ReadsColumnsInAnyOrderWithDefaults) {
  const std::string path =
      write("p.csv", "r, z, y, x, id, vz\n5e-4,0.003,0.002,0.001,12,-0.5\n# note\n\n4e-4,1,2,3,13,0\n");
  const std::vector<pdamp::dem::ParticleInit> p = pdamp::io::read_particle_csv(path);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].id, 12u);
  EXPECT_DOUBLE_EQ(p[0].radius, 5e-4);
  EXPECT_DOUBLE_EQ(p[0].position.x, 0.001);
  EXPECT_DOUBLE_EQ(p[0].position.y, 0.002);
  EXPECT_DOUBLE_EQ(p[0].position.z, 0.003);
  EXPECT_DOUBLE_EQ(p[0].velocity.z, -0.5);
  EXPECT_DOUBLE_EQ(p[0].velocity.x, 0.0);
  EXPECT_EQ(p[1].id, 13u);
  EXPECT_DOUBLE_EQ(p[1].position.x, 3.0);
}

TEST_F(ParticleCsv, BadNumberNamesFileAndLine) {
  const std::string path = write("bad.csv", "x,y,z,r\n0,0,0,5e-4\n0.001,abc,0,5e-4\n");
  EXPECT_NE(message_of(path).find(path + ":3: 'abc' is not a number"), std::string::npos) << message_of(path);
}

TEST_F(ParticleCsv, NumberWithTrailingGarbageIsRejected) {
  // "5e-4mm" must not be read as 5e-4: a unit typed into the file is an input error.
  const std::string path = write("unit.csv", "x,y,z,r\n0,0,0,5e-4mm\n");
  EXPECT_NE(message_of(path).find(path + ":2: '5e-4mm' is not a number"), std::string::npos)
      << message_of(path);
}

TEST_F(ParticleCsv, MissingRadiusColumnIsNamed) {
  const std::string path = write("nor.csv", "x,y,z,radius\n0,0,0,5e-4\n");
  EXPECT_NE(message_of(path).find(path + ":1: header lacks column 'r'"), std::string::npos)
      << message_of(path);
}

TEST_F(ParticleCsv, ShortRowNamesLineAndCounts) {
  const std::string path = write("short.csv", "x,y,z,r\n0,0,0,5e-4\n0,0,0\n");
  EXPECT_NE(message_of(path).find(path + ":3: 3 values, the header has 4 columns"), std::string::npos)
      << message_of(path);
}

TEST_F(ParticleCsv, NonPositiveRadiusNamesLine) {
  const std::string path = write("r0.csv", "x,y,z,r\n0,0,0,5e-4\n0,0,0.01,0\n");
  EXPECT_NE(message_of(path).find(path + ":3: radius 0, must be > 0"), std::string::npos) << message_of(path);
}

// A key given twice in one mapping is refused with both lines (issue 13, item 6): YAML::Load would keep the
// first value without a word. The same key in sibling mappings (walls, list entries) is no duplicate.
TEST_F(ParticleCsv, DuplicateYamlKeyNamesBothLines) {
  auto message = [](const std::string& path) {
    try {
      pdamp::io::load_yaml_file(path);
    } catch (const pdamp::Error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string nested =
      write("nested.yaml", "kind: dem\ntime:\n  dt: 1e-6\n  duration: 1\n  dt: 2e-6\n");
  EXPECT_NE(message(nested).find(nested + ":5: key 'dt' appears twice in one mapping (first on line 3)"),
            std::string::npos)
      << message(nested);
  const std::string flow = write("flow.yaml", "kind: dem\npowder: {friction: 0.4, friction: 0.2}\n");
  EXPECT_NE(message(flow).find(flow + ":2: key 'friction' appears twice"), std::string::npos)
      << message(flow);
  const std::string top = write("top.yaml", "kind: dem\ngravity: [0, 0, -9.81]\nkind: structure\n");
  EXPECT_NE(message(top).find(top + ":3: key 'kind' appears twice in one mapping (first on line 1)"),
            std::string::npos)
      << message(top);
  const std::string siblings =
      write("siblings.yaml",
            "kind: dem\nwalls:\n  - {name: a, point: [0, 0, 0]}\n  - {name: b, point: [0, 0, 1]}\n"
            "m:\n  x: {k: 1}\n  y: {k: 2}\n");
  EXPECT_EQ(message(siblings), "(accepted)");
}

// A coordinate of nan or inf is refused (issue 13, item 2): std::stod reads them, a packing must not hold
// them.
TEST_F(ParticleCsv, NonFiniteNumberNamesLine) {
  for (const char* bad : {"nan", "inf", "-inf", "NaN"}) {
    const std::string path = write("nan.csv", std::string("x,y,z,r\n0,0,0,5e-4\n0,") + bad + ",0.01,5e-4\n");
    EXPECT_NE(message_of(path).find(path + ":3: '" + bad + "' is not a finite number"), std::string::npos)
        << message_of(path);
  }
}

// Two particles with one id would share contact histories and trajectories (issue 13, item 10).
TEST_F(ParticleCsv, DuplicateIdNamesBothLines) {
  const std::string path = write("dup.csv", "id,x,y,z,r\n4,0,0,0,5e-4\n7,0.002,0,0,5e-4\n4,0,0.002,0,5e-4\n");
  EXPECT_NE(message_of(path).find(path + ":4: id 4 again (first on line 2)"), std::string::npos)
      << message_of(path);
  const std::string fraction = write("frac.csv", "id,x,y,z,r\n1.5,0,0,0,5e-4\n");
  EXPECT_NE(message_of(fraction).find(fraction + ":2: id 1.5, must be a whole number >= 0"),
            std::string::npos)
      << message_of(fraction);
}

TEST_F(ParticleCsv, RelativeFileResolvesAgainstCaseFolder) {
  write("pack.csv", "x,y,z,r\n0.001,0,0.001,5e-4\n0.003,0,0.001,5e-4\n");
  const std::string text = with_particle_file("pack.csv");
  const pdamp::io::DemCaseConfig config = read_dem_case(YAML::Load(text), dir_.string());
  ASSERT_EQ(config.dem_case.particles.size(), 2u);
  EXPECT_DOUBLE_EQ(config.dem_case.particles[1].position.x, 0.003);
}

}  // namespace

namespace {

// `pdamp check` counts a large generated set without making it (issue 13, item 4): the count, the radius
// bounds and every refusal are those of the full read. A 56^3 grid (175,616 particles, above
// kCheckGenerates).
std::string large_grid(const std::string& count, const std::string& trace) {
  std::string text = edited(kGeneratedBase, "arrangement: random", "arrangement: grid");
  text = edited(text, "count: 50", "count: " + count);
  text = edited(text, "region: {min: [0, 0, 0.002], max: [0.012, 0.012, 0.03]}",
                "region: {min: [0, 0, 0], max: [0.08, 0.08, 0.08]}");
  return edited(text, "trace: [0, 49]", "trace: " + trace);
}

std::string error_of(const std::string& yaml, bool check_only) {
  try {
    read_dem_case(YAML::Load(yaml), PDAMP_SOURCE_DIR, check_only);
  } catch (const pdamp::Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(CheckOnly, LargeGridIsCountedWithTheRunsCountAndBounds) {
  const std::string text = large_grid("0", "[0, 175615]");
  const pdamp::io::DemCaseConfig full = read_dem_case(YAML::Load(text), PDAMP_SOURCE_DIR);
  const pdamp::io::DemCaseConfig counted = read_dem_case(YAML::Load(text), PDAMP_SOURCE_DIR, true);
  ASSERT_EQ(full.dem_case.particles.size(), 175616u);
  EXPECT_TRUE(counted.dem_case.particles.empty());
  EXPECT_EQ(counted.resolved["derived"]["n_particles"].as<std::size_t>(), full.dem_case.particles.size());
  // The cut-offs bound what was drawn, and 175,616 draws come within 0.2 % of them.
  const double r_min = counted.resolved["derived"]["r_min"].as<double>();
  const double r_max = counted.resolved["derived"]["r_max"].as<double>();
  EXPECT_LE(r_min, full.resolved["derived"]["r_min"].as<double>());
  EXPECT_GE(r_max, full.resolved["derived"]["r_max"].as<double>());
  EXPECT_NEAR(r_min, full.resolved["derived"]["r_min"].as<double>(), 2e-3 * r_min);
  EXPECT_NEAR(r_max, full.resolved["derived"]["r_max"].as<double>(), 2e-3 * r_max);
  EXPECT_EQ(counted.dem_case.walls.size(), full.dem_case.walls.size());
  EXPECT_EQ(counted.traced_ids, full.traced_ids);
  // A smaller grid is made as before.
  const std::string small = edited(kGeneratedBase, "arrangement: random", "arrangement: grid");
  EXPECT_EQ(read_dem_case(YAML::Load(small), PDAMP_SOURCE_DIR, true).dem_case.particles.size(), 50u);
}

TEST(CheckOnly, LargeGridRefusalsAreTheRuns) {
  // More than the lattice holds, and a traced id beyond the count: the same message in both reads.
  for (const std::string& text : {large_grid("200000", "[0]"), large_grid("0", "[175616]")}) {
    const std::string run = error_of(text, false);
    EXPECT_NE(run, "no error");
    EXPECT_EQ(error_of(text, true), run);
  }
  EXPECT_NE(error_of(large_grid("200000", "[0]"), true).find("the region holds 175616 particles on a grid"),
            std::string::npos);
}

}  // namespace
