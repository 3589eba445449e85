// Fuzz harness of the YAML case readers: the bytes are a case file, read as `pdamp check` reads it (the
// duplicate-key pass, `kind`, then the reader of that kind: dem, structure, damper, packing or study). The
// case sits in a scratch folder that also holds one small file of every kind a case may name, so that the
// readers behind `particles: {file: particles.csv}`, `packing: {file: packing.csv}`,
// `mesh: {gmsh: mesh.msh}`, `curve_file: curve.csv` and a study's `base: base.yaml` run too. The seeds in
// corpus/case_yaml name them.
#include <string>

#include "fuzz_support.hpp"
#include "io/config_reader.hpp"
#include "io/damper_config.hpp"
#include "io/dem_config.hpp"
#include "io/packing_config.hpp"
#include "io/packing_files.hpp"
#include "io/structure_config.hpp"
#include "io/study_config.hpp"

namespace {

using pdamp::fuzz::ScratchFolder;

/// Two unit hexes along x (h = 1 mm) with the surfaces "clamp" (z = 0), "load" (x = 0) and "cavity"
/// (y = 1 mm), and the point "monitor".
const char* const kMesh = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
4
0 1 "monitor"
2 2 "clamp"
2 3 "load"
2 5 "cavity"
$EndPhysicalNames
$Entities
1 0 3 1
1 0.001 0 0.001 1 1
1 0 0 0 0.002 0.001 0 1 2 0
2 0 0 0 0 0.001 0.001 1 3 0
3 0 0.001 0 0.002 0.001 0.001 1 5 0
1 0 0 0 0.002 0.001 0.001 0 0
$EndEntities
$Nodes
1 12 1 12
3 1 0 12
1
2
3
4
5
6
7
8
9
10
11
12
0 0 0
0.001 0 0
0.002 0 0
0 0.001 0
0.001 0.001 0
0.002 0.001 0
0 0 0.001
0.001 0 0.001
0.002 0 0.001
0 0.001 0.001
0.001 0.001 0.001
0.002 0.001 0.001
$EndNodes
$Elements
5 8 1 20
0 1 15 1
20 8
2 1 3 2
10 1 2 5 4
11 2 3 6 5
2 2 3 1
12 1 4 10 7
2 3 3 2
13 4 5 11 10
14 5 6 12 11
3 1 5 2
1 1 2 5 4 7 8 11 10
2 2 3 6 5 8 9 12 11
$EndElements
)";

const char* const kParticles = "id,x,y,z,r\n0,0.0005,0.0005,0.0005,0.0004\n1,0.0015,0.0005,0.0005,0.0004\n";

const char* const kCurve = "t,factor\n0,0\n0.001,1\n0.002,0\n";

const char* const kBase = R"(kind: damper
time: {dt: 1.0e-6, duration: 1.0e-4}
mesh: {gmsh: mesh.msh}
loads:
  - {face_set: load, pressure: 1.0e5, curve: [[0, 0], [5.0e-5, 1], [6.0e-5, 0]]}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
interface: cavity
packing: {file: packing.csv}
)";

/// Writes the fixtures into the folder.
bool write_fixtures(const ScratchFolder& f) {
  f.write("mesh.msh", kMesh);
  f.write("particles.csv", kParticles);
  f.write("curve.csv", kCurve);
  f.write("base.yaml", kBase);
  pdamp::scenario::PreparedPacking packing;
  packing.params.cavity_size = packing.box_size = {0.002, 0.001, 0.001};
  packing.particles.resize(2);
  packing.particles[0].position = {0.0005, 0.0005, 0.0005};
  packing.particles[1].position = {0.0015, 0.0005, 0.0005};
  for (int k = 0; k < 2; ++k) {
    packing.particles[k].id = static_cast<std::uint64_t>(k);
    packing.particles[k].radius = 0.0004;
  }
  pdamp::io::write_packing_file((f.path() / "packing.csv").string(), packing);
  return true;
}

/// The folder with the fixtures, made once per process.
const ScratchFolder& scratch() {
  static const ScratchFolder folder;
  static const bool written = write_fixtures(folder);
  (void)written;
  return folder;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = pdamp::io;
  const ScratchFolder& folder = scratch();
  const std::string file = folder.write("case.yaml", data, size);
  const std::string dir = folder.path().string();
  pdamp::fuzz::refuse_cleanly([&] {
    const YAML::Node root = io::load_yaml_file(file);
    const std::string kind = io::case_kind(root, file);
    if (kind == "dem") {
      io::read_dem_case(root, dir);
    } else if (kind == "structure") {
      io::read_structure_case(root, dir);
    } else if (kind == "damper") {
      const io::DamperCaseConfig config = io::read_damper_case(root, dir);
      if (config.prepare) io::packing_cache_name(config);
    } else if (kind == "packing") {
      io::read_packing_case(root);
    } else if (kind == "study") {
      io::read_study_file(file);
    }
  });
  return 0;
}
