// The file formats pdamp writes, read back by independent readers: VTU/PVD through meshio
// (tests/app/check_vtu.py), JSON through Python's json module, CSV by hand, base64 against the RFC 4648 test
// vectors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "io/vtu.hpp"

namespace {

namespace fs = std::filesystem;
using pdamp::Vec3;

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< standard output
};

CommandResult run_command(const std::string& command) {
  CommandResult result;
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// Debian's interpreter carries python3-meshio (scripts/setup.sh); a python3 first on PATH may not.
std::string python() {
  return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

std::string quoted(const std::string& text) {
  return "'" + text + "'";
}

/// The lines check_vtu.py prints, keyed by their first two words ("points", "point_data radius", ...); the
/// value is the rest of the line as numbers.
struct MeshioView {
  int exit_code = -1;
  std::string raw;
  std::map<std::string, std::vector<double>> lines;
  std::vector<std::vector<double>> points;
  /// The numbers of one line, empty when meshio did not report it.
  std::vector<double> get(const std::string& key) const {
    const auto it = lines.find(key);
    return it == lines.end() ? std::vector<double>{} : it->second;
  }
};

MeshioView read_with_meshio(const std::string& path) {
  const CommandResult r =
      run_command(python() + " " + quoted(std::string(PDAMP_SOURCE_DIR) + "/tests/app/check_vtu.py") + " " +
                  quoted(path) + " 2>&1");
  MeshioView view;
  view.exit_code = r.exit_code;
  view.raw = r.output;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string first, second;
    words >> first;
    if (first == "point") {
      std::vector<double> x(3);
      words >> x[0] >> x[1] >> x[2];
      view.points.push_back(x);
      continue;
    }
    std::string key = first;
    if (first != "points") {
      words >> second;
      key += " " + second;
    }
    std::vector<double> numbers;
    std::string word;
    while (words >> word) numbers.push_back(std::strtod(word.c_str(), nullptr));
    view.lines[key] = numbers;
  }
  return view;
}

class OutputFormats : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pdamp_output_formats_" +
            std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

void expect_values(const std::vector<double>& actual, const std::vector<double>& expected,
                   const std::string& what) {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR(actual[k], expected[k], 1e-12 * std::max(1.0, std::abs(expected[k])))
        << what << "[" << k << "]";
  }
}

TEST_F(OutputFormats, VtuPointsWithFieldsRoundTripThroughMeshio) {
  // Values that need all 53 bits, and magnitudes far from 1, so that any text or float32 detour would show.
  const std::vector<Vec3> points = {{1.0 / 3.0, -2.0 / 7.0, 1e-9},
                                    {12345.678901234, 0.0, -1e-300},
                                    {-0.1, 0.2, 0.3},
                                    {1e6, -1e-6, 2.0 / 3.0}};
  const pdamp::io::VtuField radius{"radius", 1, {5e-4, 3.53414e-4, 7.07385e-4, 1.0 / 3.0 * 1e-3}};
  const pdamp::io::VtuField velocity{
      "velocity", 3, {1, 2, 3, -4, -5, -6, 0.125, 1e-12, 7.0 / 9.0, 0, 0, -9.81}};
  pdamp::io::write_vtu(path("points.vtu"), points, {}, {radius, velocity});

  const MeshioView view = read_with_meshio(path("points.vtu"));
  ASSERT_EQ(view.exit_code, 0) << view.raw;
  ASSERT_EQ(view.lines.count("points"), 1u) << view.raw;
  EXPECT_EQ(view.lines.at("points"), std::vector<double>{4.0});
  ASSERT_EQ(view.points.size(), 4u) << view.raw;
  for (std::size_t i = 0; i < 4; ++i) {
    expect_values(view.points[i], {points[i].x, points[i].y, points[i].z}, "point " + std::to_string(i));
  }
  // With no cells given, every point is one vertex cell.
  expect_values(view.get("cells vertex"), {4.0}, "vertex cell count");
  expect_values(view.get("connectivity vertex"), {0, 1, 2, 3}, "vertex connectivity");
  std::vector<double> radius_seen = view.get("point_data radius");
  ASSERT_FALSE(radius_seen.empty()) << view.raw;
  EXPECT_EQ(radius_seen.front(), 1.0) << "radius: components";
  expect_values({radius_seen.begin() + 1, radius_seen.end()}, radius.values, "radius");
  std::vector<double> velocity_seen = view.get("point_data velocity");
  ASSERT_FALSE(velocity_seen.empty()) << view.raw;
  EXPECT_EQ(velocity_seen.front(), 3.0) << "velocity: components";
  expect_values({velocity_seen.begin() + 1, velocity_seen.end()}, velocity.values, "velocity");
}

