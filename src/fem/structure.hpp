#pragma once
// The discretised structure: mesh + material + Dirichlet conditions + loads, with the DOF numbering,
// the sparse pattern (built once), element data precomputed in the reference configuration, the
// consistent mass, and the parallel, deterministic evaluation of internal force and tangent.
//
// DOF numbering: "full" DOFs are node-major, 3 n + i for node n and component i; "free" DOFs are the
// full DOFs without Dirichlet conditions, numbered in the same order. Field vectors (displacement,
// velocity, forces) are full-size; matrices (tangent, mass, K_eff) live on the free DOFs only, the
// Dirichlet DOFs eliminated (they are all zero-displacement conditions).
#include "fem/hex8.hpp"
#include "fem/loads.hpp"
#include "fem/material.hpp"
#include "fem/mesh.hpp"
#include "fem/sparse_cholesky.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pdamp::fem {

/// Everything that defines the structural problem, except the time integration.
struct StructureParams {
  SvkMaterial material;
  std::vector<DirichletCondition> dirichlet{DirichletCondition{}};
  std::vector<SurfaceLoad> surface_loads;
  Vec3 gravity{};  ///< body force per unit mass [m/s^2], constant in time
  RayleighDamping rayleigh;
  MeshChecks mesh_checks;
};

/// The paper's empty beam case of docs/model.md section 5 (clamp on z = 0, q = 1e5 Pa on face x = 0 along
/// +x with the ramp-hold-release curve, no gravity unless asked).
StructureParams paper_beam_params();

/// Scratch memory of internal-force evaluations (one per concurrent caller).
struct InternalForceWorkspace {
  std::vector<double> element_force;   ///< 24 per element
  std::vector<double> element_energy;  ///< 1 per element
};

class StructuralModel {
 public:
  /// Validates mesh and parameters (pdamp::Error naming what is wrong) and precomputes everything.
  StructuralModel(Mesh mesh, const StructureParams& params);

  const Mesh& mesh() const { return mesh_; }
  const StructureParams& params() const { return params_; }
  std::int32_t n_nodes() const { return mesh_.n_nodes(); }
  std::int32_t n_elements() const { return mesh_.n_elements(); }
  std::int32_t n_full_dofs() const { return 3 * mesh_.n_nodes(); }
  std::int32_t n_free_dofs() const { return static_cast<std::int32_t>(free_to_full_.size()); }
  /// Free index of full DOF k, or -1 if it carries a Dirichlet condition.
  std::span<const std::int32_t> full_to_free() const { return full_to_free_; }
  std::span<const std::int32_t> free_to_full() const { return free_to_full_; }
  /// Number of distinct element geometries found (1 for a uniform structured mesh).
  std::int32_t n_distinct_geometries() const { return static_cast<std::int32_t>(geometries_.size()); }
  double total_mass() const;

  /// Lower-triangle pattern of matrices on the free DOFs.
  const SymmetricPattern& pattern() const { return pattern_; }
  /// Consistent mass on the pattern.
  const std::vector<double>& mass_values() const { return mass_values_; }

  /// F_int(d) (full-size, node-major) [N] and the strain energy int (S:E)/2 dV [J] at the full-size
  /// displacement d. Parallel (OpenMP), bitwise independent of the thread count.
  void internal_force(std::span<const double> d, std::span<double> f, double* strain_energy,
                      InternalForceWorkspace& workspace) const;
  /// values += scale * K_T(d) on the pattern. Parallel by element colours, deterministic.
  void add_tangent(std::span<const double> d, double scale, std::span<double> values) const;
  /// y = M x on full-size vectors (node-level consistent mass; Dirichlet DOFs included).
  void apply_mass(std::span<const double> x, std::span<double> y) const;
  /// External force F_ext(t) of the surface loads and gravity (full-size) [N].
  void external_force(double t, std::span<double> f) const;

  /// Plain serial reference of internal_force (per-element hex8_internal_force_reference).
  void internal_force_reference(std::span<const double> d, std::span<double> f, double* strain_energy) const;

  /// Gathers the free entries of a full-size vector, and scatters back (Dirichlet entries set to 0).
  void gather_free(std::span<const double> full, std::span<double> free) const;
  void scatter_free(std::span<const double> free, std::span<double> full) const;

 private:
  struct Batch {
    std::int32_t elements[n_hex8_lanes];
    std::int32_t n_elements;
    std::int32_t geometry_batch;
  };

  Mesh mesh_;
  StructureParams params_;
  std::vector<std::int32_t> full_to_free_, free_to_full_;

  std::vector<Hex8Geometry> geometries_;        // distinct element geometries
  std::vector<std::int32_t> element_geometry_;  // per element, index into geometries_
  std::vector<Hex8GeometryBatch> geometry_batches_;
  std::vector<Batch> batches_;
  std::vector<std::int32_t> node_incidence_offsets_, node_incidence_;  // CSR node -> 8 e + a

  std::vector<std::int32_t> colour_offsets_, coloured_elements_;
  SymmetricPattern pattern_;
  std::vector<std::int32_t> scatter_;  // 576 per element: position in values of (r, c), or -1

  std::vector<double> mass_values_;
  std::vector<std::int32_t> node_mass_offsets_, node_mass_columns_;  // node-level scalar mass, CSR
  std::vector<double> node_mass_values_;

  std::vector<std::vector<double>> surface_load_vectors_;  // per surface load, unit curve factor
  std::vector<double> gravity_vector_;

  void number_dofs();
  void build_element_data();
  void build_pattern();
  void build_mass_and_loads();
};

/// Linear static displacement: K_0 d = f on the free DOFs (K_0 the tangent at d = 0), full-size
/// in and out. For initial deflections and small-load checks; one CHOLMOD factorisation.
std::vector<double> linear_static_displacement(const StructuralModel& model, std::span<const double> f);

}  // namespace pdamp::fem
