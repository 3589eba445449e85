#include "fem/gmsh.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

namespace pdamp::fem {

namespace {

struct Reader {
  std::istream& in;
  const std::string& source;

  template <typename T>
  T next(const char* what) {
    T value;
    if (!(in >> value)) fail("{}: Gmsh file ended or is malformed while reading {}", source, what);
    return value;
  }
  void expect(const std::string& tag) {
    const auto word = next<std::string>(tag.c_str());
    PDAMP_REQUIRE(word == tag, "{}: expected {}, found '{}'", source, tag, word);
  }
  void skip_section(const std::string& name) {
    const std::string end = "$End" + name.substr(1);
    std::string word;
    while (in >> word)
      if (word == end) return;
    fail("{}: section {} has no {}", source, name, end);
  }
};

/// Gmsh's node count of an element type (the types a hex mesh file may contain).
int nodes_of_type(int type) {
  switch (type) {
    case 1:
      return 2;  // line
    case 2:
      return 3;  // triangle
    case 3:
      return 4;  // quadrangle
    case 4:
      return 4;  // tetrahedron
    case 5:
      return 8;  // hexahedron
    case 6:
      return 6;  // prism
    case 7:
      return 5;  // pyramid
    case 15:
      return 1;  // point
    case 8:
      return 3;  // line3
    case 9:
      return 6;  // triangle6
    case 10:
      return 9;  // quadrangle9
    case 11:
      return 10;  // tetrahedron10
    case 12:
      return 27;  // hexahedron27
    case 16:
      return 8;  // quadrangle8
    case 17:
      return 20;  // hexahedron20
    default:
      return -1;
  }
}

const char* type_name(int type) {
  switch (type) {
    case 4:
      return "tetrahedron";
    case 6:
      return "prism";
    case 7:
      return "pyramid";
    case 11:
      return "tetrahedron10";
    case 12:
      return "hexahedron27";
    case 17:
      return "hexahedron20";
    default:
      return "non-hex8";
  }
}

}  // namespace

Mesh read_gmsh(std::istream& input, const std::string& source) {
  Reader r{input, source};
  std::map<int, std::string> physical_names[4];         // by dimension, tag -> name
  std::map<int, std::vector<int>> entity_physicals[4];  // by dimension, entity tag -> physical tags
  std::unordered_map<std::int64_t, std::int32_t> node_of_tag;
  Mesh mesh;
  struct GroupElement {
    int dim;
    int physical;
    int type;
    std::int64_t tag;
    std::vector<std::int32_t> nodes;
  };
  std::vector<GroupElement> group_elements;
  bool have_format = false, have_nodes = false, have_elements = false;

  std::string word;
  while (input >> word) {
    if (word == "$MeshFormat") {
      const auto version = r.next<std::string>("the version");
      const int file_type = r.next<int>("the file type");
      r.next<int>("the data size");
      PDAMP_REQUIRE(version.rfind("4.1", 0) == 0, "{}: MSH version {} is not supported (need 4.1)", source,
                    version);
      PDAMP_REQUIRE(file_type == 0, "{}: binary MSH is not supported (save as ASCII 4.1)", source);
      r.expect("$EndMeshFormat");
      have_format = true;
    } else if (word == "$PhysicalNames") {
      const int n = r.next<int>("the number of physical names");
      for (int k = 0; k < n; ++k) {
        const int dim = r.next<int>("a physical dimension");
        const int tag = r.next<int>("a physical tag");
        std::string name;
        std::getline(input, name);
        const auto first = name.find('"'), last = name.rfind('"');
        PDAMP_REQUIRE(dim >= 0 && dim <= 3 && first != std::string::npos && last > first,
                      "{}: malformed physical name entry {}", source, k);
        physical_names[dim][tag] = name.substr(first + 1, last - first - 1);
      }
      r.expect("$EndPhysicalNames");
    } else if (word == "$Entities") {
      int count[4];
      for (int& c : count) c = r.next<int>("entity counts");
      for (int dim = 0; dim < 4; ++dim) {
        for (int k = 0; k < count[dim]; ++k) {
          const int tag = r.next<int>("an entity tag");
          const int n_coords = dim == 0 ? 3 : 6;
          for (int c = 0; c < n_coords; ++c) r.next<double>("entity bounds");
          const int n_physical = r.next<int>("the number of physical tags");
          auto& list = entity_physicals[dim][tag];
          for (int p = 0; p < n_physical; ++p) list.push_back(std::abs(r.next<int>("a physical tag")));
          if (dim > 0) {
            const int n_bounding = r.next<int>("the number of bounding entities");
            for (int b = 0; b < n_bounding; ++b) r.next<int>("a bounding entity");
          }
        }
      }
      r.expect("$EndEntities");
    } else if (word == "$Nodes") {
      const auto n_blocks = r.next<std::int64_t>("the number of node blocks");
      r.next<std::int64_t>("the number of nodes");
      r.next<std::int64_t>("the minimum node tag");
      r.next<std::int64_t>("the maximum node tag");
      for (std::int64_t b = 0; b < n_blocks; ++b) {
        r.next<int>("the block's entity dimension");
        r.next<int>("the block's entity tag");
        const int parametric = r.next<int>("the parametric flag");
        const auto n = r.next<std::int64_t>("the block's node count");
        PDAMP_REQUIRE(n >= 0, "{}: node block {} has {} nodes, expected a count >= 0", source, b, n);
        // Grown as the tags are read, not sized by the count: a count beyond the file ends with the file.
        std::vector<std::int64_t> tags;
        for (std::int64_t k = 0; k < n; ++k) tags.push_back(r.next<std::int64_t>("a node tag"));
        for (const auto t : tags) {
          Vec3 x;
          x.x = r.next<double>("a coordinate");
          x.y = r.next<double>("a coordinate");
          x.z = r.next<double>("a coordinate");
          if (parametric) fail("{}: parametric node coordinates are not supported", source);
          PDAMP_REQUIRE(node_of_tag.emplace(t, mesh.n_nodes()).second, "{}: node tag {} appears twice",
                        source, t);
          mesh.nodes.push_back(x);
          mesh.node_tags.push_back(t);
        }
      }
      r.expect("$EndNodes");
      have_nodes = true;
    } else if (word == "$Elements") {
      PDAMP_REQUIRE(have_nodes, "{}: $Elements before $Nodes", source);
      const auto n_blocks = r.next<std::int64_t>("the number of element blocks");
      r.next<std::int64_t>("the number of elements");
      r.next<std::int64_t>("the minimum element tag");
      r.next<std::int64_t>("the maximum element tag");
      for (std::int64_t b = 0; b < n_blocks; ++b) {
        const int dim = r.next<int>("the block's entity dimension");
        const int entity = r.next<int>("the block's entity tag");
        const int type = r.next<int>("the block's element type");
        const auto n = r.next<std::int64_t>("the block's element count");
        const int n_nodes = nodes_of_type(type);
        PDAMP_REQUIRE(dim >= 0 && dim <= 3, "{}: element block {} has entity dimension {}, expected 0 to 3",
                      source, b, dim);
        PDAMP_REQUIRE(n_nodes > 0, "{}: element type {} (entity {} of dimension {}) is not supported", source,
                      type, entity, dim);
        const auto physicals_it = entity_physicals[dim].find(entity);
        for (std::int64_t k = 0; k < n; ++k) {
          const auto tag = r.next<std::int64_t>("an element tag");
          std::vector<std::int32_t> nodes(n_nodes);
          for (auto& id : nodes) {
            const auto t = r.next<std::int64_t>("an element node tag");
            const auto it = node_of_tag.find(t);
            PDAMP_REQUIRE(it != node_of_tag.end(), "{}: element {} refers to unknown node tag {}", source,
                          tag, t);
            id = it->second;
          }
          if (dim == 3) {
            PDAMP_REQUIRE(type == 5,
                          "{}: volume element {} is a {} (Gmsh type {}); only 8-node hexahedra (type 5) "
                          "are supported",
                          source, tag, type_name(type), type);
            Hex8Nodes hex;
            std::copy(nodes.begin(), nodes.end(), hex.begin());
            mesh.hexes.push_back(hex);
            mesh.element_tags.push_back(tag);
          } else if (physicals_it != entity_physicals[dim].end()) {
            for (const int p : physicals_it->second) group_elements.push_back({dim, p, type, tag, nodes});
          }
        }
      }
      r.expect("$EndElements");
      have_elements = true;
    } else if (!word.empty() && word[0] == '$') {
      r.skip_section(word);
    } else {
      fail("{}: unexpected '{}' outside a section", source, word);
    }
  }
  PDAMP_REQUIRE(have_format, "{}: no $MeshFormat section (not a Gmsh file?)", source);
  PDAMP_REQUIRE(have_elements && !mesh.hexes.empty(), "{}: no hexahedral elements", source);

  // Hex faces by their sorted node ids, to orient and attach the group quads.
  std::map<std::array<std::int32_t, 4>, std::vector<std::pair<std::int32_t, int>>> faces;
  for (std::int32_t e = 0; e < mesh.n_elements(); ++e)
    for (int f = 0; f < 6; ++f) {
      std::array<std::int32_t, 4> key;
      for (int v = 0; v < 4; ++v) key[v] = mesh.hexes[e][hex8_face_nodes[f][v]];
      std::sort(key.begin(), key.end());
      faces[key].push_back({e, f});
    }
  const auto group_name = [&](int dim, int physical) {
    const auto it = physical_names[dim].find(physical);
    return it != physical_names[dim].end() ? it->second : "physical_" + std::to_string(physical);
  };
  std::map<std::string, std::set<std::int32_t>> node_sets;
  for (const GroupElement& g : group_elements) {
    const std::string name = group_name(g.dim, g.physical);
    node_sets[name].insert(g.nodes.begin(), g.nodes.end());
    if (g.dim != 2) continue;
    PDAMP_REQUIRE(g.type == 3,
                  "{}: surface group '{}' holds element {} of Gmsh type {}; face sets need quads (type 3)",
                  source, name, g.tag, g.type);
    std::array<std::int32_t, 4> key;
    std::copy(g.nodes.begin(), g.nodes.end(), key.begin());
    std::sort(key.begin(), key.end());
    const auto it = faces.find(key);
    PDAMP_REQUIRE(it != faces.end(), "{}: quad {} of surface group '{}' is not a face of any hexahedron",
                  source, g.tag, name);
    PDAMP_REQUIRE(
        it->second.size() == 1,
        "{}: quad {} of surface group '{}' lies inside the mesh (shared by elements {} and {}); face "
        "sets must lie on the boundary",
        source, g.tag, name, mesh.element_label(it->second[0].first),
        mesh.element_label(it->second[1].first));
    const auto [e, f] = it->second.front();
    Quad4Face face;
    for (int v = 0; v < 4; ++v) face.nodes[v] = mesh.hexes[e][hex8_face_nodes[f][v]];
    face.element = e;
    face.local_face = f;
    mesh.face_sets[name].push_back(face);
  }
  for (auto& [name, ids] : node_sets)
    mesh.node_sets[name] = std::vector<std::int32_t>(ids.begin(), ids.end());
  validate_mesh(mesh);
  return mesh;
}

Mesh read_gmsh_file(const std::string& path) {
  std::ifstream file(path);
  PDAMP_REQUIRE(file.good(), "cannot open Gmsh mesh '{}'", path);
  return read_gmsh(file, path);
}

}  // namespace pdamp::fem
