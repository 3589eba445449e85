// The expansion of a study into variants, from trees in memory: key paths, the order of the Cartesian
// product and of zip, seeds, labels, file names made absolute, and the tables built from the variants'
// folders.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/study_config.hpp"
#include "io/study_results.hpp"

namespace {

namespace fs = std::filesystem;
using pdamp::io::read_study;
using pdamp::io::StudyConfig;

const std::string kBase = R"(kind: dem
time: {dt: 2.5e-6, duration: 1.0e-3}
powder: {stiffness: 5642, restitution: 0.4, friction: 0.4}
particles:
  file: packing.csv
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
)";

StudyConfig study(const std::string& text, const std::string& base = kBase) {
  return read_study(YAML::Load(text), "/studies/s.yaml", YAML::Load(base), "/cases/base.yaml");
}

std::string error_of(const std::string& text) {
  try {
    study(text);
  } catch (const pdamp::Error& e) {
    return e.what();
  }
  return "no error";
}

/// The value at `path` in a variant's case file.
std::string value_in(const pdamp::io::StudyVariant& variant, const std::vector<std::string>& path) {
  YAML::Node node = YAML::Load(variant.case_text);
  for (const std::string& key : path) {
    const YAML::Node next = key[0] == '#' ? node[std::stoul(key.substr(1))] : node[key];
    node.reset(next);
  }
  return node.Scalar();
}

TEST(StudyKeyPath, SplitsKeysAndIndices) {
  const auto steps = pdamp::io::parse_key_path("walls[0].point[2]");
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(steps[0].key, "walls");
  EXPECT_TRUE(steps[1].is_index());
  EXPECT_EQ(steps[1].index, 0u);
  EXPECT_EQ(steps[2].key, "point");
  EXPECT_EQ(steps[3].index, 2u);
  for (const char* bad : {"", "powder..friction", ".friction", "walls[x]", "walls[0]x", "[0]"}) {
    EXPECT_THROW(pdamp::io::parse_key_path(bad), pdamp::Error) << bad;
  }
}

TEST(StudyExpansion, ProductTurnsTheLastKeyFastestAndSeedsInnermost) {
  const StudyConfig config = study(R"(kind: study
base: base.yaml
vary:
  powder.friction: [0.1, 0.2]
  walls[0].point[2]: [0, 1.0e-3, 2.0e-3]
seeds: [7, 8]
seed_key: powder.stiffness
)");
  ASSERT_EQ(config.variants.size(), 12u);
  EXPECT_EQ(config.variants[0].label, "friction_0.1-point_2_0-seed7");
  EXPECT_EQ(config.variants[1].label, "friction_0.1-point_2_0-seed8");
  const auto& v = config.variants[7];  // friction 0.2, point z 0, seed 8
  EXPECT_EQ(v.values, (std::vector<std::string>{"0.2", "0"}));
  EXPECT_EQ(*v.seed, 8);
  EXPECT_EQ(value_in(v, {"powder", "friction"}), "0.2");
  EXPECT_EQ(value_in(v, {"walls", "#0", "point", "#2"}), "0");
  EXPECT_EQ(value_in(v, {"powder", "stiffness"}), "8");
  EXPECT_EQ(value_in(v, {"powder", "restitution"}), "0.4") << "keys not varied keep the base's value";
  EXPECT_EQ(value_in(config.variants[11], {"walls", "#0", "point", "#2"}), "2.0e-3");
}

TEST(StudyExpansion, ZipPairsTheListsInOrderAndLabelsFollowTheTemplate) {
  const StudyConfig config = study(R"(kind: study
base: base.yaml
vary:
  powder.friction: [0.1, 0.2, 0.3]
  powder.restitution: [0.8, 0.6, 0.4]
combine: zip
label: "run{index}_mu{powder.friction}"
)");
  ASSERT_EQ(config.variants.size(), 3u);
  EXPECT_EQ(config.variants[2].label, "run3_mu0.3");
  EXPECT_EQ(value_in(config.variants[2], {"powder", "restitution"}), "0.4");
  EXPECT_EQ(config.plot.x, "powder.friction") << "the first varied key by default";
  EXPECT_EQ(config.collect, pdamp::io::default_collect_keys());
  EXPECT_EQ(config.plot.y, (std::vector<std::string>{"zeta_1", "zeta_2", "zeta_bar_5"}));
}

TEST(StudyExpansion, RelativeFileNamesBecomeAbsoluteAgainstTheBaseFolder) {
  const StudyConfig config = study(R"(kind: study
base: base.yaml
vary:
  powder.friction: [0.1]
)");
  EXPECT_EQ(value_in(config.variants[0], {"particles", "file"}), "/cases/packing.csv");
  EXPECT_EQ(value_in(config.variants[0], {"walls", "#0", "name"}), "floor") << "only file names change";
  // A varied file name is relative to the study's folder.
  const StudyConfig varied = study(R"(kind: study
base: base.yaml
vary:
  particles.file: [dense.csv, /data/loose.csv]
)");
  EXPECT_EQ(value_in(varied.variants[0], {"particles", "file"}), "/studies/dense.csv");
  EXPECT_EQ(value_in(varied.variants[1], {"particles", "file"}), "/data/loose.csv");
  EXPECT_EQ(varied.variants[1].label, "file_data_loose.csv");
}

