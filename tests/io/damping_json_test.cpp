// JSON of a decay analysis and reading CSV time series back: arrays of objects, null for what is not
// available, CSV written by CsvWriter read back exactly, and errors that name the file, line and column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/csv_reader.hpp"
#include "io/damping_json.hpp"

namespace pdamp::io {
namespace {

namespace fs = std::filesystem;

TEST(JsonObject, ArraysOfObjectsAndStringsRenderAsJson) {
  JsonObject a, b;
  a.set("t_s", 0.5).set("zeta", 0.01);
  b.set("t_s", 1.5).set("zeta", std::nan(""));
  JsonObject out;
  out.set("cycles", std::vector<JsonObject>{a, b})
      .set("none", std::vector<JsonObject>{})
      .set("notes", std::vector<std::string>{"a \"b\"", "c"});
  EXPECT_EQ(out.dump(),
            "{\n"
            "  \"cycles\": [\n"
            "    {\"t_s\": 0.5, \"zeta\": 0.01},\n"
            "    {\"t_s\": 1.5, \"zeta\": null}\n"
            "  ],\n"
            "  \"none\": [],\n"
            "  \"notes\": [\"a \\\"b\\\"\", \"c\"]\n"
            "}\n");
}

TEST(DampingJson, WritesEveryKeyAndNullForMissingValues) {
  analysis::DampingResult r;
  r.zeta_1 = 0.02;
  r.zeta_2 = 0.021;
  r.frequency_hz = 640.5;
  r.frequency_from_minima_hz = 640.4;
  r.n_half_periods = 4;
  r.equilibrium = 1e-6;
  r.start_time = 6e-3;
  r.n_minima = 3;
  r.n_maxima = 2;
  r.extrema = {{7e-3, -1e-4, true, 10}, {7.8e-3, 9e-5, false, 20}};
  r.zeta_of_amplitude = {{7.8e-3, 9.5e-5, 0.02, true}};
  r.notes = {"zeta_bar_5: needs 6 local minima after t = 0.006 s, found 3"};
  JsonObject out;
  add_damping_json(out, r);
  add_frequency_shift_json(out, analysis::frequency_shift(640.5, 642.0));
  const std::string text = out.dump();
  for (const char* key : {"\"zeta_1\": 0.02,", "\"zeta_2\": 0.021,", "\"zeta_bar_5\": null,",
                          "\"frequency_hz\": 640.5,", "\"equilibrium_m\": 1e-06,", "\"n_minima\": 3,",
                          "{\"t_s\": 0.0078, \"amplitude_m\": 9.5e-05, \"zeta\": 0.02, \"side\": \"min\"}",
                          "{\"t_s\": 0.007, \"x_m\": -0.0001, \"kind\": \"min\"}",
                          "\"notes\": [\"zeta_bar_5: needs 6 local minima after t = 0.006 s, found 3\"]",
                          "\"frequency_empty_hz\": 642,", "\"frequency_shift_hz\": -1.5,",
                          "\"frequency_shift_relative\": -0.002336448598"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key << "\n" << text;
  }
}

class CsvReader : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pdamp_csv_reader_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(CsvReader, ReadsBackWhatCsvWriterWroteExactly) {
  const std::vector<double> row0 = {0.0, 1.0 / 3.0, -2.5e-17, 1e300}, row1 = {2.5e-6, -0.1, 0.0, 42.0};
  {
    CsvWriter writer(path("monitor.csv"), {"t", "ux", "uy", "uz"});
    writer.row(row0);
    writer.row(row1);
  }
  const CsvTable table = read_csv_table(path("monitor.csv"));
  ASSERT_EQ(table.columns, (std::vector<std::string>{"t", "ux", "uy", "uz"}));
  ASSERT_EQ(table.n_rows(), 2u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(table.values[k][0], row0[k]);
    EXPECT_EQ(table.values[k][1], row1[k]);
  }
  EXPECT_EQ(table.column("ux")[0], 1.0 / 3.0);
}

TEST_F(CsvReader, ErrorsNameTheFileLineAndColumn) {
  std::ofstream(path("bad.csv")) << "t,ux\n# a comment\n0,1\n\n1,abc\n";
  try {
    read_csv_table(path("bad.csv"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path("bad.csv") + ": line 5, column 'ux': 'abc' is not a number");
  }
  std::ofstream(path("short.csv")) << "t,ux\n0,1\n1\n";
  EXPECT_THROW(read_csv_table(path("short.csv")), Error);
  std::ofstream(path("good.csv")) << "t,ux\n0,1\n";
  try {
    read_csv_table(path("good.csv")).column("uz");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path("good.csv") + ": no column 'uz'; available: t, ux");
  }
  EXPECT_THROW(read_csv_table(path("missing.csv")), Error);
}

}  // namespace
}  // namespace pdamp::io
