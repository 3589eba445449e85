#pragma once
// The YAML input of a particle damper (`kind: damper`, docs/model.md section 5): the structure (as in
// structure cases), the powder's contact law, the packing placed into the cavity, the orientation (gravity),
// the coupling and the output. docs/input.md describes every key.
#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>

#include "io/config_reader.hpp"
#include "io/progress.hpp"
#include "scenario/damper_case.hpp"
#include "scenario/packing_preparation.hpp"

namespace pdamp::io {

struct DamperCaseConfig {
  scenario::DamperCase damper;
  YAML::Node resolved;
  double checkpoint_interval = 0.0;  ///< s of simulated time between checkpoints; 0: none
  int threads = 1;
  std::string orientation;       ///< upright, upside_down, horizontal, or custom (gravity given)
  double release_time = 0.0;     ///< s: when the last load drops to zero (the start of the damping analysis)
  std::string component = "ux";  ///< the monitor component analysed
  int component_axis = 0;        ///< the same as an index: 0 ux, 1 uy, 2 uz
  double analysis_from = 0.0;    ///< s: the analysis starts here (default: the release time)
  Vec3 cavity_lo, cavity_hi;     ///< bounding box of the interface faces
  std::string measured_file;     ///< a measured decay (CSV t,u) overlaid on the decay plot; empty: none
  double wall_overlap_limit = 0.1;  ///< packing.max_wall_overlap, fraction of the radius
  // The packing: read now (file, list, generate), or prepared at run time (prepare).
  bool prepare = false;
  scenario::PackingParams packing_params;  ///< with prepare
  YAML::Node packing_resolved;             ///< the packing's resolved keys (the cache key)
  double packing_density = 0.0;            ///< Phi of the packing: from its file's metadata, or estimated
  double packing_max_overlap = 0.0;        ///< from the packing's metadata, when known [m]
  std::string packing_source;              ///< file path, cache path, or "list" / "generate"
  /// The packing file's metadata (no particles), when the packing came from a pdamp packing file.
  std::optional<scenario::PreparedPacking> packing_meta;
};

/// Puts the particles of a packing into the cavity: shifts them by `shift` and checks that none reaches
/// beyond the cavity's bounding box by more than `limit` of its radius (pdamp::Error naming `key`).
void place_in_cavity(std::vector<dem::ParticleInit>& particles, const Vec3& shift,
                     const DamperCaseConfig& config, const std::string& key);

/// The file name of the prepared packing in a cache folder, "packing_<key>.csv", the key a hash of the
/// packing's resolved keys (those that change the packing).
std::string packing_cache_name(const DamperCaseConfig& config);

/// With packing.prepare: reads the packing from the cache folder if it was prepared before with the same
/// keys, else prepares it (progress on `progress`) and stores it there; then places it into the cavity.
/// Without prepare, does nothing.
void ensure_packing(DamperCaseConfig& config, const std::string& cache_dir, int threads,
                    ProgressLine* progress);

/// Gravity of the named orientation (docs/model.md section 5; the beam's axis is z, the load pushes along
/// +x): upright (clamp at the bottom) -z, upside_down (clamp at the top) +z, horizontal -y (beam horizontal,
/// load horizontal).
Vec3 orientation_gravity(const std::string& orientation, double g = 9.81);

/// `check_only` (pdamp check) leaves a large generated packing unmade where its region shows that it fits the
/// cavity (io::DeferredParticles): the configuration then holds no particles, `resolved.derived` their count,
/// and the packing density is the count times the distribution's mean particle volume.
DamperCaseConfig read_damper_case(const YAML::Node& root, const std::string& base_dir,
                                  bool check_only = false);

}  // namespace pdamp::io
