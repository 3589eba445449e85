#include "dem/dem_system.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace pdamp::dem {
namespace {

/// Particles per work block. Blocks, not threads, define the order of every reduction.
constexpr Index kBlock = 256;

Index n_blocks_for(Index n) { return (n + kBlock - 1) / kBlock; }

}  // namespace


DemSystem::DemSystem(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls)
    : params_(params), particles_(std::move(particles)), walls_(std::move(walls)) {
  PDAMP_REQUIRE(params_.dt > 0.0, "time step {} must be > 0", params_.dt);
  PDAMP_REQUIRE(params_.skin > 0.0, "neighbour skin {} must be > 0", params_.skin);
  PDAMP_REQUIRE(params_.n_threads >= 1, "thread count {} must be >= 1", params_.n_threads);
  for (const PlaneWall& wall : walls_) {
    ContactLaw law = params_.law;
    if (wall.friction >= 0.0) law.friction = wall.friction;
    wall_laws_.push_back(law);
  }
  const bool adhesion = params_.law.has_adhesion();
  const bool rolling = params_.law.has_rolling();
  if (adhesion && rolling) {
    compute_ = &DemSystem::compute_forces<true, true>;
  } else if (adhesion) {
    compute_ = &DemSystem::compute_forces<true, false>;
  } else if (rolling) {
    compute_ = &DemSystem::compute_forces<false, true>;
  } else {
    compute_ = &DemSystem::compute_forces<false, false>;
  }
  const Index n = particles_.size();
  wall_history_.assign(walls_.size() * n, ContactHistory{});
  wall_active_.assign(walls_.size() * n, 0);
  wall_contact_force_.assign(walls_.size() * n, Vec3{});
  wall_contact_torque_.assign(walls_.size() * n, Vec3{});
  wall_force_.assign(walls_.size(), Vec3{});
  block_sums_.resize(n_blocks_for(n));
  for (BlockSums& sums : block_sums_) sums.wall_force.assign(walls_.size(), Vec3{});
  rebuild_neighbour_list();
  // The initial accelerations: forces at x_0 with v_0, histories not advanced, nothing dissipated.
  (this->*compute_)(0.0, false);
  accumulated_ = EnergyLedger{};
  accumulated_.initial_total = energy().current_total();
}

bool DemSystem::list_is_stale() const {
  const Index n = particles_.size();
  const double limit2 = 0.25 * params_.skin * params_.skin;
  int stale = 0;
#pragma omp parallel for reduction(| : stale) num_threads(params_.n_threads) schedule(static)
  for (Index i = 0; i < n; ++i) {
    if (norm2(particles_.position[i] - position_at_build_[i]) > limit2) stale = 1;
  }
  return stale != 0;
}

void DemSystem::rebuild_neighbour_list() {
  const Index n = particles_.size();
  PairList old_pairs = std::move(pairs_);
  std::vector<ContactHistory> old_history = std::move(pair_history_);
  const double margin = params_.skin + (params_.law.has_adhesion() ? params_.law.adhesion_distance : 0.0);
  build_pair_list(particles_.position, particles_.radius, margin, params_.n_threads, pairs_);
  position_at_build_ = particles_.position;
  ++n_list_builds_;

  // Carry each surviving pair's history over: both rows are sorted by partner, so a merge finds them.
  std::vector<Vec3> old_force = std::move(pair_force_), old_torque_i = std::move(pair_torque_i_),
                    old_torque_j = std::move(pair_torque_j_);
  pair_history_.assign(pairs_.n_pairs(), ContactHistory{});
  pair_active_.assign(pairs_.n_pairs(), 0);
  pair_force_.assign(pairs_.n_pairs(), Vec3{});
  pair_torque_i_.assign(pairs_.n_pairs(), Vec3{});
  pair_torque_j_.assign(pairs_.n_pairs(), Vec3{});
  if (!old_pairs.partners.empty()) {
#pragma omp parallel for schedule(static) num_threads(params_.n_threads)
    for (Index i = 0; i < n; ++i) {
      std::uint32_t k_old = old_pairs.offsets[i];
      const std::uint32_t old_end = old_pairs.offsets[i + 1];
      for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
        while (k_old < old_end && old_pairs.partners[k_old] < pairs_.partners[k]) ++k_old;
        if (k_old < old_end && old_pairs.partners[k_old] == pairs_.partners[k]) {
          pair_history_[k] = old_history[k_old];
          pair_active_[k] = old_history[k_old].touching | old_history[k_old].engaged;
          pair_force_[k] = old_force[k_old];
          pair_torque_i_[k] = old_torque_i[k_old];
          pair_torque_j_[k] = old_torque_j[k_old];
        }
      }
    }
  }

  // Reverse CSR, in ascending pair order so that the gather's summation order is fixed.
  reverse_offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Index j : pairs_.partners) ++reverse_offsets_[j + 1];
  for (Index i = 0; i < n; ++i) reverse_offsets_[i + 1] += reverse_offsets_[i];
  reverse_pairs_.resize(pairs_.n_pairs());
  std::vector<std::uint32_t> fill(reverse_offsets_.begin(), reverse_offsets_.end() - 1);
  for (std::uint32_t k = 0; k < pairs_.n_pairs(); ++k) reverse_pairs_[fill[pairs_.partners[k]]++] = k;
}

