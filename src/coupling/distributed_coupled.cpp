#include "coupling/distributed_coupled.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "core/error.hpp"

namespace pdamp::coupling {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// One interface node's force in a sparse reduction.
struct NodeForce {
  std::int32_t node = 0;
  std::int32_t unused = 0;
  Vec3 force;
};

}  // namespace

DistributedCoupledSystem::DistributedCoupledSystem(const Communicator& comm, dem::DistributedDem& powder,
                                                   fem::StructuralDynamics* structure,
                                                   InterfaceSurface interface, const CouplingParams& params,
                                                   double face_friction)
    : comm_(comm), powder_(powder), structure_(structure), params_(params), faces_(std::move(interface), [&] {
        FaceContactParams p;
        p.law = powder.engine().params().law;
        if (face_friction >= 0.0) p.law.friction = face_friction;
        p.dt = powder.engine().params().dt;
        p.margin = powder.engine().params().skin;
        p.n_threads = powder.engine().params().n_threads;
        return p;
      }()) {
  PDAMP_REQUIRE(root() == (structure_ != nullptr), "coupling on rank {}: the structure belongs to rank 0",
                comm_.rank());
  PDAMP_REQUIRE(!params_.full_reevaluation,
                "coupling.reevaluation: full is a one-process reference; on several ranks the powder is "
                "evaluated once per step");
  PDAMP_REQUIRE(params_.tolerance > 0.0, "coupling.tolerance: {}, must be > 0", params_.tolerance);
  PDAMP_REQUIRE(params_.max_iterations >= 1, "coupling.max_iterations: {}, must be >= 1",
                params_.max_iterations);
  PDAMP_REQUIRE(params_.substeps >= 1, "coupling.substeps: {}, must be >= 1", params_.substeps);
  const std::size_t n_if = faces_.surface().n_nodes();
  d_start_.assign(3 * n_if, 0.0);
  node_position_.resize(n_if);
  node_step_.resize(n_if);
  if (root()) {
    const double dt_powder = powder_.engine().params().dt, dt_structure = structure_->params().dt;
    PDAMP_REQUIRE(std::abs(params_.substeps * dt_powder - dt_structure) <= 1e-12 * dt_structure,
                  "coupling: the structure's time step {} is not {} x the powder's {}", dt_structure,
                  params_.substeps, dt_powder);
    const std::size_t n_full = static_cast<std::size_t>(structure_->model().n_full_dofs());
    interface_force_.assign(n_full, 0.0);
    trial_force_.assign(n_full, 0.0);
    structure_->set_initial_state({}, {}, 0.0);
    interface_displacement(faces_.surface(), structure_->state(), d_start_);
  }
  comm_.broadcast(d_start_);
  fixed_point_.d_ps = d_start_;

  // The initial state: each rank's particles against the faces at rest, in both partitions.
  faces_.replace_particles(powder_.engine().particles(), powder_.engine().ghost_flags(), {});
  powder_.set_listener(this);
  evaluate_faces(fixed_point_.d_ps, 0.0);
  faces_.commit();
  add_face_forces(faces_, powder_);
  powder_.share_forces();
  const dem::ContactEnergy e = faces_.committed_energy(powder_.engine().particles());
  powder_.add_initial_energy(
      comm_.sum(e.normal_spring + e.tangential_spring + e.rolling_spring + e.adhesion));
  reduce_interface_force(faces_.node_force(), 1.0, interface_force_);
  if (root()) {
    structure_->set_initial_state(
        {}, {}, 0.0, interface_force_,
        params_.substeps > 1 ? fem::InterfaceTiming::kStepMean : fem::InterfaceTiming::kAtStepEnd);
  }
}

DistributedCoupledSystem::~DistributedCoupledSystem() {
  powder_.set_listener(nullptr);
}

void DistributedCoupledSystem::evaluate_faces(const std::vector<double>& d_ps, double history_dt) {
  interface_motion(faces_.surface(), d_ps, d_start_, node_position_, node_step_);
  faces_.evaluate(powder_.engine().particles(), node_position_, node_step_, history_dt,
                  powder_.n_redistributions());
}