TEST_F(OutputFormats, VtuHexahedronWithPointAndCellFieldsRoundTripsThroughMeshio) {
  // A 2 x 1 x 0.5 brick in VTK's node order: bottom face counter-clockwise, then the top face.
  const std::vector<Vec3> points = {{0, 0, 0},   {2, 0, 0},   {2, 1, 0},   {0, 1, 0},
                                    {0, 0, 0.5}, {2, 0, 0.5}, {2, 1, 0.5}, {0, 1, 0.5}};
  pdamp::io::VtuCells cells;
  cells.connectivity = {0, 1, 2, 3, 4, 5, 6, 7};
  cells.offsets = {8};
  cells.types = {12};
  pdamp::io::VtuField displacement{"displacement", 3, {}};
  for (const Vec3& x : points) {
    // A linear field u = (1e-3 x, -2e-4 y, 1/3 z): what a patch test leaves behind.
    displacement.values.insert(displacement.values.end(), {1e-3 * x.x, -2e-4 * x.y, x.z / 3.0});
  }
  const pdamp::io::VtuField stress{"stress", 6, {1.5e6, -2.25e5, 1.0 / 3.0, 0.0, 7.0e-3, -1e9}};
  const pdamp::io::VtuField material{"material", 1, {2.0}};
  pdamp::io::write_vtu(path("hex.vtu"), points, cells, {displacement}, {stress, material});

  const MeshioView view = read_with_meshio(path("hex.vtu"));
  ASSERT_EQ(view.exit_code, 0) << view.raw;
  EXPECT_EQ(view.get("points"), std::vector<double>{8.0});
  ASSERT_EQ(view.points.size(), 8u) << view.raw;
  for (std::size_t i = 0; i < 8; ++i) {
    expect_values(view.points[i], {points[i].x, points[i].y, points[i].z}, "node " + std::to_string(i));
  }
  expect_values(view.get("cells hexahedron"), {1.0}, "hexahedron count");
  expect_values(view.get("connectivity hexahedron"), {0, 1, 2, 3, 4, 5, 6, 7}, "hexahedron connectivity");
  EXPECT_EQ(view.lines.count("cells vertex"), 0u) << "given cells must not be replaced by vertex cells";
  const std::vector<double> u = view.get("point_data displacement");
  ASSERT_FALSE(u.empty()) << view.raw;
  EXPECT_EQ(u.front(), 3.0);
  expect_values({u.begin() + 1, u.end()}, displacement.values, "displacement");
  const std::vector<double> s = view.get("cell_data stress");
  ASSERT_FALSE(s.empty()) << view.raw;
  EXPECT_EQ(s.front(), 6.0);
  expect_values({s.begin() + 1, s.end()}, stress.values, "stress");
  expect_values(view.get("cell_data material"), {1.0, 2.0}, "material (components, value)");
}

TEST_F(OutputFormats, VtuFieldOfWrongLengthIsRejected) {
  const std::vector<Vec3> points = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(pdamp::io::write_vtu(path("bad.vtu"), points, {}, {{"velocity", 3, {1, 2, 3}}}), pdamp::Error);
  EXPECT_FALSE(fs::exists(path("bad.vtu")));
}

