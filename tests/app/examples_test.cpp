// Every shipped example under examples/ loads and validates: cases through `pdamp check`, studies through
// `pdamp study --dry-run` (which checks every variant, or, for a study that prepares its packings first, the
// packing case), packings through `pdamp check` as well. A new example
// is picked up without touching this test.
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

std::string kind_of(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  const std::regex kind(R"(^kind:\s*([a-z_]+))");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, kind)) return m[1];
  return "";
}

class Examples : public ScratchTest {};

TEST_F(Examples, EveryExampleLoadsAndValidates) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(PDAMP_SOURCE_DIR) / "examples"))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  ASSERT_GE(files.size(), 5u);
  int studies = 0, cases = 0;
  for (const fs::path& file : files) {
    const std::string kind = kind_of(file);
    ASSERT_FALSE(kind.empty()) << file << " has no kind";
    CommandResult r;
    if (kind != "study" && read_file(file).find("{prepared}") != std::string::npos) {
      continue;  // a study's base that names the study's prepared packings: validated by that study
    } else if (kind == "study") {
      r = pdamp("study " + quoted(file.string()) + " --dry-run --out " + quoted((dir_ / "study").string()));
      ++studies;
    } else {
      r = pdamp("check " + quoted(file.string()));
      ++cases;
    }
    EXPECT_EQ(r.exit_code, 0) << file << ": " << r.err << r.out;
  }
  EXPECT_GE(cases, 4);
  EXPECT_GE(studies, 1);
}

}  // namespace
