#pragma once
// Import of hexahedral meshes in Gmsh's MSH 4.1 ASCII format.
//
// Mapping: every element of type 5 (hex8) on a volume entity becomes a hex (any other element type on
// a volume entity is an error). Physical groups become named sets by their physical name (or
// "physical_<tag>" if unnamed): a surface group's quads (type 3) become a face set (and a node set of
// their nodes), re-oriented to the outward normal of the hex they bound; a point or curve group
// becomes a node set (a physical point "monitor" names the monitor node). Node and element tags are
// kept for messages. The mesh is validated (validate_mesh) before it is returned.
#include "fem/mesh.hpp"

#include <istream>
#include <string>

namespace pdamp::fem {

/// Reads MSH 4.1 ASCII from `input`; `source` names it in error messages.
Mesh read_gmsh(std::istream& input, const std::string& source = "<stream>");
/// Reads the MSH 4.1 ASCII file at `path`.
Mesh read_gmsh_file(const std::string& path);

}  // namespace pdamp::fem
