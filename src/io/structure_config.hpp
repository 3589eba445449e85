#pragma once
// The YAML input of a structure-only case (`kind: structure`): mesh (generated box with cavities, or a Gmsh
// file), material, clamp, loads with time curves, gravity, Rayleigh damping, time stepping and output.
// docs/input.md describes every key.
#include <yaml-cpp/yaml.h>

#include <string>

#include "fem/dynamics.hpp"
#include "fem/mesh.hpp"
#include "fem/structure.hpp"
#include "io/config_reader.hpp"

namespace pdamp::io {

struct StructureCaseConfig {
  fem::Mesh mesh;
  fem::StructureParams structure;
  fem::DynamicsParams dynamics;
  double duration = 0.0;             ///< s
  double snapshot_interval = 0.0;    ///< s between mesh VTU snapshots; 0: first and last only
  std::string monitor = "monitor";   ///< node set of one node, written to monitor.csv
  double checkpoint_interval = 0.0;  ///< s of simulated time between checkpoints; 0: none
  int threads = 1;
  YAML::Node resolved;
};

/// Reads the structure's part of a case: `mesh`, `material`, `clamp`, `loads`, `gravity`, `rayleigh`. Used by
/// structure-only and damper cases alike. `base_dir` resolves relative file names.
/// A generated box beyond the machine's free memory is refused before its nodes exist, unless `memory_guard`
/// is false.
void read_structure(MapReader& top, const std::string& base_dir, StructureCaseConfig& config,
                    bool memory_guard = true);

/// When the last load is released: the time its curve drops to zero for good (after its last non-zero
/// point), the latest over all loads; 0 when no load ends. Written to config.resolved.yaml as
/// derived.release_time; the damping analysis starts there.
double release_time(const fem::StructureParams& structure);

/// Reads the optional `newton:` map into n (defaults: n's values).
void read_newton(MapReader& top, fem::NewtonParams& n);

/// Reads and validates a whole structure-only case.
StructureCaseConfig read_structure_case(const YAML::Node& root, const std::string& base_dir);

/// Reads a load history CSV file with columns t,factor (header line first).
std::vector<std::pair<double, double>> read_curve_csv(const std::string& file);

}  // namespace pdamp::io
