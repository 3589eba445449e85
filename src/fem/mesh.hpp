#pragma once
// Hexahedral meshes of the structure: nodes, hex8 connectivity (CSR-free: a hex has exactly 8 nodes),
// named node sets and oriented face sets.
//
// A face set holds bilinear quadrilaterals whose node order gives, by the right-hand rule, the outward
// normal of the SOLID: on the outer surface it points away from the body, on a cavity wall it points
// into the cavity. Each face remembers the hex it bounds (for the coupling's contact search).
#include "core/vec3.hpp"
#include "fem/hex8.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pdamp::fem {

using Hex8Nodes = std::array<std::int32_t, 8>;

/// One quad4 face of the solid's boundary.
struct Quad4Face {
  std::array<std::int32_t, 4> nodes;  ///< node order: right-hand rule gives the solid's outward normal
  std::int32_t element = -1;          ///< the hex this face bounds
  std::int32_t local_face = -1;       ///< index into hex8_face_nodes
};

struct Mesh {
  std::vector<Vec3> nodes;                                     ///< reference coordinates [m]
  std::vector<Hex8Nodes> hexes;                                ///< node indices, Gmsh/VTK order
  std::map<std::string, std::vector<std::int32_t>> node_sets;  ///< sorted, unique node indices
  std::map<std::string, std::vector<Quad4Face>> face_sets;
  /// Ids in the source file (Gmsh tags), used in messages; empty for generated meshes (id = index).
  std::vector<std::int64_t> node_tags, element_tags;

  std::int32_t n_nodes() const { return static_cast<std::int32_t>(nodes.size()); }
  std::int32_t n_elements() const { return static_cast<std::int32_t>(hexes.size()); }
  /// Throws pdamp::Error naming the set and listing the available ones when `name` is missing.
  const std::vector<std::int32_t>& node_set(const std::string& name) const;
  const std::vector<Quad4Face>& face_set(const std::string& name) const;
  /// The only node of a one-node set (e.g. "monitor"); throws if the set is missing or has != 1 node.
  std::int32_t single_node(const std::string& name) const;
  Hex8Coords element_coordinates(std::int32_t element) const;
  /// Id of a node / element as the user knows it (file tag, or index for generated meshes).
  std::int64_t node_label(std::int32_t node) const { return node_tags.empty() ? node : node_tags[node]; }
  std::int64_t element_label(std::int32_t e) const { return element_tags.empty() ? e : element_tags[e]; }
};

/// An axis-aligned box cavity [min_corner, min_corner + size] inside the body.
struct BoxCavity {
  Vec3 min_corner;
  Vec3 size;
};

/// A box [0, size] with box cavities, meshed by cubes of edge element_size. Defaults: the beam of
/// docs/model.md section 5 (20 x 20 x 132 mm, cavity 18 x 18 x 110 mm from z = 2 mm, h = 1 mm).
struct BoxMeshParams {
  Vec3 size{0.020, 0.020, 0.132};
  std::vector<BoxCavity> cavities{BoxCavity{{0.001, 0.001, 0.002}, {0.018, 0.018, 0.110}}};
  double element_size = 0.001;
};

/// Structured hex8 mesh of a box with cavities. Every size and cavity face must lie on the grid of
/// element_size (relative tolerance 1e-6), and cavities must lie strictly inside the box and not
/// overlap; otherwise pdamp::Error. Sets created:
///  - face and node sets "x_min", "x_max", "y_min", "y_max", "z_min", "z_max" (outer faces);
///  - "clamp" = "z_min", "load" = "x_min", "top" = "z_max";
///  - "cavity" (all cavity walls) and "cavity_0", "cavity_1", ... per cavity, normals into the cavity;
///  - node set "monitor": the node of the top face nearest to its centre.
Mesh make_box_mesh(const BoxMeshParams& params);

struct MeshChecks {
  /// Also require det J > 0 at the 8 corners (not only at the Gauss points). A non-positive corner
  /// Jacobian means the trilinear map folds near that corner. Some classic distorted test patches
  /// (MacNeal-Harder's 7-element cube) have one; switch off only for such deliberate cases.
  bool corners = true;
};

/// Checks node indices, unconnected nodes, set indices and every element's det J at its 8 Gauss points
/// (and 8 corners); throws pdamp::Error naming the element (index and node ids) or the nodes.
void validate_mesh(const Mesh& mesh, const MeshChecks& checks = {});

/// Adds face set and node set `name`: the faces of the face sets `from` whose four nodes lie in the box
/// [lo, hi] (tolerance 1e-9 of its size), and their nodes; e.g. the part of the outer surface held by a vice,
/// or the patch an impulse hammer strikes. Returns the number of faces; throws if `name` exists.
std::size_t add_region_set(Mesh& mesh, const std::string& name, const std::vector<std::string>& from, Vec3 lo,
                           Vec3 hi);

/// Adds (or replaces) node set `name` with the nodes of face set `name`.
void add_node_set_from_faces(Mesh& mesh, const std::string& name);

}  // namespace pdamp::fem