template <bool kAdhesion, bool kRolling>
void DemSystem::compute_forces(double history_dt, bool count_energy) {
  const Index n = particles_.size();
  const Index n_blocks = n_blocks_for(n);
  const std::size_t n_walls = walls_.size();
  const ContactLaw& law = params_.law;
  const double dt = params_.dt;
  const auto& x = particles_.position;
  const auto& v = particles_.velocity;  // half-step velocities during a step
  const auto& w = particles_.angular_velocity;
  const auto& r = particles_.radius;
  const auto& m = particles_.mass;
  const auto& kinematic = particles_.kinematic;

  // Wall kinematics over this step: position at t, displacement over the step, mean velocity over the step (it
  // matches the particles' half-step velocities).
  std::vector<Vec3> wall_point(n_walls), wall_step(n_walls), wall_velocity(n_walls);
  for (std::size_t k = 0; k < n_walls; ++k) {
    wall_point[k] = walls_[k].point_at(time_);
    const double t0 = history_dt > 0.0 ? time_ - dt : time_;
    wall_step[k] = walls_[k].point_at(t0 + dt) - walls_[k].point_at(t0);
    wall_velocity[k] = wall_step[k] / dt;
  }

#pragma omp parallel num_threads(params_.n_threads)
  {
    // Pass 1: every pair of the half list, rows in fixed blocks.
#pragma omp for schedule(dynamic, 4)
    for (Index b = 0; b < n_blocks; ++b) {
      BlockSums& sums = block_sums_[b];
      sums.reset();
      const Index end = std::min(n, (b + 1) * kBlock);
      for (Index i = b * kBlock; i < end; ++i) {
        const Vec3 xi = x[i];
        const double ri = r[i];
        for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
          const Index j = pairs_.partners[k];
          const Vec3 d = x[j] - xi;
          const double dist2 = norm2(d);
          const double touch = ri + r[j];
          // Apart now and at the last step: history and force buffers already hold zeros.
          if (dist2 > touch * touch && !pair_active_[k]) continue;
          ContactHistory& history = pair_history_[k];
          const Vec3 force_before = pair_force_[k];
          const double dist = std::sqrt(dist2);
          ContactGeometry geo;
          geo.normal = d / dist;
          geo.gap = dist - touch;
          geo.lever_i = ri + 0.5 * geo.gap;
          geo.lever_j = r[j] + 0.5 * geo.gap;
          geo.relative_velocity =
              v[i] - v[j] + cross(w[i], geo.lever_i * geo.normal) + cross(w[j], geo.lever_j * geo.normal);
          geo.relative_spin = w[i] - w[j];
          geo.effective_mass = m[i] * m[j] / (m[i] + m[j]);
          geo.effective_radius = ri * r[j] / touch;
          const ContactHistory before = history;
          const ContactResult result = evaluate_contact<kAdhesion, kRolling>(geo, law, history, history_dt);
          pair_active_[k] = history.touching | history.engaged;
          if (count_energy) {
            const double gap_before = (before.touching | before.engaged) ? before.gap : norm(d - dt * (v[j] - v[i])) - touch;
            const double work = 0.5 * dt *
                                (dot(force_before + result.force_on_i, v[i] - v[j]) +
                                 dot(pair_torque_i_[k] + result.torque_on_i, w[i]) +
                                 dot(pair_torque_j_[k] + result.torque_on_j, w[j]));
            sums.add(contact_dissipation(law, geo.effective_radius, before, gap_before, history, work, result));
            // A driven particle is a boundary: what the contact does on it is supplied by its driver.
            if (kinematic[i] | kinematic[j]) {
              const Vec3 mean_force = 0.5 * (force_before + result.force_on_i);
              if (kinematic[i]) {
                sums.wall_work -= dt * dot(mean_force, v[i]) + 0.5 * dt * dot(pair_torque_i_[k] + result.torque_on_i, w[i]);
              }
              if (kinematic[j]) {
                sums.wall_work += dt * dot(mean_force, v[j]) - 0.5 * dt * dot(pair_torque_j_[k] + result.torque_on_j, w[j]);
              }
            }
          }
          pair_force_[k] = result.force_on_i;
          pair_torque_i_[k] = result.torque_on_i;
          pair_torque_j_[k] = result.torque_on_j;
        }
      }
    }

    // Pass 2: gather pair forces per particle in fixed order, then the plane walls.
#pragma omp for schedule(dynamic, 4)
    for (Index b = 0; b < n_blocks; ++b) {
      BlockSums& sums = block_sums_[b];
      const Index end = std::min(n, (b + 1) * kBlock);
      for (Index i = b * kBlock; i < end; ++i) {
        Vec3 f, t;
        for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
          f += pair_force_[k];
          t += pair_torque_i_[k];
        }
        for (std::uint32_t s = reverse_offsets_[i]; s < reverse_offsets_[i + 1]; ++s) {
          const std::uint32_t k = reverse_pairs_[s];
          f -= pair_force_[k];
          t += pair_torque_j_[k];
        }
        for (std::size_t k = 0; k < n_walls; ++k) {
          const std::size_t slot = i * n_walls + k;
          const Vec3& wall_normal = walls_[k].normal;
          const double gap = dot(x[i] - wall_point[k], wall_normal) - r[i];
          if (gap > 0.0 && !wall_active_[slot]) continue;
          ContactHistory& history = wall_history_[slot];
          const Vec3 force_before = wall_contact_force_[slot];
          ContactGeometry geo;
          geo.normal = -wall_normal;
          geo.gap = gap;
          geo.lever_i = r[i] + 0.5 * gap;
          geo.lever_j = 0.5 * gap;
          geo.relative_velocity = v[i] + cross(w[i], geo.lever_i * geo.normal) - wall_velocity[k];
          geo.relative_spin = w[i];
          geo.effective_mass = m[i];
          geo.effective_radius = r[i];
          const ContactHistory before = history;
          const ContactResult result = evaluate_contact<kAdhesion, kRolling>(geo, wall_laws_[k], history, history_dt);
          wall_active_[slot] = history.touching | history.engaged;
          if (count_energy) {
            const Vec3 mean_force = 0.5 * (force_before + result.force_on_i);
            const double gap_before = gap - dot(dt * v[i] - wall_step[k], wall_normal);
            const double work = dot(mean_force, dt * v[i] - wall_step[k]) +
                                0.5 * dt * dot(wall_contact_torque_[slot] + result.torque_on_i, w[i]);
            sums.add(contact_dissipation(wall_laws_[k], r[i], before, gap_before, history, work, result));
            sums.wall_work += kinematic[i] ? -dot(mean_force, wall_step[k] + dt * v[i]) + dot(mean_force, wall_step[k]) -
                                                 0.5 * dt * dot(wall_contact_torque_[slot] + result.torque_on_i, w[i])
                                           : dot(mean_force, wall_step[k]);
          }
          wall_contact_force_[slot] = result.force_on_i;
          wall_contact_torque_[slot] = result.torque_on_i;
          f += result.force_on_i;
          t += result.torque_on_i;
          sums.wall_force[k] -= result.force_on_i;
        }
        particles_.force[i] = f;
        particles_.torque[i] = t;
      }
    }
  }

  std::fill(wall_force_.begin(), wall_force_.end(), Vec3{});
  for (const BlockSums& sums : block_sums_) {
    for (std::size_t k = 0; k < n_walls; ++k) wall_force_[k] += sums.wall_force[k];
    if (count_energy) {
      accumulated_.dissipated_normal += sums.dissipated_normal;
      accumulated_.dissipated_friction += sums.dissipated_friction;
      accumulated_.dissipated_rolling += sums.dissipated_rolling;
      accumulated_.dissipated_adhesion += sums.dissipated_adhesion;
      accumulated_.wall_work += sums.wall_work;
    }
  }
}

