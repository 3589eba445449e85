#pragma once
// The pieces of the Dirichlet-Neumann iteration (coupled_system.hpp) that do not depend on where the powder
// lives: one process (CoupledSystem) or several ranks (DistributedCoupledSystem). Interface vectors are
// node-major, three components per interface node.
#include <span>
#include <vector>

#include "coupling/face_contact.hpp"
#include "fem/dynamics.hpp"

namespace pdamp::coupling {

enum class InterfacePredictor {
  kConstant,  ///< d_ps^1 = d_n
  kTaylor,    ///< d_ps^1 = d_n + dt v_n + dt^2/2 a_n
};

enum class Relaxation { kNone, kFixed, kAitken };

struct CouplingParams {
  double tolerance = 1e-3;  ///< epsilon of the criterion [m/s]
  int max_iterations = 50;
  bool continue_at_max = false;  ///< at the cap: false throws pdamp::Error, true warns and accepts the step
  InterfacePredictor predictor = InterfacePredictor::kTaylor;
  Relaxation relaxation = Relaxation::kNone;
  double relaxation_factor = 1.0;  ///< the fixed factor, or Aitken's first factor of every step
  bool full_reevaluation = false;  ///< restart the whole particle step each iteration (reference)
  int substeps = 1;                ///< powder steps per structural step (multi-rate stepping)
};

/// The interface nodes' displacements in `state`.
void interface_displacement(const InterfaceSurface& surface, const fem::StructureState& state,
                            std::vector<double>& d);

/// The start of a step of length h from the committed state `start`: d_start, and the first trial d_ps
/// (d_start, or with the predictor's Taylor terms).
void predict_interface(const InterfaceSurface& surface, const fem::StructureState& start,
                       InterfacePredictor predictor, double h, std::vector<double>& d_start,
                       std::vector<double>& d_ps);

/// The faces at trial displacements d_ps: node positions, and their motion over the step from d_start.
void interface_motion(const InterfaceSurface& surface, const std::vector<double>& d_ps,
                      const std::vector<double>& d_start, std::vector<Vec3>& node_position,
                      std::vector<Vec3>& node_step);

/// Multi-rate steps: the faces move linearly from d_start to d_ps over the m powder steps of a structural
/// step. The motion of each powder step, (d_ps - d_start) / m.
void substep_node_step(const InterfaceSurface& surface, const std::vector<double>& d_start,
                       const std::vector<double>& d_ps, int m, std::vector<Vec3>& node_step);
/// The node positions at the end of powder step j of m (exactly reference + d_ps at j = m).
void substep_node_position(const InterfaceSurface& surface, const std::vector<double>& d_start,
                           const std::vector<double>& d_ps, int j, int m, std::vector<Vec3>& node_position);
/// sum += weight f, node by node (the trapezoidal rule's sum of the node forces).
void add_weighted(std::vector<Vec3>& sum, std::span<const Vec3> f, double weight);

/// Full-size nodal force vector f from the interface nodes' forces, each divided by `divisor`.
void scatter_interface_force(const InterfaceSurface& surface, std::span<const Vec3> node_force,
                             double divisor, std::vector<double>& f);

/// The work of the interface forces on the structure over the step that took it from the interface
/// displacements d_start to those of `now`: the trapezoidal rule between force_before and force_after (forces
/// at the step's end), or force_after held over the step (`mean`: multi-rate steps' mean force).
double interface_work(const InterfaceSurface& surface, const fem::StructureState& now,
                      const std::vector<double>& d_start, const std::vector<double>& force_before,
                      const std::vector<double>& force_after, bool mean);

/// Adds the faces' forces and torques of the last evaluation to the near-wall particles of `powder` (a
/// DemSystem, or a DistributedDem's owned particles).
template <class Powder>
void add_face_forces(const FaceContactField& faces, Powder& powder) {
  const auto& f = faces.particle_force();
  const auto& t = faces.particle_torque();
  for (const dem::Index i : faces.near_wall_particles()) powder.add_force(i, f[i], t[i]);
}

/// The fixed point's state between the iterations of a step, and its update.
struct FixedPoint {
  std::vector<double> d_ps, d_new, residual, residual_before;
  double omega = 1.0;

  /// Iteration k with the structure's answer d_new: the residual r = d_new - d_ps and the criterion
  /// |r|_2 * scale. Returns whether it is below the tolerance; if not (and k is below the cap) relaxes d_ps
  /// (params.relaxation: none, fixed, or Aitken's factor from the last two residuals).
  bool update(const CouplingParams& params, int k, double scale, double& criterion);
};

}  // namespace pdamp::coupling
