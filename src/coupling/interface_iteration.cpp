#include "coupling/interface_iteration.hpp"

#include <algorithm>
#include <cmath>

namespace pdamp::coupling {

void interface_displacement(const InterfaceSurface& surface, const fem::StructureState& state,
                            std::vector<double>& d) {
  const auto& nodes = surface.nodes;
  d.resize(3 * nodes.size());
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int c = 0; c < 3; ++c) d[3 * k + c] = state.displacement[3 * nodes[k] + c];
}

void predict_interface(const InterfaceSurface& surface, const fem::StructureState& start,
                       InterfacePredictor predictor, double h, std::vector<double>& d_start,
                       std::vector<double>& d_ps) {
  interface_displacement(surface, start, d_start);
  d_ps = d_start;
  if (predictor != InterfacePredictor::kTaylor) return;
  const auto& nodes = surface.nodes;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const std::size_t dof = 3 * static_cast<std::size_t>(nodes[k]) + c;
      d_ps[3 * k + c] += h * start.velocity[dof] + 0.5 * h * h * start.acceleration[dof];
    }
}

void interface_motion(const InterfaceSurface& surface, const std::vector<double>& d_ps,
                      const std::vector<double>& d_start, std::vector<Vec3>& node_position,
                      std::vector<Vec3>& node_step) {
  node_position.resize(surface.n_nodes());
  node_step.resize(surface.n_nodes());
  for (std::size_t k = 0; k < surface.n_nodes(); ++k) {
    const Vec3 d{d_ps[3 * k], d_ps[3 * k + 1], d_ps[3 * k + 2]};
    const Vec3 d0{d_start[3 * k], d_start[3 * k + 1], d_start[3 * k + 2]};
    node_position[k] = surface.reference[k] + d;
    node_step[k] = d - d0;
  }
}

void substep_node_step(const InterfaceSurface& surface, const std::vector<double>& d_start,
                       const std::vector<double>& d_ps, int m, std::vector<Vec3>& node_step) {
  node_step.resize(surface.n_nodes());
  for (std::size_t k = 0; k < surface.n_nodes(); ++k) {
    const Vec3 d0{d_start[3 * k], d_start[3 * k + 1], d_start[3 * k + 2]};
    const Vec3 d1{d_ps[3 * k], d_ps[3 * k + 1], d_ps[3 * k + 2]};
    node_step[k] = (1.0 / m) * (d1 - d0);
  }
}

void substep_node_position(const InterfaceSurface& surface, const std::vector<double>& d_start,
                           const std::vector<double>& d_ps, int j, int m, std::vector<Vec3>& node_position) {
  node_position.resize(surface.n_nodes());
  const double fraction = static_cast<double>(j) / m;
  for (std::size_t k = 0; k < surface.n_nodes(); ++k) {
    const Vec3 d0{d_start[3 * k], d_start[3 * k + 1], d_start[3 * k + 2]};
    const Vec3 d1{d_ps[3 * k], d_ps[3 * k + 1], d_ps[3 * k + 2]};
    node_position[k] = surface.reference[k] + (j == m ? d1 : d0 + fraction * (d1 - d0));
  }
}

void add_weighted(std::vector<Vec3>& sum, std::span<const Vec3> f, double weight) {
  sum.resize(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) sum[k] += weight * f[k];
}

void scatter_interface_force(const InterfaceSurface& surface, std::span<const Vec3> node_force,
                             double divisor, std::vector<double>& f) {
  std::fill(f.begin(), f.end(), 0.0);
  const auto& nodes = surface.nodes;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int c = 0; c < 3; ++c) f[3 * nodes[k] + c] = node_force[k][c] / divisor;
}

double interface_work(const InterfaceSurface& surface, const fem::StructureState& now,
                      const std::vector<double>& d_start, const std::vector<double>& force_before,
                      const std::vector<double>& force_after, bool mean) {
  double work = 0.0;
  for (std::size_t k = 0; k < surface.nodes.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const std::size_t dof = 3 * static_cast<std::size_t>(surface.nodes[k]) + c;
      const double f = mean ? force_after[dof] : 0.5 * (force_before[dof] + force_after[dof]);
      work += f * (now.displacement[dof] - d_start[3 * k + c]);
    }
  return work;
}

bool FixedPoint::update(const CouplingParams& params, int k, double scale, double& criterion) {
  const std::size_t n = d_new.size();
  residual.resize(n);
  double r2 = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    residual[q] = d_new[q] - d_ps[q];
    r2 += residual[q] * residual[q];
  }
  criterion = std::sqrt(r2) * scale;
  if (criterion < params.tolerance) return true;
  if (k == params.max_iterations) return false;
  // Relaxation of the interface displacements.
  if (params.relaxation == Relaxation::kNone) {
    omega = 1.0;
  } else if (params.relaxation == Relaxation::kAitken && k > 1) {
    // omega_k = -omega_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2 (Irons-Tuck, as in Kuettler &
    // Wall).
    double num = 0.0, den = 0.0;
    for (std::size_t q = 0; q < n; ++q) {
      const double dr = residual[q] - residual_before[q];
      num += residual_before[q] * dr;
      den += dr * dr;
    }
    if (den > 0.0) omega = -omega * num / den;
  }
  for (std::size_t q = 0; q < n; ++q) d_ps[q] += omega * residual[q];
  residual_before = residual;
  return false;
}

}  // namespace pdamp::coupling