void DistributedCoupledSystem::reduce_interface_force(std::span<const Vec3> node_force, double divisor,
                                                      std::vector<double>& f) {
  // Sparse or dense, whichever is smaller for this rank now; rank 0 tells them apart by their length (a
  // sparse list is always shorter than the dense vector).
  const std::size_t n_if = node_force.size();
  const std::size_t dense_bytes = n_if * sizeof(Vec3);
  std::vector<NodeForce> sparse;
  for (std::size_t k = 0; k < n_if; ++k) {
    const Vec3& v = node_force[k];
    if (v.x != 0.0 || v.y != 0.0 || v.z != 0.0) sparse.push_back({static_cast<std::int32_t>(k), 0, v});
  }
  std::vector<std::byte> bytes;
  if (sparse.size() * sizeof(NodeForce) < dense_bytes) {
    bytes.resize(sparse.size() * sizeof(NodeForce));
    if (!bytes.empty()) std::memcpy(bytes.data(), sparse.data(), bytes.size());
    ++reduction_.n_sparse;
  } else {
    bytes.resize(dense_bytes);
    if (!bytes.empty()) std::memcpy(bytes.data(), node_force.data(), dense_bytes);
  }
  ++reduction_.n_reductions;
  reduction_.bytes_sent += static_cast<std::int64_t>(bytes.size());
  reduction_.bytes_dense += static_cast<std::int64_t>(dense_bytes);
  reduction_.nodes_loaded += static_cast<std::int64_t>(sparse.size());
  const std::vector<std::vector<std::byte>> all = comm_.gather(std::move(bytes));
  if (!root()) return;
  // In rank order, whatever each rank's form: the same sums either way.
  std::vector<Vec3> total(n_if);
  for (const std::vector<std::byte>& from : all) {
    if (from.size() == dense_bytes) {
      std::vector<Vec3> dense(n_if);
      if (n_if > 0) std::memcpy(dense.data(), from.data(), dense_bytes);
      for (std::size_t k = 0; k < n_if; ++k) total[k] += dense[k];
    } else {
      std::vector<NodeForce> list(from.size() / sizeof(NodeForce));
      if (!list.empty()) std::memcpy(list.data(), from.data(), from.size());
      for (const NodeForce& r : list) total[r.node] += r.force;
    }
  }
  scatter_interface_force(faces_.surface(), total, divisor, f);
}

void DistributedCoupledSystem::start_step(double h) {
  const std::size_t n = d_start_.size();
  if (root()) {
    predict_interface(faces_.surface(), structure_->state(), params_.predictor, h, d_start_,
                      fixed_point_.d_ps);
    time_ = structure_->state().time;
  }
  std::vector<double> message(1 + 2 * n);
  if (root()) {
    message[0] = time_;
    std::copy(d_start_.begin(), d_start_.end(), message.begin() + 1);
    std::copy(fixed_point_.d_ps.begin(), fixed_point_.d_ps.end(), message.begin() + 1 + n);
  }
  comm_.broadcast(message);
  time_ = message[0];
  std::copy(message.begin() + 1, message.begin() + 1 + n, d_start_.begin());
  fixed_point_.d_ps.assign(message.begin() + 1 + n, message.end());
  fixed_point_.omega = params_.relaxation_factor;
}

bool DistributedCoupledSystem::solve_and_judge(int k, double scale, fem::InterfaceTiming timing) {
  const auto t0 = Clock::now();
  const std::size_t n = d_start_.size();
  std::vector<double> message(3 + n);
  if (root()) {
    const fem::StepReport& newton = structure_->solve_step(trial_force_, timing);
    interface_displacement(faces_.surface(), structure_->trial(), fixed_point_.d_new);
    double criterion = 0.0;
    const bool converged = fixed_point_.update(params_, k, scale, criterion);
    message[0] = converged ? 1.0 : 0.0;
    message[1] = criterion;
    message[2] = newton.iterations;
    std::copy(fixed_point_.d_ps.begin(), fixed_point_.d_ps.end(), message.begin() + 3);
  }
  comm_.broadcast(message);  // every rank waits here for rank 0's solve
  report_.criterion = message[1];
  report_.structural_iterations += static_cast<int>(message[2]);
  report_.iterations = k;
  fixed_point_.d_ps.assign(message.begin() + 3, message.end());
  statistics_.structure_seconds += seconds_since(t0);
  return message[0] != 0.0;
}

