#include "fem/mesh.hpp"

#include "core/error.hpp"

#include <fmt/ranges.h>
#include <algorithm>
#include <cmath>
#include <limits>

namespace pdamp::fem {

namespace {

std::string available_names(const auto& map) {
  std::vector<std::string> names;
  for (const auto& [name, value] : map) names.push_back(name);
  return names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "));
}

/// n = length / h, required to be an integer within a relative 1e-6.
int grid_count(double length, double h, const std::string& what) {
  const double n = length / h;
  const double rounded = std::round(n);
  PDAMP_REQUIRE(std::abs(n - rounded) <= 1e-6 * std::max(1.0, n),
                "mesh: {} = {} m is not a multiple of the element size {} m", what, length, h);
  // Nodes are numbered with 32 bits (Hex8Nodes); a count beyond that would not even convert to int.
  PDAMP_REQUIRE(std::abs(rounded) < std::numeric_limits<std::int32_t>::max(),
                "mesh: {} = {} m is {:g} elements of {} m, more than the 2^31 nodes a mesh can number", what,
                length, rounded, h);
  return static_cast<int>(rounded);
}

}  // namespace

const std::vector<std::int32_t>& Mesh::node_set(const std::string& name) const {
  const auto it = node_sets.find(name);
  PDAMP_REQUIRE(it != node_sets.end(), "mesh: node set '{}' not found; available: {}", name,
                available_names(node_sets));
  return it->second;
}

const std::vector<Quad4Face>& Mesh::face_set(const std::string& name) const {
  const auto it = face_sets.find(name);
  PDAMP_REQUIRE(it != face_sets.end(), "mesh: face set '{}' not found; available: {}", name,
                available_names(face_sets));
  return it->second;
}

std::int32_t Mesh::single_node(const std::string& name) const {
  const auto& set = node_set(name);
  PDAMP_REQUIRE(set.size() == 1, "mesh: node set '{}' must hold exactly one node, has {}", name, set.size());
  return set.front();
}

Hex8Coords Mesh::element_coordinates(std::int32_t element) const {
  Hex8Coords X;
  for (int a = 0; a < 8; ++a) X[a] = nodes[hexes[element][a]];
  return X;
}

void add_node_set_from_faces(Mesh& mesh, const std::string& name) {
  std::vector<std::int32_t> ids;
  for (const Quad4Face& f : mesh.face_set(name)) ids.insert(ids.end(), f.nodes.begin(), f.nodes.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  mesh.node_sets[name] = std::move(ids);
}

std::size_t add_region_set(Mesh& mesh, const std::string& name, const std::vector<std::string>& from, Vec3 lo,
                           Vec3 hi) {
  PDAMP_REQUIRE(!mesh.face_sets.count(name) && !mesh.node_sets.count(name),
                "set '{}' exists already in the mesh", name);
  const double tol = 1e-9 * std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-3});
  auto inside = [&](const Vec3& x) {
    for (int c = 0; c < 3; ++c)
      if (x[c] < lo[c] - tol || x[c] > hi[c] + tol) return false;
    return true;
  };
  std::vector<Quad4Face> faces;
  for (const std::string& source : from) {
    for (const Quad4Face& f : mesh.face_set(source)) {
      bool all = true;
      for (std::int32_t node : f.nodes) all = all && inside(mesh.nodes[node]);
      if (all) faces.push_back(f);
    }
  }
  mesh.face_sets[name] = std::move(faces);
  add_node_set_from_faces(mesh, name);
  return mesh.face_sets[name].size();
}