TEST_F(OutputFormats, PvdListsEverySnapshotWithItsTimeAndIsValidAfterEachWrite) {
  pdamp::io::PvdCollection pvd(path("particles.pvd"));
  const std::vector<double> times = {0.0, 1.0e-4, 2.5e-4};
  for (std::size_t k = 0; k < times.size(); ++k) {
    std::vector<Vec3> points;
    for (std::size_t i = 0; i <= k; ++i) points.push_back({static_cast<double>(i), 0.0, 0.0});
    const std::string name = "particles_0000" + std::to_string(k) + ".vtu";
    pdamp::io::write_vtu(path(name), points, {}, {});
    pvd.add(times[k], name);
    pvd.write();
    // After every snapshot the collection is complete up to it: a reader can follow a running case.
    const MeshioView view = read_with_meshio(path("particles.pvd"));
    ASSERT_EQ(view.exit_code, 0) << view.raw;
    std::size_t n_datasets = 0;
    for (const auto& [key, numbers] : view.lines) {
      if (key.rfind("dataset ", 0) == 0) ++n_datasets;
    }
    EXPECT_EQ(n_datasets, k + 1) << view.raw;
  }
  // "dataset TIME PART FILE N": the time is the key's second word, so read the raw lines in order.
  const MeshioView view = read_with_meshio(path("particles.pvd"));
  std::istringstream lines(view.raw);
  std::string word, file;
  double time = 0;
  int part = -1, n_points = -1;
  for (std::size_t k = 0; k < times.size(); ++k) {
    ASSERT_TRUE(lines >> word >> time >> part >> file >> n_points) << view.raw;
    EXPECT_EQ(word, "dataset");
    EXPECT_NEAR(time, times[k], 1e-12) << view.raw;
    EXPECT_EQ(part, 0);
    EXPECT_EQ(file, "particles_0000" + std::to_string(k) + ".vtu");
    EXPECT_EQ(n_points, static_cast<int>(k + 1)) << "snapshot " << k << " read back with the wrong size";
  }
  EXPECT_FALSE(lines >> word) << "more data sets than snapshots: " << view.raw;
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, separator)) out.push_back(cell);
  return out;
}

TEST_F(OutputFormats, CsvRowsAreVisibleToAReaderWhileWriting) {
  pdamp::io::CsvWriter csv(path("energy.csv"), {"t", "closure"});
  EXPECT_EQ(csv.n_columns(), 2u);
  for (std::size_t k = 0; k < 3; ++k) {
    csv.row({2.5e-6 * static_cast<double>(k), 1e-9});
    // Flushed per row: another reader sees the header and every row so far while the writer is still open.
    std::ifstream partial(path("energy.csv"));
    std::string line;
    std::size_t n_lines = 0;
    while (std::getline(partial, line)) ++n_lines;
    EXPECT_EQ(n_lines, k + 2);
  }
  EXPECT_THROW(csv.row({1.0, 2.0, 3.0}), pdamp::Error);
}