void DistributedCoupledSystem::fail_unconverged() {
  const double h = params_.substeps * powder_.engine().params().dt;
  if (!params_.continue_at_max) {
    fail(
        "coupling did not converge at step {} (t = {:.9g} s): criterion {:.6g} m/s after {} iterations, "
        "epsilon {:.6g} (raise coupling.max_iterations, use relaxation, or set coupling.on_max_iterations: "
        "continue)",
        statistics_.n_steps + 1, time_ + h, report_.criterion, report_.iterations, params_.tolerance);
  }
  report_.at_cap = true;
}

const CouplingStepReport& DistributedCoupledSystem::step() {
  const int m = params_.substeps;
  const double dt = powder_.engine().params().dt;
  const double h = root() ? structure_->params().dt : m * dt;
  report_ = CouplingStepReport{};
  start_step(h);
  const double scale = 1.0 / (h * std::sqrt(static_cast<double>(d_start_.size())));
  bool converged = false;
  double wall_work = 0.0;
  if (m == 1) {
    auto t0 = Clock::now();
    powder_.begin_step();
    statistics_.particle_seconds += seconds_since(t0);
    for (int k = 1; k <= params_.max_iterations && !converged; ++k) {
      t0 = Clock::now();
      evaluate_faces(fixed_point_.d_ps, dt);
      reduce_interface_force(faces_.node_force(), 1.0, trial_force_);
      statistics_.face_seconds += seconds_since(t0);
      converged = solve_and_judge(k, scale, fem::InterfaceTiming::kAtStepEnd);
    }
    if (!converged) fail_unconverged();
    t0 = Clock::now();
    add_face_forces(faces_, powder_);
    powder_.finish_step();
    powder_.add_boundary_energy(faces_.dissipated(), faces_.wall_work());
    faces_.commit();
    wall_work = faces_.wall_work();
    statistics_.particle_seconds += seconds_since(t0);
  } else {
    auto t0 = Clock::now();
    if (!saved_powder_) {
      saved_powder_ = std::make_unique<dem::DistributedDem>(powder_);
      saved_faces_ = std::make_unique<FaceContactField>(faces_);
    } else {
      *saved_powder_ = powder_;
      *saved_faces_ = faces_;
    }
    statistics_.restore_seconds += seconds_since(t0);
    for (int k = 1; k <= params_.max_iterations && !converged; ++k) {
      if (k > 1) {
        t0 = Clock::now();
        powder_ = *saved_powder_;
        faces_ = *saved_faces_;
        statistics_.restore_seconds += seconds_since(t0);
      }
      run_substeps(fixed_point_.d_ps, &wall_work);
      t0 = Clock::now();
      reduce_interface_force(node_force_sum_, m, trial_force_);
      statistics_.face_seconds += seconds_since(t0);
      converged = solve_and_judge(k, scale, fem::InterfaceTiming::kStepMean);
    }
    if (!converged) fail_unconverged();
  }
  accept(wall_work);
  return report_;
}

void DistributedCoupledSystem::run_substeps(const std::vector<double>& d_ps, double* wall_work) {
  // CoupledSystem::run_substeps on this rank's particles: the trapezoidal rule over the step's m powder
  // steps, f_0 this rank's part of the last evaluation of the step before.
  const int m = params_.substeps;
  const double dt = powder_.engine().params().dt;
  const auto& surface = faces_.surface();
  const std::size_t n_nodes = surface.n_nodes();
  node_force_sum_.assign(n_nodes, Vec3{});
  add_weighted(node_force_sum_, faces_.node_force(), 0.5);
  substep_node_step(surface, d_start_, d_ps, m, node_step_);
  *wall_work = 0.0;
  for (int j = 1; j <= m; ++j) {
    auto t0 = Clock::now();
    powder_.begin_step();
    statistics_.particle_seconds += seconds_since(t0);
    t0 = Clock::now();
    substep_node_position(surface, d_start_, d_ps, j, m, node_position_);
    faces_.evaluate(powder_.engine().particles(), node_position_, node_step_, dt,
                    powder_.n_redistributions());
    add_weighted(node_force_sum_, faces_.node_force(), j == m ? 0.5 : 1.0);
    statistics_.face_seconds += seconds_since(t0);
    t0 = Clock::now();
    add_face_forces(faces_, powder_);
    powder_.finish_step();
    powder_.add_boundary_energy(faces_.dissipated(), faces_.wall_work());
    *wall_work += faces_.wall_work();
    faces_.commit();
    statistics_.particle_seconds += seconds_since(t0);
  }
}

