#pragma once
// Files of a prepared jammed packing (packing.csv with id,x,y,z,r and packing_box.yaml with the box and its
// statistics), and the same problem as a LAMMPS data file and input script (packing.data, in.bench) for
// bench/compare_lammps.sh.
#include <string>

#include "dem/dem_system.hpp"
#include "scenario/jammed_box.hpp"

namespace pdamp::io {

void write_packing(const std::string& folder, const scenario::JammedBox& box);
scenario::JammedBox read_packing(const std::string& folder);

/// LAMMPS data file (atom_style sphere: id type diameter density x y z) and input script with the same
/// contact law: pair gran/hooke/history with Kn = k_N, Kt = k_T, gamma_n = d_N / m_eff of the median pair,
/// gamma_t = gamma_n (d_T = d_N), the same friction, walls, skin and time step; `steps` timed steps after 50
/// warm-up.
void write_lammps_benchmark(const std::string& folder, const scenario::JammedBox& box,
                            const dem::DemParams& params, int steps);

}  // namespace pdamp::io
