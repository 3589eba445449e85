// Inputs found by fuzzing the readers (docs/reliability.md, "Fuzzing"; the reproducers are in
// tests/fuzz/crashers/): each one crashed, hung, or let an exception other than pdamp::Error escape, which
// pdamp reports as an internal error. Each is now refused with a message naming the file or key.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/config_reader.hpp"
#include "io/damper_config.hpp"
#include "io/dem_config.hpp"
#include "io/packing_files.hpp"
#include "io/structure_config.hpp"
#include "scratch_folder.hpp"

namespace {

using namespace pdamp;

class MalformedFile : public ScratchFolder {};

/// The message of the pdamp::Error that `read` throws; any other exception fails the test.
template <typename Read>
std::string message_of(Read&& read) {
  try {
    read();
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

const std::string kStructure = R"(kind: structure
time: {dt: 1.0e-6, duration: 1.0e-4}
mesh:
  box:
    size: [0.004, 0.004, 0.006]
    element_size: 0.001
clamp:
  - {node_set: clamp, fixed: [true, true, true]}
loads:
  - {face_set: top, pressure: 1.0e5}
)";

std::string edited(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// tests/fuzz/crashers/case_yaml/leading_comma_hangs_yaml_cpp.yaml: yaml-cpp 0.7 yields empty documents at a
// stray ',' forever, and the duplicate-key pass read documents until there were none.
TEST_F(MalformedFile, AStrayCommaIsASyntaxErrorNotAHang) {
  const std::string alone = write("comma.yaml", ", kind: structure\n");
  EXPECT_EQ(message_of([&] { io::load_yaml_file(alone); }),
            alone + ":1:1: YAML syntax error: no value can start here (a stray ','?)");
  const std::string second = write("second.yaml", "kind: dem\n---\n,\n");
  EXPECT_EQ(message_of([&] { io::load_yaml_file(second); }),
            second + ":3:1: YAML syntax error: no value can start here (a stray ','?)");
  const std::string two = write("two.yaml", "kind: dem\n---\nkind: dem\n");
  EXPECT_EQ(io::load_yaml_file(two)["kind"].as<std::string>(), "dem") << "two documents still read";
}

// tests/fuzz/crashers/case_yaml/clamp_fixed_not_a_boolean.yaml: YAML::BadConversion escaped.
TEST_F(MalformedFile, ClampFixedThatIsNotABooleanNamesTheEntry) {
  const YAML::Node root = YAML::Load(edited(kStructure, "true, true, true", "true, true, fa:lse"));
  EXPECT_EQ(message_of([&] { io::read_structure_case(root, dir_.string()); }),
            "clamp[0].fixed[2]: fa:lse, expected true or false");
  const YAML::Node list = YAML::Load(edited(kStructure, "true, true, true", "true, [true], true"));
  EXPECT_EQ(message_of([&] { io::read_structure_case(list, dir_.string()); }),
            "clamp[0].fixed[1]: a list or mapping, expected true or false");
}

// The same kind of conversion, found by reading the readers for it: a set's `from` holding a list, and a key
// of packing.prepare.powder that is a list.
TEST_F(MalformedFile, ListsWhereWordsBelongAreRefused) {
  const YAML::Node from = YAML::Load(
      kStructure + "sets:\n  - {name: grip, from: [[x_min]], region: {min: [0, 0, 0], max: [1, 1, 1]}}\n");
  EXPECT_EQ(message_of([&] { io::read_structure_case(from, dir_.string()); }),
            "sets[0].from: expected a list of face set names, found a list or mapping in it");
  std::string damper = edited(kStructure, "kind: structure", "kind: damper");
  damper = edited(damper, "clamp:\n  - {node_set: clamp, fixed: [true, true, true]}\n", "");
  damper =
      edited(damper, "element_size: 0.001\n",
             "element_size: 0.001\n    cavities:\n      - {min: [0.001, 0.001, 0.001], size: [0.002, 0.002, "
             "0.003]}\n");
  damper +=
      "powder: {stiffness: 5642, restitution: 0.4, friction: 0.4}\n"
      "packing: {prepare: {packing_density: 0.55, powder: {[d50]: 1.0e-3}}}\n";
  EXPECT_EQ(message_of([&] { io::read_damper_case(YAML::Load(damper), dir_.string()); }),
            "packing.prepare.powder: a key that is not a word");
}

// tests/fuzz/crashers/packing_csv/header_without_n_particles.csv: YAML::BadConversion escaped.
TEST_F(MalformedFile, PackingHeaderWithoutParticleCountNamesTheKey) {
  const std::string path = write("p.csv",
                                 "# format: pdamp packing 1\n# box_size: [0.002, 0.001, 0.001]\nid,x,y,z,r\n"
                                 "0,0.0005,0.0005,0.0005,0.0004\n");
  const std::string message = message_of([&] { io::read_packing_file(path); });
  EXPECT_EQ(message.rfind(path + ": incomplete packing header", 0), 0u) << message;
}

// tests/fuzz/crashers/packing_csv/format_a_list.csv (by reading the reader while fixing the one above):
// `format:` as a list threw YAML::BadConversion from every packing reader, the powder case's included.
TEST_F(MalformedFile, PackingFormatThatIsAListIsNoPackingHeader) {
  const std::string path = write("p.csv", "# format: [pdamp, packing, 1]\nx,y,z,r\n0,0,0,1e-3\n");
  EXPECT_FALSE(io::read_packing_header(path).has_value());
  EXPECT_EQ(message_of([&] { io::read_packing_file(path); }),
            path + ": not a pdamp packing file (no '# format: pdamp packing 1' line)");
  EXPECT_EQ(io::read_particle_csv(path).size(), 1u);
}

// tests/fuzz/crashers/packing_csv/column_named_twice.csv: the second 'x' left four columns for five names,
// and 'r' (index 4) was read past the end of a row of four values (heap-buffer-overflow under
// AddressSanitizer).
TEST_F(MalformedFile, ParticleColumnNamedTwiceIsRefused) {
  const std::string path = write("p.csv", "x,x,y,z,r\n1,2,3,4\n");
  EXPECT_EQ(message_of([&] { io::read_particle_csv(path); }),
            path + ":1: column 'x' appears twice in the header");
}

}  // namespace