void DistributedCoupledSystem::accept(double step_wall_work) {
  const double h = params_.substeps * powder_.engine().params().dt;
  if (root()) {
    const auto t0 = Clock::now();
    structure_->commit_step();
    statistics_.structure_seconds += seconds_since(t0);
    // The interface work on the structure as CoupledSystem::accept books it.
    const fem::StructureState& now = structure_->state();
    interface_energy_.work_on_structure +=
        interface_work(faces_.surface(), now, d_start_, interface_force_, trial_force_, params_.substeps > 1);
    interface_force_.swap(trial_force_);
    time_ = now.time;
  } else {
    time_ += h;
  }
  interface_energy_.work_on_particles += step_wall_work;
  ++statistics_.n_steps;
  statistics_.n_iterations += report_.iterations;
  statistics_.max_iterations = std::max(statistics_.max_iterations, report_.iterations);
  if (report_.at_cap) ++statistics_.n_steps_at_cap;
}

void DistributedCoupledSystem::before_redistribution(const dem::DistributedDem& powder) {
  leaving_ = faces_.committed_contacts(powder.engine().particles());
}

void DistributedCoupledSystem::after_redistribution(const dem::DistributedDem& powder) {
  // Each particle's face contacts go where the particle went: the owner of its position then.
  std::vector<std::vector<ParticleFaceContacts>> send(comm_.size());
  for (const ParticleFaceContacts& r : leaving_) {
    const int owner = powder.decomposition().owner(r.position);
    n_face_contacts_moved_ += owner != comm_.rank() ? 1 : 0;
    send[owner].push_back(r);
  }
  leaving_.clear();
  const std::vector<std::vector<ParticleFaceContacts>> arrived = comm_.exchange_records(send);
  std::vector<ParticleFaceContacts> mine;
  for (const auto& from : arrived) mine.insert(mine.end(), from.begin(), from.end());
  faces_.replace_particles(powder.engine().particles(), powder.engine().ghost_flags(), mine);
}

InterfaceEnergy DistributedCoupledSystem::interface_energy() const {
  std::vector<double> v{interface_energy_.work_on_structure, interface_energy_.work_on_particles};
  comm_.sum_in_place(v);
  return InterfaceEnergy{v[0], v[1]};
}

dem::EnergyLedger DistributedCoupledSystem::powder_energy() const {
  dem::EnergyLedger ledger = powder_.energy();
  const dem::ContactEnergy e = faces_.committed_energy(powder_.engine().particles());
  std::vector<double> v{e.normal_spring, e.tangential_spring, e.rolling_spring, e.adhesion};
  comm_.sum_in_place(v);
  ledger.normal_spring += v[0];
  ledger.tangential_spring += v[1];
  ledger.rolling_spring += v[2];
  ledger.adhesion += v[3];
  return ledger;
}

double DistributedCoupledSystem::max_overlap() const {
  return comm_.max(std::max(powder_.engine().max_overlap(), faces_.max_overlap()));
}

std::vector<int> DistributedCoupledSystem::owned_contact_counts() const {
  std::vector<int> counts = powder_.owned_contact_counts();
  const std::vector<int> face_counts = faces_.contact_counts(powder_.engine().particles());
  const std::vector<std::uint8_t>& ghost = powder_.engine().ghost_flags();
  std::size_t k = 0;
  for (std::size_t i = 0; i < face_counts.size(); ++i) {
    if (ghost.empty() || ghost[i] == 0) counts[k++] += face_counts[i];
  }
  return counts;
}

}  // namespace pdamp::coupling
