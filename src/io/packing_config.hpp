#pragma once
// The YAML input of packing preparation (`kind: packing`, `pdamp prepare`), validated as it is read.
// docs/prepare.md describes every key; defaults are the paper's powder and cavity (docs/model.md section 5),
// so that the paper's packing needs only `kind` and `packing_density`.
#include <yaml-cpp/yaml.h>

#include "io/config_reader.hpp"
#include "scenario/packing_preparation.hpp"

namespace pdamp::io {

struct PackingConfig {
  scenario::PackingParams params;
  YAML::Node resolved;  ///< every key with its value or default, plus a `derived` section
  int threads = 1;
};

/// The default stiffness rule: the paper's c_g = 0.055 and the V_max that gives its k_N = 5642 N/m at r_max =
/// 0.707385 mm and rho = 8000 kg/m^3 (0.3464 m/s). Kept fixed for scaled sizes, so that k_N scales with r_max
/// (docs/model.md section 5).
inline constexpr double kPaperPenetration = 0.055;
double paper_max_velocity();

/// Reads and validates a packing case.
PackingConfig read_packing_case(const YAML::Node& root);

}  // namespace pdamp::io