Mesh make_box_mesh(const BoxMeshParams& params) {
  const double h = params.element_size;
  PDAMP_REQUIRE(h > 0.0, "mesh.element_size: {}, must be > 0", h);
  const int nx = grid_count(params.size.x, h, "size.x");
  const int ny = grid_count(params.size.y, h, "size.y");
  const int nz = grid_count(params.size.z, h, "size.z");
  PDAMP_REQUIRE(nx > 0 && ny > 0 && nz > 0, "mesh: box size must be positive, got ({}, {}, {})",
                params.size.x, params.size.y, params.size.z);
  PDAMP_REQUIRE((nx + 1.0) * (ny + 1.0) * (nz + 1.0) < std::numeric_limits<std::int32_t>::max(),
                "mesh: a box of {} x {} x {} elements has more than the 2^31 nodes a mesh can number", nx, ny,
                nz);

  // Cell classification: 0 solid, k + 1 inside cavity k.
  const auto cell = [&](int i, int j, int k) { return (static_cast<std::size_t>(k) * ny + j) * nx + i; };
  std::vector<int> cell_kind(static_cast<std::size_t>(nx) * ny * nz, 0);
  for (std::size_t c = 0; c < params.cavities.size(); ++c) {
    const BoxCavity& cav = params.cavities[c];
    const std::string name = fmt::format("cavities[{}]", c);
    int lo[3], hi[3];
    const int n[3] = {nx, ny, nz};
    for (int d = 0; d < 3; ++d) {
      lo[d] = grid_count(cav.min_corner[d], h, fmt::format("{}.min_corner[{}]", name, d));
      hi[d] = lo[d] + grid_count(cav.size[d], h, fmt::format("{}.size[{}]", name, d));
      PDAMP_REQUIRE(lo[d] >= 1 && hi[d] <= n[d] - 1 && hi[d] > lo[d],
                    "mesh: {} must lie strictly inside the box with walls of at least one element; "
                    "extent along axis {} is [{}, {}] m, box [0, {}] m",
                    name, d, cav.min_corner[d], cav.min_corner[d] + cav.size[d], n[d] * h);
    }
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i) {
          PDAMP_REQUIRE(cell_kind[cell(i, j, k)] == 0, "mesh: {} overlaps cavities[{}]", name,
                        cell_kind[cell(i, j, k)] - 1);
          cell_kind[cell(i, j, k)] = static_cast<int>(c) + 1;
        }
  }

  // Nodes: grid points touching at least one solid cell, numbered z-major.
  const auto grid_node = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * (ny + 1) + j) * (nx + 1) + i;
  };
  std::vector<std::int32_t> node_index(static_cast<std::size_t>(nx + 1) * (ny + 1) * (nz + 1), -1);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (cell_kind[cell(i, j, k)] != 0) continue;
        for (int a = 0; a < 8; ++a) {
          const int ci = i + (hex8_corner[a][0] > 0), cj = j + (hex8_corner[a][1] > 0),
                    ck = k + (hex8_corner[a][2] > 0);
          node_index[grid_node(ci, cj, ck)] = 0;
        }
      }
  Mesh mesh;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        std::int32_t& id = node_index[grid_node(i, j, k)];
        if (id < 0) continue;
        id = mesh.n_nodes();
        mesh.nodes.push_back({i * h, j * h, k * h});
      }

  const char* outer_names[6] = {"z_min", "z_max", "y_min", "y_max", "x_min", "x_max"};
  const int neighbour[6][3] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};
  for (const char* name : outer_names) mesh.face_sets[name];
  mesh.face_sets["cavity"];
  for (std::size_t c = 0; c < params.cavities.size(); ++c) mesh.face_sets[fmt::format("cavity_{}", c)];

  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (cell_kind[cell(i, j, k)] != 0) continue;
        Hex8Nodes hex;
        for (int a = 0; a < 8; ++a) {
          const int ci = i + (hex8_corner[a][0] > 0), cj = j + (hex8_corner[a][1] > 0),
                    ck = k + (hex8_corner[a][2] > 0);
          hex[a] = node_index[grid_node(ci, cj, ck)];
        }
        const auto element = mesh.n_elements();
        mesh.hexes.push_back(hex);
        for (int f = 0; f < 6; ++f) {
          const int ni = i + neighbour[f][0], nj = j + neighbour[f][1], nk = k + neighbour[f][2];
          Quad4Face face;
          for (int v = 0; v < 4; ++v) face.nodes[v] = hex[hex8_face_nodes[f][v]];
          face.element = element;
          face.local_face = f;
          if (ni < 0 || nj < 0 || nk < 0 || ni >= nx || nj >= ny || nk >= nz) {
            mesh.face_sets[outer_names[f]].push_back(face);
          } else if (const int kind = cell_kind[cell(ni, nj, nk)]; kind > 0) {
            mesh.face_sets["cavity"].push_back(face);
            mesh.face_sets[fmt::format("cavity_{}", kind - 1)].push_back(face);
          }
        }
      }
  mesh.face_sets["clamp"] = mesh.face_sets["z_min"];
  mesh.face_sets["load"] = mesh.face_sets["x_min"];
  mesh.face_sets["top"] = mesh.face_sets["z_max"];
  std::vector<std::string> names;
  for (const auto& [name, faces] : mesh.face_sets) names.push_back(name);
  for (const auto& name : names) add_node_set_from_faces(mesh, name);

  // Monitor: node of the top face nearest to its centre.
  const Vec3 centre{0.5 * params.size.x, 0.5 * params.size.y, nz * h};
  std::int32_t monitor = -1;
  double best = 0.0;
  for (const std::int32_t id : mesh.node_sets["top"]) {
    const double d = norm2(mesh.nodes[id] - centre);
    if (monitor < 0 || d < best) monitor = id, best = d;
  }
  mesh.node_sets["monitor"] = {monitor};
  return mesh;
}

