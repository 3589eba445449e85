#pragma once
// Files of a prepared jammed packing (packing.csv with id,x,y,z,r and packing_box.yaml with the box and its
// statistics), and the same problem as a LAMMPS data file and input script (packing.data, in.bench) for
// bench/compare_lammps.sh. Also the packing file of `pdamp prepare` (docs/prepare.md).
#include <optional>
#include <string>

#include "dem/dem_system.hpp"
#include "scenario/jammed_box.hpp"
#include "scenario/packing_preparation.hpp"

namespace pdamp::io {

void write_packing(const std::string& folder, const scenario::JammedBox& box);
scenario::JammedBox read_packing(const std::string& folder);

/// LAMMPS data file (atom_style sphere: id type diameter density x y z) and input script with the same
/// contact law: pair gran/hooke/history with Kn = k_N, Kt = k_T, gamma_n = d_N / m_eff of the median pair,
/// gamma_t = gamma_n (d_T = d_N), the same friction, walls, skin and time step; `steps` timed steps after 50
/// warm-up.
void write_lammps_benchmark(const std::string& folder, const scenario::JammedBox& box,
                            const dem::DemParams& params, int steps);

/// The packing file of `pdamp prepare`: a block of `# key: value` lines (YAML once the '# ' is stripped: the
/// box, achieved and target Phi, overlaps, seed, distribution, contact law, preparation), then a CSV table
/// `id,x,y,z,r` with positions relative to the box's lower corner [m]. read_particle_csv (and so `particles:
/// file:` of a powder case) reads the table as it is.
void write_packing_file(const std::string& path, const scenario::PreparedPacking& packing);

/// Reads a packing file back: the particles and the metadata its header holds. Errors name the file.
scenario::PreparedPacking read_packing_file(const std::string& path);

/// The metadata of a packing file without its particles, or nothing when the file has no pdamp packing
/// header (a plain particle CSV). A header that is there but incomplete is an error naming the file.
std::optional<scenario::PreparedPacking> read_packing_header(const std::string& path);

}  // namespace pdamp::io
