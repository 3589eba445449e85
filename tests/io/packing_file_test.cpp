// The packing case (`kind: packing`) and the packing file of pdamp prepare: the paper's defaults resolve to
// the paper's numbers, malformed cases are rejected naming key and value, and a packing file reads back
// exactly, through read_packing_file and through the powder case's particle CSV reader.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "dem/contact_law.hpp"
#include "io/dem_config.hpp"
#include "io/packing_config.hpp"
#include "io/packing_files.hpp"

namespace {

using namespace pdamp;

std::string message_of(const std::string& yaml) {
  try {
    io::read_packing_case(YAML::Load(yaml));
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(PackingCase, PaperDefaultsNeedOnlyKindAndDensity) {
  const io::PackingConfig c = io::read_packing_case(YAML::Load("kind: packing\npacking_density: 0.58\n"));
  const scenario::PackingParams& p = c.params;
  EXPECT_DOUBLE_EQ(p.distribution.d50, 1.0e-3);
  EXPECT_DOUBLE_EQ(p.distribution.sigma, 0.2707);
  EXPECT_DOUBLE_EQ(p.distribution.r_min, 0.353414e-3);
  EXPECT_DOUBLE_EQ(p.distribution.r_max, 0.707385e-3);
  EXPECT_NEAR(p.params.law.normal_stiffness, 5642.0, 0.01) << "the paper's k_N from the default rule";
  EXPECT_DOUBLE_EQ(p.params.law.friction, 0.4);
  EXPECT_DOUBLE_EQ(p.restitution, 0.4);
  EXPECT_DOUBLE_EQ(p.params.density, 8000.0);
  EXPECT_EQ(p.cavity_size, (Vec3{0.018, 0.018, 0.110}));
  EXPECT_NEAR(p.params.dt, 2.5e-6, 0.1e-6) << "15 steps per shortest contact is the paper's dt";
  EXPECT_DOUBLE_EQ(p.wall_friction, 0.0);
  // "Roughly 32,000" particles fill the paper's cavity (docs/model.md section 5).
  const double n = c.resolved["derived"]["n_particles"].as<double>();
  EXPECT_GT(n, 30000.0);
  EXPECT_LT(n, 36000.0);
}

TEST(PackingCase, ScaledDistributionScalesCutOffsAndStiffness) {
  const io::PackingConfig c = io::read_packing_case(
      YAML::Load("kind: packing\npacking_density: 0.58\npowder: {distribution: {d50: 0.5e-3}}\n"));
  EXPECT_DOUBLE_EQ(c.params.distribution.r_max, 0.5 * 0.707385e-3);
  EXPECT_NEAR(c.params.params.law.normal_stiffness, 2821.0, 0.01)
      << "docs/model.md: 2821 N/m at D50 = 0.5 mm";
  EXPECT_NEAR(c.params.params.dt, 1.25e-6, 0.05e-6);
}

// A deposition at its own stiffness (docs/prepare.md): with steps_per_contact each phase's dt follows its own
// stiffness; the bed may be counted for a denser target than the case's.
TEST(PackingCase, DepositionStiffnessGetsItsOwnStepAndTheBedItsOwnTarget) {
  const io::PackingConfig c = io::read_packing_case(YAML::Load(
      "kind: packing\npacking_density: 0.58\npowder: {stiffness: 22568}\ntime: {steps_per_contact: 7.5}\n"
      "preparation: {stiffness: 5642, bed_target: 0.60}\n"));
  const scenario::PackingParams& p = c.params;
  EXPECT_DOUBLE_EQ(p.params.law.normal_stiffness, 22568.0);
  EXPECT_DOUBLE_EQ(p.deposition_law().normal_stiffness, 5642.0);
  EXPECT_EQ(p.deposition_law().tangential_stiffness, dem::tangential_stiffness_from_poisson(5642.0, 0.27));
  EXPECT_NEAR(p.deposition_dt / p.params.dt, 2.0, 1e-12) << "the contact time goes with 1/sqrt(k_N)";
  EXPECT_TRUE(p.deposition_differs());
  EXPECT_DOUBLE_EQ(p.bed_target, 0.60);
  EXPECT_DOUBLE_EQ(c.resolved["derived"]["deposition_normal_stiffness"].as<double>(), 5642.0);
  // Without the keys nothing changes, and the resolved tree does not grow.
  const io::PackingConfig plain = io::read_packing_case(YAML::Load("kind: packing\npacking_density: 0.58\n"));
  EXPECT_FALSE(plain.params.deposition_differs());
  EXPECT_TRUE(std::isnan(plain.params.bed_target));
  EXPECT_FALSE(plain.resolved["preparation"]["stiffness"].IsDefined());
}

struct Malformed {
  std::string yaml, expected;
};

TEST(PackingCase, MalformedCasesNameKeyValueAndExpectation) {
  const std::string base = "kind: packing\npacking_density: 0.58\n";
  const std::vector<Malformed> cases = {
      {"kind: packing\n", "packing_density: missing, expected a number"},
      {"kind: dem\npacking_density: 0.58\n", "kind: 'dem', pdamp prepare needs kind: packing"},
      {"kind: packing\npacking_density: 0.8\n", "packing_density: 0.8, must be < 0.74"},
      {"kind: packing\npacking_density: -0.5\n", "packing_density: -0.5, must be > 0"},
      {base + "powder: {friction: -0.1}\n", "powder.friction: -0.1, must be >= 0"},
      {base + "powder: {frction: 0.3}\n",
       "powder.frction: unknown key; allowed here: adhesion_distance, density, "
       "distribution, friction"},
      {base + "powder: {distribution: {d50: 1e-3, r_min: 0.8e-3}}\n",
       "powder.distribution.r_min: 0.0008, must be < r_max (0.000707385)"},
      {base + "cavity: {size: [0.018, 0.018]}\n", "cavity.size: a list of 2, expected a list of 3 numbers"},
      {base + "cavity: {size: [0.018, 0.001, 0.11]}\n",
       "cavity.size: [0.018, 0.001, 0.11], every extent must "
       "hold the largest particle"},
      {base + "time: {dt: 1e-3}\n", "time.dt: 0.001, must be <= "},
      {base + "preparation: {compression_speed: 0}\n", "preparation.compression_speed: 0, must be > 0"},
      {base + "preparation: {method: pour}\n", "preparation.method: 'pour', expected one of: settle, fill"},
      {base + "preparation: {method: fill, fill_time: 0}\n", "preparation.fill_time: 0, must be > 0"},
      {base + "preparation: {speed: 0.1}\n",
       "preparation.speed: unknown key; allowed here: closing_strain, compression, compression_speed"},
      {base + "preparation: {deposition: pour}\n",
       "preparation.deposition: 'pour', expected one of: grid, rain"},
      {base + "preparation: {compression: {friction: -1}}\n",
       "preparation.compression.friction: -1, must be >= 0"},
      {"kind: packing\npacking_density: [0.52, 0.50]\n",
       "packing_density: entry 1 (0.5) must exceed entry 0 (0.52): the targets ascend"},
      {"kind: packing\npacking_density: [0.50, 0.76]\n", "packing_density: 0.76, must be < 0.74"},
      {base + "gravty: 9.81\n", "gravty: unknown key; allowed here:"},
      {base + "preparation: {stiffness: 0}\n", "preparation.stiffness: 0, must be > 0"},
      {base + "preparation: {compression_speed: .nan}\n",
       "preparation.compression_speed: .nan, expected a finite number"},
      {base + "cavity: {size: [0.018, .inf, 0.11]}\n", "expected a finite number"},
      {base + "powder: {stiffness: 5642}\ntime: {dt: 2.5e-6}\npreparation: {stiffness: 90000}\n",
       "preparation.stiffness: 90000: time.dt = 2.5e-06 s leaves the deposition's shortest contact"},
      {base + "preparation: {bed_target: 0.55}\n", "preparation.bed_target: 0.55, must lie in [0.58, 1)"},
  };
  for (const Malformed& c : cases) {
    const std::string message = message_of(c.yaml);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.yaml << "\n  gave: " << message;
  }
}

TEST(PackingFile, RoundTripsParticlesAndMetadataAndReadsAsParticleCsv) {
  scenario::PreparedPacking packing;
  packing.params =
      io::read_packing_case(YAML::Load("kind: packing\npacking_density: 0.58\nseed: 17\n")).params;
  packing.box_size = packing.params.cavity_size;
  packing.packing_density = 0.5803;
  packing.max_overlap = 1.25e-5;
  packing.max_overlap_pair = 1.0e-5;
  packing.settled_packing_density = 0.571;
  packing.density_profile = {0.57, 0.58, 0.59};
  packing.top_pressure = 1234.5;
  packing.mean_coordination = 4.5;
  packing.particles = {{3, {1.0e-3, 2.0e-3, 3.0e-3}, {}, {}, 0.5e-3, false},
                       {8, {0.1 / 3.0, 1e-3 / 7.0, 0.109}, {}, {}, 0.7e-3, false}};
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "pdamp_packing_file_test.csv";
  io::write_packing_file(file.string(), packing);

  const scenario::PreparedPacking back = io::read_packing_file(file.string());
  ASSERT_EQ(back.particles.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.particles[i].id, packing.particles[i].id);
    EXPECT_EQ(back.particles[i].position, packing.particles[i].position) << "17 digits: exact";
    EXPECT_EQ(back.particles[i].radius, packing.particles[i].radius);
  }
  EXPECT_EQ(back.box_size, packing.box_size);
  EXPECT_DOUBLE_EQ(back.packing_density, 0.5803);
  EXPECT_DOUBLE_EQ(back.params.packing_density, 0.58);
  EXPECT_DOUBLE_EQ(back.max_overlap, 1.25e-5);
  EXPECT_EQ(back.params.seed, 17u);
  EXPECT_DOUBLE_EQ(back.params.distribution.r_max, 0.707385e-3);
  EXPECT_NEAR(back.params.params.law.normal_stiffness, packing.params.params.law.normal_stiffness, 1e-6);
  EXPECT_DOUBLE_EQ(back.params.restitution, 0.4);
  EXPECT_DOUBLE_EQ(back.params.params.law.friction, 0.4);
  EXPECT_EQ(back.density_profile, packing.density_profile);
  EXPECT_EQ(back.params.method, scenario::PackingMethod::settle);

  EXPECT_FALSE(back.params.deposition_differs());
  EXPECT_TRUE(std::isnan(back.params.bed_target));

  // A deposition at its own stiffness and a bed counted for a denser target are recorded.
  packing.params.deposition_stiffness = 2000.0;
  packing.params.deposition_dt = 4.0e-6;
  packing.params.bed_target = 0.6;
  io::write_packing_file(file.string(), packing);
  const scenario::PreparedPacking own = io::read_packing_file(file.string());
  EXPECT_EQ(own.params.deposition_stiffness, 2000.0);
  EXPECT_EQ(own.params.deposition_dt, 4.0e-6);
  EXPECT_EQ(own.params.bed_target, 0.6);
  packing.params.deposition_stiffness = NAN;
  packing.params.deposition_dt = 0.0;
  packing.params.bed_target = NAN;

  // A gas-filled packing says so, with its expansion and fill time.
  packing.params.method = scenario::PackingMethod::fill;
  packing.params.fill_time = 0.03;
  packing.fill_expansion = 1.31;
  io::write_packing_file(file.string(), packing);
  const scenario::PreparedPacking filled = io::read_packing_file(file.string());
  EXPECT_EQ(filled.params.method, scenario::PackingMethod::fill);
  EXPECT_DOUBLE_EQ(filled.params.fill_time, 0.03);
  EXPECT_DOUBLE_EQ(filled.fill_expansion, 1.31);

  // Files of the first format version lack the preparation's adhesion_distance: the powder's is taken.
  {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    std::string header = text.str();
    const std::string key = "adhesion_distance: ";
    const std::size_t line = header.find("# preparation:");
    ASSERT_NE(line, std::string::npos);
    const std::size_t at = header.find(key, line);
    ASSERT_NE(at, std::string::npos);
    header.erase(at, header.find(", ", at) + 2 - at);
    const std::filesystem::path old_file = file.string() + ".v0.csv";
    std::ofstream(old_file) << header;
    const scenario::PreparedPacking old = io::read_packing_file(old_file.string());
    EXPECT_EQ(old.particles.size(), 2u);
    EXPECT_DOUBLE_EQ(old.params.params.law.adhesion_distance, packing.params.params.law.adhesion_distance);
    std::filesystem::remove(old_file);
  }

  // The powder case's CSV reader skips the '#' block and reads the table.
  const std::vector<dem::ParticleInit> csv = io::read_particle_csv(file.string());
  ASSERT_EQ(csv.size(), 2u);
  EXPECT_EQ(csv[1].id, 8u);
  EXPECT_EQ(csv[1].position, packing.particles[1].position);
  std::filesystem::remove(file);
}

TEST(PackingFile, PlainCsvIsNotAPackingFile) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "pdamp_plain_particles.csv";
  std::ofstream(file) << "x,y,z,r\n0,0,0,1e-3\n";
  try {
    io::read_packing_file(file.string());
    FAIL() << "a plain particle CSV has no packing header";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a pdamp packing file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
