#pragma once
// The powder: particles, their contacts with each other and with plane walls, integrated by velocity Verlet
// (MODEL.md section 2).
//
// Parallel work is split into fixed blocks of particles, and every sum runs over block partials in block order,
// so results are bit-identical for any number of threads (docs/dem.md). Pair forces are written to a per-pair
// buffer and gathered per particle, which avoids both races and thread-dependent summation order.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "dem/contact_law.hpp"
#include "dem/energy_ledger.hpp"
#include "dem/neighbour_search.hpp"
#include "dem/particles.hpp"
#include "dem/plane_wall.hpp"

namespace pdamp::dem {

struct DemParams {
  ContactLaw law;
  double density = 0.0;  ///< particle material density [kg/m^3]
  Vec3 gravity;          ///< [m/s^2]
  double dt = 0.0;       ///< time step [s]
  double skin = 0.0;     ///< Verlet skin [m]; the list is rebuilt when a particle has moved skin/2
  int n_threads = 1;
};

class DemSystem {
 public:
  DemSystem(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls);

  /// One velocity-Verlet step: half kick, drift, forces at x_{n+1} with half-step velocities, half kick.
  void step();

  double time() const { return time_; }
  std::int64_t step_count() const { return step_count_; }
  const DemParams& params() const { return params_; }
  const ParticleStore& particles() const { return particles_; }
  const std::vector<PlaneWall>& walls() const { return walls_; }
  void set_n_threads(int n) { params_.n_threads = n; }

  /// Force the particles exert on wall w at the current step [N].
  Vec3 wall_force(std::size_t w) const { return wall_force_[w]; }
  /// The energy ledger at the current step (state terms are computed here).
  EnergyLedger energy() const;
  /// Number of touching contacts (g_N <= 0) of each particle, walls included.
  std::vector<int> contact_counts() const;
  std::size_t n_touching_contacts() const;
  std::size_t n_neighbour_pairs() const { return pairs_.n_pairs(); }
  std::int64_t n_list_builds() const { return n_list_builds_; }
  /// Largest overlap -g_N over all contacts, walls included [m].
  double max_overlap() const;

  /// The half neighbour list, for tests.
  const PairList& pair_list() const { return pairs_; }

 private:
  /// Partial sums of one work block; reduced in block order.
  struct BlockSums {
    double dissipated_normal = 0.0;
    double dissipated_friction = 0.0;
    double dissipated_rolling = 0.0;
    double dissipated_adhesion = 0.0;
    double wall_work = 0.0;
    std::vector<Vec3> wall_force;

    void reset() {
      dissipated_normal = dissipated_friction = dissipated_rolling = dissipated_adhesion = wall_work = 0.0;
      std::fill(wall_force.begin(), wall_force.end(), Vec3{});
    }
    void add(const ContactDissipation& d) {
      dissipated_normal += d.normal;
      dissipated_friction += d.friction;
      dissipated_rolling += d.rolling;
      dissipated_adhesion += d.adhesion;
    }
  };
  template <bool kAdhesion, bool kRolling>
  void compute_forces(double history_dt, bool count_energy);
  void rebuild_neighbour_list();
  bool list_is_stale() const;

  DemParams params_;
  ParticleStore particles_;
  std::vector<PlaneWall> walls_;
  std::vector<ContactLaw> wall_laws_;
  void (DemSystem::*compute_)(double, bool) = nullptr;

  double time_ = 0.0;
  std::int64_t step_count_ = 0;

  // Neighbour list and the per-pair history and force buffers parallel to it.
  PairList pairs_;
  std::vector<Vec3> position_at_build_;
  std::int64_t n_list_builds_ = 0;
  std::vector<ContactHistory> pair_history_;
  std::vector<std::uint8_t> pair_active_;  ///< touching or engaged at the last step: a compact copy for the fast path
  std::vector<Vec3> pair_force_;     ///< force on the list's row particle i
  std::vector<Vec3> pair_torque_i_;  ///< torque on i
  std::vector<Vec3> pair_torque_j_;  ///< torque on the partner j
  std::vector<std::uint32_t> reverse_offsets_;  ///< CSR: the pairs in which a particle is the partner
  std::vector<std::uint32_t> reverse_pairs_;

  std::vector<ContactHistory> wall_history_;  ///< [i * n_walls + w]
  std::vector<std::uint8_t> wall_active_;     ///< [i * n_walls + w]
  std::vector<Vec3> wall_contact_force_;      ///< force of wall w on particle i at the last step, [i * n_walls + w]
  std::vector<Vec3> wall_contact_torque_;
  std::vector<Vec3> wall_force_;
  std::vector<BlockSums> block_sums_;
  EnergyLedger accumulated_;  ///< only the accumulated terms are kept up to date
};

}  // namespace pdamp::dem