// csv.hpp promises "full precision": every double read back from the text is the double that was written.
TEST_F(OutputFormats, CsvHeaderAndRowsRoundTripAtFullPrecision) {
  const std::vector<std::string> columns = {"t", "kinetic_translational", "closure"};
  const std::vector<std::vector<double>> rows = {
      {0.0, 1.0 / 3.0, -1e-300}, {2.5e-6, 12345.678901234, 6.02214076e23}, {5e-6, -0.0, 2.0 / 7.0}};
  {
    pdamp::io::CsvWriter csv(path("energy.csv"), columns);
    for (const std::vector<double>& row : rows) csv.row(row);
  }
  std::ifstream in(path("energy.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "t,kinetic_translational,closure");
  for (const std::vector<double>& expected : rows) {
    ASSERT_TRUE(std::getline(in, line));
    const std::vector<std::string> cells = split(line, ',');
    ASSERT_EQ(cells.size(), expected.size()) << line;
    for (std::size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(std::stod(cells[k]), expected[k]) << "column " << columns[k] << " of: " << line;
    }
  }
  EXPECT_FALSE(std::getline(in, line)) << "extra line: " << line;
}

TEST_F(OutputFormats, JsonDumpIsValidJsonWithValuesAndOrderKept) {
  pdamp::io::JsonObject energy;
  energy.set("kinetic", 1.0 / 3.0).set("closure", -2.5e-10);
  pdamp::io::JsonObject summary;
  summary.set("status", "ok")
      .set("reason", std::string("say \"hi\" \\ back\nnext\ttab\x01"))
      .set("n_steps", std::int64_t{1234567890123})
      .set("threads", 2)
      .set("converged", true)
      .set("not_finite", std::numeric_limits<double>::infinity())
      .set_null("nothing")
      .set("energy", energy)
      .set("frequencies", std::vector<double>{1.5, 250.0, 1e-3})
      .set("empty", pdamp::io::JsonObject{});
  const std::string file = path("summary.json");
  pdamp::io::write_text_file(file, summary.dump());
  EXPECT_FALSE(fs::exists(file + ".tmp")) << "the temporary file of the atomic write is left behind";

  // Python prints each key with its value re-encoded compactly, in the order the file gives them.
  const std::string script =
      "import json,sys\n"
      "d = json.load(open(sys.argv[1]))\n"
      "for k, v in d.items(): print(k, json.dumps(v, separators=(',', ':')))\n";
  std::ofstream(path("check.py")) << script;
  const CommandResult r =
      run_command(python() + " " + quoted(path("check.py")) + " " + quoted(file) + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << "not valid JSON:\n" << r.output << "\n" << summary.dump();
  EXPECT_EQ(r.output,
            "status \"ok\"\n"
            "reason \"say \\\"hi\\\" \\\\ back\\nnext\\ttab\\u0001\"\n"
            "n_steps 1234567890123\n"
            "threads 2\n"
            "converged true\n"
            "not_finite null\n"
            "nothing null\n"
            "energy {\"kinetic\":0.3333333333,\"closure\":-2.5e-10}\n"
            "frequencies [1.5,250,0.001]\n"
            "empty {}\n");
}

TEST(Base64, MatchesRfc4648TestVectors) {
  const std::vector<std::pair<std::string, std::string>> vectors = {{"", ""},
                                                                    {"f", "Zg=="},
                                                                    {"fo", "Zm8="},
                                                                    {"foo", "Zm9v"},
                                                                    {"foob", "Zm9vYg=="},
                                                                    {"fooba", "Zm9vYmE="},
                                                                    {"foobar", "Zm9vYmFy"}};
  for (const auto& [text, expected] : vectors) {
    EXPECT_EQ(pdamp::io::base64_encode(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
              expected)
        << "\"" << text << "\"";
  }
}

TEST(Base64, EncodesHighBytesWithoutSignExtension) {
  const std::uint8_t bytes[] = {0xff, 0xfe, 0xfd, 0x80, 0x00};
  EXPECT_EQ(pdamp::io::base64_encode(bytes, 3), "//79");
  EXPECT_EQ(pdamp::io::base64_encode(bytes, 5), "//79gAA=");
  EXPECT_EQ(pdamp::io::base64_encode(bytes + 3, 1), "gA==");
}

TEST(Base64, StreamedInPiecesOfAnySizeEqualsTheWholeEncoded) {
  // 200,000 bytes, more than one of the writer's blocks, given in pieces of 0 to 99,999 bytes.
  std::vector<std::uint8_t> bytes(200000);
  std::uint32_t state = 12345;
  for (std::uint8_t& b : bytes) b = static_cast<std::uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  const std::string whole = pdamp::io::base64_encode(bytes.data(), bytes.size());
  for (const std::vector<std::size_t>& pieces :
       {std::vector<std::size_t>{1, 1, 1, 1, 2, 0, 5, 99999}, {2, 2, 2, 7, 65536}, {200000}, {3, 1, 49152}}) {
    std::ostringstream out;
    pdamp::io::Base64Writer writer(out);
    std::size_t at = 0;
    for (std::size_t k = 0; at < bytes.size(); ++k) {
      const std::size_t n = std::min(pieces[k % pieces.size()], bytes.size() - at);
      writer.write(bytes.data() + at, n);
      at += n;
    }
    writer.finish();
    EXPECT_EQ(out.str(), whole) << "first piece " << pieces.front();
  }
  for (std::size_t tail : {1u, 2u, 4u, 5u}) {  // the padded last group
    std::ostringstream out;
    pdamp::io::Base64Writer writer(out);
    writer.write(bytes.data(), 1);
    writer.write(bytes.data() + 1, tail - 1);
    writer.finish();
    EXPECT_EQ(out.str(), pdamp::io::base64_encode(bytes.data(), tail)) << tail << " bytes";
  }
}

}  // namespace