void DemSystem::step() {
  const Index n = particles_.size();
  const double dt = params_.dt;
  const double half = 0.5 * dt;
  const Vec3 g = params_.gravity;
  auto& p = particles_;
#pragma omp parallel for schedule(static) num_threads(params_.n_threads)
  for (Index i = 0; i < n; ++i) {
    if (!p.kinematic[i]) {
      p.velocity[i] += half * (g + p.inverse_mass[i] * p.force[i]);
      p.angular_velocity[i] += (half * p.inverse_inertia[i]) * p.torque[i];
    }
    p.position[i] += dt * p.velocity[i];
  }
  time_ += dt;
  ++step_count_;
  if (list_is_stale()) rebuild_neighbour_list();
  (this->*compute_)(dt, true);
#pragma omp parallel for schedule(static) num_threads(params_.n_threads)
  for (Index i = 0; i < n; ++i) {
    if (p.kinematic[i]) continue;
    p.velocity[i] += half * (g + p.inverse_mass[i] * p.force[i]);
    p.angular_velocity[i] += (half * p.inverse_inertia[i]) * p.torque[i];
  }
}

EnergyLedger DemSystem::energy() const {
  EnergyLedger ledger = accumulated_;
  const auto& p = particles_;
  const Index n = p.size();
  for (Index i = 0; i < n; ++i) {
    if (p.kinematic[i]) continue;  // driven particles are boundaries, like walls
    ledger.kinetic_translational += 0.5 * p.mass[i] * norm2(p.velocity[i]);
    ledger.kinetic_rotational += 0.5 * 0.4 * p.mass[i] * p.radius[i] * p.radius[i] * norm2(p.angular_velocity[i]);
    ledger.gravitational -= p.mass[i] * dot(params_.gravity, p.position[i]);
  }
  auto add = [&ledger](const ContactEnergy& e) {
    ledger.normal_spring += e.normal_spring;
    ledger.tangential_spring += e.tangential_spring;
    ledger.rolling_spring += e.rolling_spring;
    ledger.adhesion += e.adhesion;
  };
  for (Index i = 0; i < n; ++i) {
    for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
      const Index j = pairs_.partners[k];
      const double touch = p.radius[i] + p.radius[j];
      const double gap = norm(p.position[j] - p.position[i]) - touch;
      add(contact_energy(gap, p.radius[i] * p.radius[j] / touch, params_.law, pair_history_[k]));
    }
    for (std::size_t k = 0; k < walls_.size(); ++k) {
      const double gap = dot(p.position[i] - walls_[k].point_at(time_), walls_[k].normal) - p.radius[i];
      add(contact_energy(gap, p.radius[i], wall_laws_[k], wall_history_[i * walls_.size() + k]));
    }
  }
  return ledger;
}

