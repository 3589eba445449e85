#pragma once
// The YAML input of a particle damper (`kind: damper`, MODEL.md section 5): the structure (as in structure
// cases), the powder's contact law, the packing placed into the cavity, the orientation (gravity), the
// coupling and the output. docs/input.md describes every key.
#include <yaml-cpp/yaml.h>

#include <string>

#include "io/config_reader.hpp"
#include "scenario/damper_case.hpp"

namespace pdamp::io {

struct DamperCaseConfig {
  scenario::DamperCase damper;
  YAML::Node resolved;
  int threads = 1;
  std::string orientation;     ///< upright, upside_down, horizontal, or custom (gravity given)
  double release_time = 0.0;   ///< s: when the last load drops to zero (the start of the damping analysis)
  std::string component = "ux";  ///< the monitor component analysed
  double analysis_from = 0.0;  ///< s: the analysis starts here (default: the release time)
  Vec3 cavity_lo, cavity_hi;   ///< bounding box of the interface faces
  std::string measured_file;   ///< a measured decay (CSV t,u) overlaid on the decay plot; empty: none
};

/// Gravity of the named orientation (MODEL.md section 5; the beam's axis is z, the load pushes along +x):
/// upright (clamp at the bottom) -z, upside_down (clamp at the top) +z, horizontal -y (beam horizontal, load
/// horizontal).
Vec3 orientation_gravity(const std::string& orientation, double g = 9.81);

DamperCaseConfig read_damper_case(const YAML::Node& root, const std::string& base_dir);

}  // namespace pdamp::io