TEST(StudyExpansion, RefusalsNameTheKeyPathAndWhatWasExpected) {
  const std::string head = "kind: study\nbase: base.yaml\n";
  EXPECT_NE(
      error_of(head + "vary: {powder.friktion: [0.1]}")
          .find("vary.powder.friktion: 'powder.friktion' is not a key of the base case /cases/base.yaml; "
                "keys under powder: friction, restitution, stiffness"),
      std::string::npos)
      << error_of(head + "vary: {powder.friktion: [0.1]}");
  EXPECT_NE(error_of(head + "vary: {powder.friction.x: [0.1]}").find("powder.friction of the base case"),
            std::string::npos);
  EXPECT_NE(error_of(head + "vary: {powder.friction: [[0.1]]}")
                .find("vary.powder.friction[0]: a list, expected a number like the base case's 0.4"),
            std::string::npos);
  EXPECT_NE(error_of(head + "vary: {powder: [0.1]}").find("vary.powder[0]: '0.1', expected a mapping"),
            std::string::npos);
  EXPECT_NE(error_of(head + "vary: {powder.friction: [0.1], powder: [{}]}").find("overlaps"),
            std::string::npos);
  EXPECT_NE(error_of(head + "vary: {powder.friction: [0.1, 0.2]}\nlabel: fixed")
                .find("label: variants 1 and 2 both get the label 'fixed'"),
            std::string::npos);
  EXPECT_NE(
      error_of(head + "vary: {powder.friction: [0.1]}\nlabel: '{mu}'").find("'{mu}' is not a varied key"),
      std::string::npos);
  EXPECT_NE(error_of(head + "vary: {powder.friction: [0.1]}\nseeds: [1]").find("seed_key: missing"),
            std::string::npos);
  EXPECT_NE(error_of(head + "vary: {powder.friction: [0.1]}\ncollect: [monitor.peak_ax]")
                .find("collect[0]: 'monitor.peak_ax'"),
            std::string::npos);
  EXPECT_NE(error_of(head + "vary: {powder.friction: [0.1]}\nplot: {x: powder.restitution}")
                .find("plot.x: 'powder.restitution' is neither a varied nor a collected key"),
            std::string::npos);
  EXPECT_NE(error_of(head + "vary: {}").find("vary: expected a mapping of key paths"), std::string::npos);
  EXPECT_EQ(error_of(head + "vary: {powder.friction: [0.1]}").rfind("no error", 0), 0u);
}

TEST(StudyResults, TablesHoldSummaryValuesAndMonitorPeaks) {
  const fs::path dir = fs::temp_directory_path() / "pdamp_study_results_test";
  fs::remove_all(dir);
  const StudyConfig config = study(R"(kind: study
base: base.yaml
vary:
  powder.friction: [0.1, 0.2]
collect: [zeta_1, solver.iterations, monitor.peak_ux, reason, status]
)");
  fs::create_directories(dir / "a");
  std::ofstream(dir / "a" / "summary.json")
      << R"({"status": "ok", "reason": "none, really", "zeta_1": 0.0125, "solver": {"iterations": 3}})";
  std::ofstream(dir / "a" / "monitor.csv") << "t,ux,uy,uz\n0,0,0,0\n1,2.5e-5,0,0\n2,-3.5e-5,1,0\n";
  std::vector<pdamp::io::VariantResult> results{
      pdamp::io::collect_variant(config, (dir / "a").string(), "failed"),
      pdamp::io::collect_variant(config, (dir / "missing").string(), "failed")};
  EXPECT_EQ(results[0].collected, (std::vector<std::string>{"0.0125", "3", "3.5e-05", "none, really", "ok"}));
  EXPECT_TRUE(results[0].has_monitor);
  EXPECT_EQ(results[1].status, "failed");
  EXPECT_EQ(results[1].collected, (std::vector<std::string>{"", "", "", "", "failed"}));
  EXPECT_EQ(pdamp::io::study_csv(config, results),
            "label,powder.friction,zeta_1,solver.iterations,monitor.peak_ux,reason,status\n"
            "friction_0.1,0.1,0.0125,3,3.5e-05,\"none, really\",ok\n"
            "friction_0.2,0.2,,,,,failed\n");
  const std::string table = pdamp::io::study_markdown(config, results);
  EXPECT_NE(table.find("| label | powder.friction | zeta_1 | status |"), std::string::npos) << table;
  EXPECT_NE(table.find("| friction_0.1 | 0.1 | 0.0125 | ok |"), std::string::npos) << table;
  fs::remove_all(dir);
}

// A resumed study keeps what is done when the case says the same: layout, key order and number spelling do
// not count; a changed value, a missing key or another list order do.
TEST(StudyResume, CasesCompareAsTrees) {
  const std::string flow =
      "kind: packing\npreparation: {compression: {friction: 0.1}, closing_strain: 0.15}\n";
  EXPECT_TRUE(pdamp::io::same_case_text(flow,
                                        "# comment\npreparation:\n  closing_strain: 0.150\n  compression:\n"
                                        "    friction: 1.0e-1\nkind: packing\n"));
  EXPECT_FALSE(pdamp::io::same_case_text(flow,
                                         "kind: packing\npreparation: {compression: {friction: 0.12}, "
                                         "closing_strain: 0.15}\n"));
  EXPECT_FALSE(
      pdamp::io::same_case_text(flow, "kind: packing\npreparation: {compression: {friction: 0.1}}\n"));
  EXPECT_FALSE(pdamp::io::same_case_text("targets: [0.5, 0.6]\n", "targets: [0.6, 0.5]\n"));
  EXPECT_FALSE(pdamp::io::same_case_text("kind: packing\n", "kind: damper\n"));
  EXPECT_FALSE(pdamp::io::same_case_text("a: [1, 2\n", "a: [1, 2]\n"));  // does not parse: byte for byte
}

}  // namespace