std::vector<int> DemSystem::contact_counts() const {
  const auto& p = particles_;
  const Index n = p.size();
  std::vector<int> counts(n, 0);
  for (Index i = 0; i < n; ++i) {
    for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
      const Index j = pairs_.partners[k];
      if (norm(p.position[j] - p.position[i]) <= p.radius[i] + p.radius[j]) {
        ++counts[i];
        ++counts[j];
      }
    }
    for (const PlaneWall& wall : walls_) {
      if (dot(p.position[i] - wall.point_at(time_), wall.normal) <= p.radius[i]) ++counts[i];
    }
  }
  return counts;
}

std::size_t DemSystem::n_touching_contacts() const {
  const auto& p = particles_;
  std::size_t total = 0;
  for (Index i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
      const Index j = pairs_.partners[k];
      if (norm(p.position[j] - p.position[i]) <= p.radius[i] + p.radius[j]) ++total;
    }
    for (const PlaneWall& wall : walls_) {
      if (dot(p.position[i] - wall.point_at(time_), wall.normal) <= p.radius[i]) ++total;
    }
  }
  return total;
}

double DemSystem::max_overlap() const {
  const auto& p = particles_;
  double overlap = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
      const Index j = pairs_.partners[k];
      overlap = std::max(overlap, p.radius[i] + p.radius[j] - norm(p.position[j] - p.position[i]));
    }
    for (const PlaneWall& wall : walls_) {
      overlap = std::max(overlap, p.radius[i] - dot(p.position[i] - wall.point_at(time_), wall.normal));
    }
  }
  return overlap;
}

}  // namespace pdamp::dem