void validate_mesh(const Mesh& mesh, const MeshChecks& checks) {
  const std::int32_t n_nodes = mesh.n_nodes();
  PDAMP_REQUIRE(mesh.n_elements() > 0, "mesh: no hexahedral elements");
  std::vector<char> used(n_nodes, 0);
  for (std::int32_t e = 0; e < mesh.n_elements(); ++e) {
    for (const std::int32_t id : mesh.hexes[e]) {
      PDAMP_REQUIRE(id >= 0 && id < n_nodes, "mesh: element {} refers to node index {}, mesh has {} nodes",
                    mesh.element_label(e), id, n_nodes);
      used[id] = 1;
    }
  }
  std::vector<std::int64_t> unconnected;
  for (std::int32_t i = 0; i < n_nodes; ++i)
    if (!used[i]) unconnected.push_back(mesh.node_label(i));
  if (!unconnected.empty()) {
    const std::size_t shown = std::min<std::size_t>(unconnected.size(), 10);
    fail("mesh: {} node(s) belong to no hexahedral element (unconnected): {}{}", unconnected.size(),
         fmt::join(unconnected.begin(), unconnected.begin() + shown, " "),
         unconnected.size() > shown ? " ..." : "");
  }
  for (std::int32_t e = 0; e < mesh.n_elements(); ++e) {
    int worst = 0;
    const double scaled = hex8_min_scaled_jacobian(mesh.element_coordinates(e), &worst, checks.corners);
    if (scaled <= 1e-8) {
      std::vector<std::int64_t> ids;
      for (const std::int32_t id : mesh.hexes[e]) ids.push_back(mesh.node_label(id));
      fail("mesh: element {} (nodes {}) is {}: det J / mean det J = {:.3g} at {} {}", mesh.element_label(e),
           fmt::join(ids, " "), scaled < 0.0 ? "inverted" : "degenerate", scaled,
           worst < 8 ? "Gauss point" : "corner node", worst % 8);
    }
  }
  for (const auto& [name, ids] : mesh.node_sets)
    for (const std::int32_t id : ids)
      PDAMP_REQUIRE(id >= 0 && id < n_nodes, "mesh: node set '{}' refers to node index {}", name, id);
  for (const auto& [name, faces] : mesh.face_sets)
    for (const Quad4Face& f : faces)
      for (const std::int32_t id : f.nodes)
        PDAMP_REQUIRE(id >= 0 && id < n_nodes, "mesh: face set '{}' refers to node index {}", name, id);
}

}  // namespace pdamp::fem
