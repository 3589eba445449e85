// Mesh generator, validation errors and Gmsh MSH 4.1 import.
#include "fem/mesh.hpp"
#include "fem/gmsh.hpp"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

namespace pdamp::fem {
namespace {

std::string error_of(const auto& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

Vec3 face_normal(const Mesh& mesh, const Quad4Face& f) {
  std::array<Vec3, 4> X;
  for (int a = 0; a < 4; ++a) X[a] = mesh.nodes[f.nodes[a]];
  const Vec3 n = quad4_area_vector(X);
  return n / norm(n);
}

TEST(BoxMesh, PaperBeamHasExpectedCountsAndSets) {
  const Mesh mesh = make_box_mesh(BoxMeshParams{});
  EXPECT_EQ(mesh.n_elements(), 20 * 20 * 132 - 18 * 18 * 110);  // 17,160
  EXPECT_NO_THROW(validate_mesh(mesh));
  EXPECT_EQ(mesh.face_set("clamp").size(), 400u);
  EXPECT_EQ(mesh.face_set("load").size(), 20u * 132u);
  // Cavity walls: 2 (18 x 18) + 4 (18 x 110) faces, normals into the cavity.
  const auto& cavity = mesh.face_set("cavity");
  EXPECT_EQ(cavity.size(), 2u * 18 * 18 + 4u * 18 * 110);
  const Vec3 centre{0.010, 0.010, 0.057};
  for (const Quad4Face& f : cavity) {
    Vec3 c;
    for (const auto id : f.nodes) c += 0.25 * mesh.nodes[id];
    const Vec3 n = face_normal(mesh, f);
    // Into the cavity: toward the cavity's axis / centre along the face's normal direction.
    EXPECT_GT(dot(n, centre - c), 0.0);
  }
  for (const Quad4Face& f : mesh.face_set("load")) EXPECT_NEAR(face_normal(mesh, f).x, -1.0, 1e-12);
  for (const Quad4Face& f : mesh.face_set("clamp")) EXPECT_NEAR(face_normal(mesh, f).z, -1.0, 1e-12);
  const Vec3 monitor = mesh.nodes[mesh.single_node("monitor")];
  EXPECT_NEAR(monitor.x, 0.010, 1e-15);
  EXPECT_NEAR(monitor.y, 0.010, 1e-15);
  EXPECT_NEAR(monitor.z, 0.132, 1e-15);
}

TEST(BoxMesh, SeveralCavitiesGetTheirOwnFaceSets) {
  BoxMeshParams p;
  p.size = {0.004, 0.003, 0.008};
  p.cavities = {BoxCavity{{0.001, 0.001, 0.001}, {0.002, 0.001, 0.002}},
                BoxCavity{{0.001, 0.001, 0.005}, {0.001, 0.001, 0.002}}};
  p.element_size = 0.001;
  const Mesh mesh = make_box_mesh(p);
  EXPECT_EQ(mesh.n_elements(), 4 * 3 * 8 - 4 - 2);
  // Walls: 2 (ab + bc + ca) faces of each box cavity.
  EXPECT_EQ(mesh.face_set("cavity_0").size(), 2u * (2 * 1 + 1 * 2 + 2 * 2));
  EXPECT_EQ(mesh.face_set("cavity_1").size(), 2u * (1 * 1 + 1 * 2 + 2 * 1));
  EXPECT_EQ(mesh.face_set("cavity").size(),
            mesh.face_set("cavity_0").size() + mesh.face_set("cavity_1").size());
  BoxMeshParams overlapping = p;
  overlapping.cavities[1].min_corner.z = 0.002;
  EXPECT_THROW(make_box_mesh(overlapping), Error);
  BoxMeshParams open = p;
  open.cavities[1].min_corner.z = 0.006;  // reaches the top face: not a closed cavity
  EXPECT_THROW(make_box_mesh(open), Error);
}

// Found by fuzzing (docs/reliability.md, "Fuzzing"): 1e300 elements along x overflowed the conversion to int
// (undefined behaviour), and 3000^3 elements the 32-bit node numbers.
TEST(BoxMesh, RefusesMoreNodesThanThirtyTwoBitsNumber) {
  BoxMeshParams p;
  p.cavities.clear();
  p.size = {1.0e300, 0.004, 0.006};
  p.element_size = 0.001;
  const std::string along_x = error_of([&] { make_box_mesh(p); });
  EXPECT_NE(along_x.find("size.x = 1e+300 m is 1e+303 elements"), std::string::npos) << along_x;
  p.size = {3.0, 3.0, 3.0};
  const std::string in_all = error_of([&] { make_box_mesh(p); });
  EXPECT_NE(in_all.find("a box of 3000 x 3000 x 3000 elements has more than the 2^31 nodes"),
            std::string::npos)
      << in_all;
}

TEST(BoxMesh, RejectsCavityOffTheGrid) {
  BoxMeshParams p;
  p.cavities[0].min_corner.z = 0.0025;
  const std::string message = error_of([&] { make_box_mesh(p); });
  EXPECT_NE(message.find("cavities[0].min_corner[2]"), std::string::npos) << message;
  EXPECT_NE(message.find("not a multiple"), std::string::npos) << message;
}

TEST(MeshValidation, NamesInvertedElementWithIndexAndNodes) {
  BoxMeshParams p;
  p.size = {0.002, 0.001, 0.001};
  p.cavities.clear();
  Mesh mesh = make_box_mesh(p);
  ASSERT_EQ(mesh.n_elements(), 2);
  std::swap(mesh.hexes[1][0], mesh.hexes[1][4]);  // mirror element 1 through its mid-plane
  const std::string message = error_of([&] { validate_mesh(mesh); });
  EXPECT_NE(message.find("element 1 (nodes"), std::string::npos) << message;
  EXPECT_NE(message.find("inverted"), std::string::npos) << message;
  std::ostringstream ids;
  for (int a = 0; a < 8; ++a) ids << (a ? " " : "") << mesh.hexes[1][a];
  EXPECT_NE(message.find(ids.str()), std::string::npos) << message;

  // A degenerate element (two nodes at the same place).
  Mesh flat = make_box_mesh(p);
  flat.nodes[flat.hexes[0][6]] = flat.nodes[flat.hexes[0][2]];
  EXPECT_NE(error_of([&] { validate_mesh(flat); }).find("element 0"), std::string::npos);
}

TEST(MeshValidation, ReportsUnconnectedNodesAndMissingSets) {
  BoxMeshParams p;
  p.size = {0.002, 0.001, 0.001};
  p.cavities.clear();
  Mesh mesh = make_box_mesh(p);
  mesh.nodes.push_back({1.0, 1.0, 1.0});
  const std::string message = error_of([&] { validate_mesh(mesh); });
  EXPECT_NE(message.find("unconnected"), std::string::npos) << message;
  EXPECT_NE(message.find(std::to_string(mesh.n_nodes() - 1)), std::string::npos) << message;

  const std::string missing = error_of([&] { mesh.node_set("lid"); });
  EXPECT_NE(missing.find("node set 'lid' not found"), std::string::npos) << missing;
  EXPECT_NE(missing.find("clamp"), std::string::npos) << missing;  // lists what exists
  EXPECT_NE(error_of([&] { mesh.face_set("lid"); }).find("face set 'lid'"), std::string::npos);
}

/// Two unit hexes along x (nodes 1..12 on a 3 x 2 x 2 grid, h = 1 mm), with physical surfaces "clamp"
/// (z = 0, quads deliberately listed with inward orientation) and "load" (x = 0), and a physical point
/// "monitor". Optionally, the second volume element is a tetrahedron.
std::string two_hex_msh(bool with_tet = false) {
  std::ostringstream s;
  s << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"
    << "$PhysicalNames\n4\n0 1 \"monitor\"\n2 2 \"clamp\"\n2 3 \"load\"\n3 4 \"solid\"\n$EndPhysicalNames\n"
    << "$Entities\n1 0 2 1\n"
    << "1 0.001 0 0.001 1 1\n"
    << "1 0 0 0 0.002 0.001 0 1 2 0\n"
    << "2 0 0 0 0 0.001 0.001 1 3 0\n"
    << "1 0 0 0 0.002 0.001 0.001 1 4 0\n$EndEntities\n";
  // node tag = 1 + i + 3 j + 6 k
  s << "$Nodes\n1 12 1 12\n3 1 0 12\n";
  for (int t = 1; t <= 12; ++t) s << t << "\n";
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) s << i * 0.001 << " " << j * 0.001 << " " << k * 0.001 << "\n";
  s << "$EndNodes\n";
  const auto tag = [](int i, int j, int k) { return 1 + i + 3 * j + 6 * k; };
  s << "$Elements\n" << (with_tet ? 5 : 4) << " " << (with_tet ? 7 : 6) << " 1 20\n";
  s << "0 1 15 1\n20 " << tag(1, 0, 1) << "\n";  // the generator's monitor: top node nearest the centre
  s << "2 1 3 2\n";  // clamp quads, listed counter-clockwise seen from +z (inward)
  s << "10 " << tag(0, 0, 0) << " " << tag(1, 0, 0) << " " << tag(1, 1, 0) << " " << tag(0, 1, 0) << "\n";
  s << "11 " << tag(1, 0, 0) << " " << tag(2, 0, 0) << " " << tag(2, 1, 0) << " " << tag(1, 1, 0) << "\n";
  s << "2 2 3 1\n12 " << tag(0, 0, 0) << " " << tag(0, 1, 0) << " " << tag(0, 1, 1) << " " << tag(0, 0, 1)
    << "\n";
  s << "3 1 5 2\n";
  for (int e = 0; e < 2; ++e) {
    s << e + 1;
    const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                              {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    for (const auto& c : corner) s << " " << tag(e + c[0], c[1], c[2]);
    s << "\n";
  }
  if (with_tet) s << "3 1 4 1\n3 1 2 4 7\n";
  s << "$EndElements\n";
  return s.str();
}

TEST(GmshImport, ReproducesGeneratorSets) {
  std::istringstream in(two_hex_msh());
  const Mesh imported = read_gmsh(in, "two_hex.msh");
  BoxMeshParams p;
  p.size = {0.002, 0.001, 0.001};
  p.cavities.clear();
  const Mesh generated = make_box_mesh(p);
  ASSERT_EQ(imported.n_nodes(), generated.n_nodes());
  ASSERT_EQ(imported.n_elements(), generated.n_elements());
  const auto coordinates = [](const Mesh& m, const std::vector<std::int32_t>& ids) {
    std::set<std::array<long, 3>> out;
    for (const auto id : ids)
      out.insert({std::lround(m.nodes[id].x * 1e6), std::lround(m.nodes[id].y * 1e6),
                  std::lround(m.nodes[id].z * 1e6)});
    return out;
  };
  for (const std::string name : {"clamp", "load"}) {
    EXPECT_EQ(coordinates(imported, imported.node_set(name)),
              coordinates(generated, generated.node_set(name)))
        << name;
    ASSERT_EQ(imported.face_set(name).size(), generated.face_set(name).size()) << name;
    for (std::size_t k = 0; k < imported.face_set(name).size(); ++k) {
      const Vec3 ni = face_normal(imported, imported.face_set(name)[k]);
      const Vec3 ng = face_normal(generated, generated.face_set(name)[0]);
      EXPECT_NEAR(dot(ni, ng), 1.0, 1e-12) << name << " face " << k << " is not outward";
    }
  }
  EXPECT_EQ(coordinates(imported, {imported.single_node("monitor")}),
            coordinates(generated, {generated.single_node("monitor")}));
  EXPECT_EQ(imported.node_label(0), 1);  // Gmsh tags kept for messages
}

TEST(GmshImport, RejectsNonHexVolumeElement) {
  std::istringstream in(two_hex_msh(true));
  const std::string message = error_of([&] { read_gmsh(in, "tet.msh"); });
  EXPECT_NE(message.find("tet.msh: volume element 3 is a tetrahedron"), std::string::npos) << message;
}

TEST(GmshImport, RejectsOtherVersions) {
  std::istringstream in("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
  EXPECT_NE(error_of([&] { read_gmsh(in, "old.msh"); }).find("version 2.2"), std::string::npos);
}

/// two_hex_msh() with its first `from` replaced by `to`.
std::string edited_msh(const std::string& from, const std::string& to) {
  std::string text = two_hex_msh();
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// Found by fuzzing (tests/fuzz/crashers/gmsh/element_block_dimension_6.msh): the block's dimension indexed an
// array of four, out of bounds.
TEST(GmshImport, RefusesAnElementBlockOfDimensionBeyondThree) {
  std::istringstream in(edited_msh("3 1 5 2\n", "6 1 5 2\n"));
  const std::string message = error_of([&] { read_gmsh(in, "dim.msh"); });
  EXPECT_NE(message.find("dim.msh: element block 3 has entity dimension 6, expected 0 to 3"),
            std::string::npos)
      << message;
}

// Found by fuzzing (tests/fuzz/crashers/gmsh/node_block_count_negative.msh): a negative count escaped as
// std::length_error, and a huge one sized a vector before a single tag was read.
TEST(GmshImport, NodeCountsAreCheckedAgainstTheFileNotAllocated) {
  std::istringstream negative(edited_msh("3 1 0 12\n", "3 1 0 -1\n"));
  const std::string message = error_of([&] { read_gmsh(negative, "n.msh"); });
  EXPECT_NE(message.find("n.msh: node block 0 has -1 nodes, expected a count >= 0"), std::string::npos)
      << message;
  std::istringstream huge(edited_msh("3 1 0 12\n", "3 1 0 1000000000000000\n"));
  const std::string ended = error_of([&] { read_gmsh(huge, "n.msh"); });
  EXPECT_NE(ended.find("n.msh: Gmsh file ended or is malformed while reading a node tag"), std::string::npos)
      << ended;
}

}  // namespace
}  // namespace pdamp::fem
