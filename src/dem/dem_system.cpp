#include "dem/dem_system.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "core/error.hpp"
#include "dem/contact_batch.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdamp::dem {
namespace {

/// The history of pair (a, b) seen from b: vectors defined on v_a - v_b change sign.
ContactHistory mirrored(ContactHistory h) {
  h.tangential = -h.tangential;
  h.tangential_force = -h.tangential_force;
  return h;
}
RollingHistory mirrored(RollingHistory h) {
  return {-h.angle, -h.torque};
}

int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

}  // namespace

DemSystem::DemSystem(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls)
    : DemSystem(params, std::move(particles), std::move(walls), {}) {}

DemSystem::DemSystem(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls,
                     std::vector<std::uint8_t> ghost)
    : params_(params), particles_(std::move(particles)), walls_(std::move(walls)), ghost_(std::move(ghost)) {
  PDAMP_REQUIRE(ghost_.empty() || ghost_.size() == particles_.size(), "{} ghost flags for {} particles",
                ghost_.size(), particles_.size());
  PDAMP_REQUIRE(params_.dt > 0.0, "time step {} must be > 0", params_.dt);
  PDAMP_REQUIRE(params_.skin > 0.0, "neighbour skin {} must be > 0", params_.skin);
  PDAMP_REQUIRE(params_.n_threads >= 1, "thread count {} must be >= 1", params_.n_threads);
  // The SIMD kernel gathers with 32-bit offsets 3 i.
  PDAMP_REQUIRE(particles_.size() < (1u << 31) / 3, "{} particles: one engine holds fewer than {}",
                particles_.size(), (1u << 31) / 3);
  set_up_arrays();
  rebuild_neighbour_list();
  // The initial accelerations: forces at x_0 with v_0, histories not advanced, nothing booked.
  std::fill(particles_.force.begin(), particles_.force.end(), Vec3{});
  std::fill(particles_.torque.begin(), particles_.torque.end(), Vec3{});
  (this->*compute_initial_)(0.0);
  accumulated_ = EnergyLedger{};
  accumulated_.initial_total = energy().current_total();
}

void DemSystem::set_up_arrays() {
  choose_laws();
  has_kinematic_ = std::any_of(particles_.kinematic.begin(), particles_.kinematic.end(),
                               [](std::uint8_t k) { return k != 0; });
  const std::size_t n_wall_slots = walls_.size() * particles_.size();
  wall_history_.assign(n_wall_slots, ContactHistory{});
  wall_active_.assign(n_wall_slots, 0);
  if (params_.law.has_rolling())
    wall_rolling_.assign(n_wall_slots, RollingHistory{});
  else
    wall_rolling_.clear();
  wall_force_.assign(walls_.size(), Vec3{});
  wall_point_.resize(walls_.size());
  wall_normal_.resize(walls_.size());
  wall_step_.resize(walls_.size());
  wall_velocity_.resize(walls_.size());
  wall_moves_.resize(walls_.size());
}

void DemSystem::choose_laws() {
  wall_laws_.clear();
  for (const PlaneWall& wall : walls_) {
    ContactLaw law = params_.law;
    if (wall.friction >= 0.0) law.friction = wall.friction;
    wall_laws_.push_back(law);
  }
  const bool adhesion = params_.law.has_adhesion();
  const bool rolling = params_.law.has_rolling();
  // The combination of laws is chosen once, here, not inside the pair loop.
  if (adhesion && rolling) {
    compute_ = &DemSystem::compute_forces<true, true, true>;
    compute_initial_ = &DemSystem::compute_forces<true, true, false>;
  } else if (adhesion) {
    compute_ = &DemSystem::compute_forces<true, false, true>;
    compute_initial_ = &DemSystem::compute_forces<true, false, false>;
  } else if (rolling) {
    compute_ = &DemSystem::compute_forces<false, true, true>;
    compute_initial_ = &DemSystem::compute_forces<false, true, false>;
  } else {
    compute_ = &DemSystem::compute_forces<false, false, true>;
    compute_initial_ = &DemSystem::compute_forces<false, false, false>;
  }
}

void DemSystem::set_contact_law(const ContactLaw& law) {
  const ContactLaw& old = params_.law;
  PDAMP_REQUIRE(law.normal_stiffness == old.normal_stiffness &&
                    law.tangential_stiffness == old.tangential_stiffness &&
                    law.damping_factor == old.damping_factor,
                "set_contact_law: the stiffnesses and the damping factor must stay");
  const double range_before = old.has_adhesion() ? old.adhesion_distance : 0.0;
  const double range_after = law.has_adhesion() ? law.adhesion_distance : 0.0;
  const bool rolling_before = old.has_rolling();
  // The ledger's state terms change with the law (the adhesion potential, the rolling springs): the
  // initial total takes the jump, so that the closure goes on measuring the integration error.
  const double energy_before = energy().current_total();
  params_.law = law;
  choose_laws();
  if (law.has_rolling() && !rolling_before) {
    for (auto* c : pair_history_.rolling_doubles()) c->assign(pair_history_.size(), 0.0);
    wall_rolling_.assign(walls_.size() * particles_.size(), RollingHistory{});
  } else if (!law.has_rolling()) {
    for (auto* c : pair_history_.rolling_doubles()) c->clear();
    wall_rolling_.clear();
  }
  pair_history_.set_rolling_flag(law.has_rolling());
  // A longer adhesion range needs a list built with it.
  if (range_after > range_before) rebuild_neighbour_list();
  accumulated_.initial_total += energy().current_total() - energy_before;
}

bool stiffness_changes(const DemParams& params, double normal_stiffness, double tangential_stiffness,
                       double dt) {
  PDAMP_REQUIRE(normal_stiffness > 0.0 && tangential_stiffness > 0.0 && dt > 0.0,
                "set_stiffness: k_N {}, k_T {} and dt {} must be > 0", normal_stiffness, tangential_stiffness,
                dt);
  return normal_stiffness != params.law.normal_stiffness ||
         tangential_stiffness != params.law.tangential_stiffness || dt != params.dt;
}

void DemSystem::set_stiffness(double normal_stiffness, double tangential_stiffness, double dt) {
  if (!stiffness_changes(params_, normal_stiffness, tangential_stiffness, dt)) return;
  ContactLaw& law = params_.law;
  const double energy_before = energy().current_total();
  const double scale = law.tangential_stiffness / tangential_stiffness;
  for (auto* column : {&pair_history_.gtx, &pair_history_.gty, &pair_history_.gtz})
    for (double& g : *column) g *= scale;
  if (pair_history_.has_rolling())
    for (auto* column : {&pair_history_.rax, &pair_history_.ray, &pair_history_.raz})
      for (double& a : *column) a *= scale;
  for (ContactHistory& h : wall_history_) h.tangential = scale * h.tangential;
  for (RollingHistory& h : wall_rolling_) h.angle = scale * h.angle;
  law.normal_stiffness = normal_stiffness;
  law.tangential_stiffness = tangential_stiffness;
  params_.dt = dt;
  choose_laws();
  rebuild_neighbour_list();  // the pair and wall dashpots follow k_N
  std::fill(particles_.force.begin(), particles_.force.end(), Vec3{});
  std::fill(particles_.torque.begin(), particles_.torque.end(), Vec3{});
  (this->*compute_initial_)(0.0);
  accumulated_.initial_total += energy().current_total() - energy_before;
}

void DemSystem::recompute_forces() {
  std::fill(particles_.force.begin(), particles_.force.end(), Vec3{});
  std::fill(particles_.torque.begin(), particles_.torque.end(), Vec3{});
  (this->*compute_initial_)(0.0);
}

void DemSystem::restore_ghost_flags(std::vector<std::uint8_t> ghost) {
  PDAMP_REQUIRE(ghost.empty() || ghost.size() == particles_.size(), "{} ghost flags for {} particles",
                ghost.size(), particles_.size());
  ghost_ = std::move(ghost);
}

ContactState DemSystem::contact_state() const {
  ContactState state;
  state.time = time_;
  state.step_count = step_count_;
  const auto& id = particles_.id;
  const Index n = particles_.size();
  const bool rolling = pair_history_.has_rolling();
  for (Index a = 0; a < n; ++a) {
    for (std::uint32_t k = pairs_.offsets[a]; k < pairs_.offsets[a + 1]; ++k) {
      const std::uint32_t e = pair_eval_[k];
      if (!pair_history_.active(e)) continue;
      const Index b = pairs_.partners[k];
      const bool a_lower = id[a] < id[b];
      const ContactHistory h = pair_history_.get(e);
      const RollingHistory roll = rolling ? pair_history_.get_rolling(e) : RollingHistory{};
      state.pairs.push_back({a_lower ? id[a] : id[b], a_lower ? id[b] : id[a], a_lower ? h : mirrored(h),
                             a_lower ? roll : mirrored(roll)});
    }
  }
  for (Index i = 0; i < n; ++i) state.bodies.push_back({id[i], particles_.force[i], particles_.torque[i]});
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    for (Index i = 0; i < n; ++i) {
      const std::size_t slot = w * n + i;
      if (!wall_active_[slot]) continue;
      state.walls.push_back({static_cast<std::uint32_t>(w), id[i], wall_history_[slot],
                             wall_rolling_.empty() ? RollingHistory{} : wall_rolling_[slot]});
    }
  }
  return state;
}

void DemSystem::rebuild_on(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls,
                           std::vector<std::uint8_t> ghost, const ContactState& state) {
  PDAMP_REQUIRE(ghost.empty() || ghost.size() == particles.size(), "{} ghost flags for {} particles",
                ghost.size(), particles.size());
  params_ = params;
  particles_ = std::move(particles);
  walls_ = std::move(walls);
  ghost_ = std::move(ghost);
  // The walls' forces of the last evaluation stay (summed over the ranks they are the powder's still), until
  // the next evaluation: no evaluation here.
  std::vector<Vec3> last_wall_force = std::move(wall_force_);
  set_up_arrays();
  if (last_wall_force.size() == walls_.size()) wall_force_ = std::move(last_wall_force);
  index_at_build_.clear();
  stale_ = false;
  // The old list indexes the old particles: emptied (its storage kept), so that the build carries nothing
  // over.
  pairs_.offsets.clear();
  pairs_.partners.clear();
  rebuild_neighbour_list();
  restore_histories(state);
  accumulated_ = EnergyLedger{};
}

void DemSystem::restore_contact_state(const ContactState& state) {
  restore_histories(state);
  accumulated_ = EnergyLedger{};
  accumulated_.initial_total = energy().current_total();
}

void DemSystem::restore_histories(const ContactState& state) {
  const Index n = particles_.size();
  std::unordered_map<std::uint64_t, Index> index;
  index.reserve(n);
  for (Index i = 0; i < n; ++i) index.emplace(particles_.id[i], i);
  auto find = [&](std::uint64_t id) {
    const auto it = index.find(id);
    PDAMP_REQUIRE(it != index.end(), "restore_contact_state: particle {} is not in the engine", id);
    return it->second;
  };
  const bool rolling = pair_history_.has_rolling();
  // The constructor's evaluation of the initial forces left its own values in the histories of the contacts
  // touching now. A contact the state does not hold starts as after a list build: no history, no wall
  // contact, and a pair's stored gap one step back (the batch kernel's ledger reads it).
  pair_history_.assign(pairs_.n_pairs(), rolling);
  for (Index a = 0; a < n; ++a) {
    for (std::uint32_t k = pairs_.offsets[a]; k < pairs_.offsets[a + 1]; ++k) {
      pair_history_.gap[pair_eval_[k]] = gap_one_step_back(a, pairs_.partners[k]);
    }
  }
  std::fill(wall_history_.begin(), wall_history_.end(), ContactHistory{});
  std::fill(wall_active_.begin(), wall_active_.end(), 0);
  std::fill(wall_rolling_.begin(), wall_rolling_.end(), RollingHistory{});
  for (const ContactState::Pair& saved : state.pairs) {
    Index a = find(saved.id_lower), b = find(saved.id_upper);
    const bool swapped = a > b;
    if (swapped) std::swap(a, b);
    const auto begin = pairs_.partners.begin() + pairs_.offsets[a];
    const auto end = pairs_.partners.begin() + pairs_.offsets[a + 1];
    const auto found = std::lower_bound(begin, end, b);
    PDAMP_REQUIRE(found != end && *found == b,
                  "restore_contact_state: the active pair {} - {} is not in the neighbour list",
                  saved.id_lower, saved.id_upper);
    const std::uint32_t e = pair_eval_[static_cast<std::size_t>(found - pairs_.partners.begin())];
    pair_history_.set(e, swapped ? mirrored(saved.history) : saved.history);
    if (rolling) pair_history_.set_rolling(e, swapped ? mirrored(saved.rolling) : saved.rolling);
  }
  for (const ContactState::Wall& saved : state.walls) {
    PDAMP_REQUIRE(saved.wall < walls_.size(), "restore_contact_state: wall {} of {}", saved.wall,
                  walls_.size());
    const std::size_t slot = saved.wall * n + find(saved.id);
    wall_history_[slot] = saved.history;
    wall_active_[slot] = 1;
    if (!wall_rolling_.empty()) wall_rolling_[slot] = saved.rolling;
  }
  PDAMP_REQUIRE(state.bodies.size() == static_cast<std::size_t>(n),
                "restore_contact_state: {} saved forces for {} particles", state.bodies.size(), n);
  for (const ContactState::Body& body : state.bodies) {
    const Index i = find(body.id);
    particles_.force[i] = body.force;
    particles_.torque[i] = body.torque;
  }
  time_ = state.time;
  step_count_ = state.step_count;
  // The constructor built the wall lists with the walls at t = 0; a moving wall is elsewhere now.
  if (std::any_of(walls_.begin(), walls_.end(),
                  [](const PlaneWall& w) { return w.motion.kind != WallMotion::Kind::fixed; }))
    build_wall_lists();
}

void DemSystem::set_gravity(const Vec3& gravity) {
  const double energy_before = energy().current_total();
  params_.gravity = gravity;
  accumulated_.initial_total += energy().current_total() - energy_before;
}

void DemSystem::scale_rotational_inertia(double factor) {
  PDAMP_REQUIRE(factor > 0.0, "scale_rotational_inertia: factor {} must be > 0", factor);
  const double energy_before = energy().current_total();
  for (double& w : particles_.inverse_inertia) w /= factor;  // kinematic particles keep their 0
  accumulated_.initial_total += energy().current_total() - energy_before;
}

bool DemSystem::walls_moved_half_skin() const {
  const double limit2 = 0.25 * params_.skin * params_.skin;
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    const double shift = dot(walls_[k].point_at(time_) - wall_point_at_build_[k], walls_[k].normal);
    if (shift * shift > limit2) return true;
  }
  return false;
}

void DemSystem::set_wall_motion(std::size_t w, WallMotion motion) {
  PDAMP_REQUIRE(w < walls_.size(), "set_wall_motion: wall {} of {}", w, walls_.size());
  const Vec3 jump = motion.displacement(time_) - walls_[w].motion.displacement(time_);
  PDAMP_REQUIRE(norm(jump) <= 1e-12, "set_wall_motion: wall '{}' would jump by {:.3g} m at t = {} s",
                walls_[w].name, norm(jump), time_);
  walls_[w].motion = std::move(motion);
}

void DemSystem::add_particles(const std::vector<ParticleInit>& particles) {
  PDAMP_REQUIRE(ghost_.empty(), "add_particles: not on an engine with ghosts");
  const double energy_before = energy().current_total();
  const std::size_t n_before = particles_.size();
  PDAMP_REQUIRE(n_before + particles.size() < (1u << 31) / 3, "{} particles: one engine holds fewer than {}",
                n_before + particles.size(), (1u << 31) / 3);
  std::vector<Index> previous(n_before + particles.size(), kNoIndex);
  for (Index i = 0; i < n_before; ++i) previous[i] = i;
  for (const ParticleInit& q : particles) {
    particles_.add(q, params_.density);
    has_kinematic_ = has_kinematic_ || q.kinematic;
  }
  reindex(previous, n_before, energy_before);
}

void DemSystem::remove_particles(const std::vector<std::uint64_t>& ids) {
  PDAMP_REQUIRE(ghost_.empty(), "remove_particles: not on an engine with ghosts");
  const double energy_before = energy().current_total();
  const Index n_before = particles_.size();
  std::vector<std::uint8_t> gone(n_before, 0);
  {
    std::vector<std::uint64_t> sorted_ids = ids;
    std::sort(sorted_ids.begin(), sorted_ids.end());
    std::size_t found = 0;
    for (Index i = 0; i < n_before; ++i) {
      if (std::binary_search(sorted_ids.begin(), sorted_ids.end(), particles_.id[i])) gone[i] = 1, ++found;
    }
    PDAMP_REQUIRE(found == sorted_ids.size() &&
                      std::adjacent_find(sorted_ids.begin(), sorted_ids.end()) == sorted_ids.end(),
                  "remove_particles: {} ids given, {} distinct particles found", ids.size(), found);
  }
  std::vector<Index> keep;
  for (Index i = 0; i < n_before; ++i)
    if (!gone[i]) keep.push_back(i);
  particles_.permute(keep);  // keeps the first keep.size() entries of every array
  for (auto* v : {&particles_.position, &particles_.velocity, &particles_.angular_velocity, &particles_.force,
                  &particles_.torque})
    v->resize(keep.size());
  for (auto* v :
       {&particles_.radius, &particles_.mass, &particles_.inverse_mass, &particles_.inverse_inertia})
    v->resize(keep.size());
  particles_.id.resize(keep.size());
  particles_.kinematic.resize(keep.size());
  has_kinematic_ = std::any_of(particles_.kinematic.begin(), particles_.kinematic.end(),
                               [](std::uint8_t k) { return k != 0; });
  reindex(keep, n_before, energy_before);
}

void DemSystem::reindex(const std::vector<Index>& previous_index, std::size_t n_before,
                        double energy_before) {
  const std::size_t n = particles_.size();
  const std::size_t n_walls = walls_.size();
  // Wall histories, [w * n + i], re-laid out for the new count.
  std::vector<ContactHistory> history(n_walls * n);
  std::vector<std::uint8_t> active(n_walls * n, 0);
  std::vector<RollingHistory> roll(wall_rolling_.empty() ? 0 : n_walls * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Index from = previous_index[i];
    if (from == kNoIndex) continue;
    for (std::size_t w = 0; w < n_walls; ++w) {
      history[w * n + i] = wall_history_[w * n_before + from];
      active[w * n + i] = wall_active_[w * n_before + from];
      if (!roll.empty()) roll[w * n + i] = wall_rolling_[w * n_before + from];
    }
  }
  wall_history_.swap(history);
  wall_active_.swap(active);
  wall_rolling_.swap(roll);
  // The list's pair indices are those of the previous set: map through previous_index at the rebuild.
  index_at_build_ = previous_index;
  rebuild_neighbour_list();
  std::fill(particles_.force.begin(), particles_.force.end(), Vec3{});
  std::fill(particles_.torque.begin(), particles_.torque.end(), Vec3{});
  (this->*compute_initial_)(0.0);
  accumulated_.initial_total += energy().current_total() - energy_before;
}

Index DemSystem::index_of(std::uint64_t id) const {
  const auto& ids = particles_.id;
  return static_cast<Index>(std::find(ids.begin(), ids.end(), id) - ids.begin());
}

void DemSystem::rebuild_neighbour_list() {
  const Index n = particles_.size();
  const bool rolling = params_.law.has_rolling();
  const double margin = params_.skin + (params_.law.has_adhesion() ? params_.law.adhesion_distance : 0.0);

  // Reorder the particles (and their wall contacts) into slabs.
  const SpatialOrder sorted = spatial_order(particles_.position, particles_.radius, margin);
  particles_.permute(sorted.order);
  if (!ghost_.empty()) {
    std::vector<std::uint8_t> flags(n);
    for (Index k = 0; k < n; ++k) flags[k] = ghost_[sorted.order[k]];
    ghost_.swap(flags);
  }
  slab_offsets_ = sorted.slab_offsets;
  const std::size_t n_walls = walls_.size();
  if (n_walls > 0) {
    // Into the spare buffers (every slot is written), which then swap with the current ones.
    std::vector<ContactHistory>& history = spare_wall_history_;
    std::vector<std::uint8_t>& active = spare_wall_active_;
    std::vector<RollingHistory>& roll = spare_wall_rolling_;
    history.resize(wall_history_.size());
    active.resize(wall_active_.size());
    roll.resize(wall_rolling_.size());
    for (Index k = 0; k < n; ++k) {
      for (std::size_t w = 0; w < n_walls; ++w) {
        const std::size_t from = w * n + sorted.order[k], to = w * n + k;
        history[to] = wall_history_[from];
        active[to] = wall_active_[from];
        if (rolling) roll[to] = wall_rolling_[from];
      }
    }
    wall_history_.swap(history);
    wall_active_.swap(active);
    wall_rolling_.swap(roll);
  }

  // The old list and histories move to the spare buffers, whose storage the new ones reuse (no fresh pages
  // to fault in at every build).
  std::swap(pairs_, spare_pairs_);
  std::swap(pair_history_, spare_history_);
  std::swap(pair_eval_, spare_eval_);
  const PairList& old_pairs = spare_pairs_;
  const PairHistoryColumns& old_history = spare_history_;
  build_pair_list(particles_.position, particles_.radius, margin, params_.n_threads, pairs_);
  if (!ghost_.empty()) drop_pairs_evaluated_elsewhere();
  position_at_build_ = particles_.position;
  ++n_list_builds_;

  // Evaluation order: inside each slab the pairs touching now come first and the others after, each group in
  // list order, so that the SIMD kernel meets chunks of eight pairs that are all apart (and skips them)
  // rather than a few apart pairs in every chunk. The per-pair arrays are stored in this order.
  const std::size_t n_pairs = pairs_.n_pairs();
  const std::size_t slabs = n_slabs();
  const auto& x = particles_.position;
  const auto& r = particles_.radius;
  pair_history_.assign(n_pairs, rolling);
  pair_owner_.resize(n_pairs);
  pair_partner_.resize(n_pairs);
  pair_damping_.resize(n_pairs);
  pair_eval_.resize(n_pairs);
  slab_live_end_.resize(slabs);
  wall_damping_.resize(n);
  const auto& m = particles_.mass;
#pragma omp parallel for schedule(static) num_threads(params_.n_threads)
  for (std::size_t s = 0; s < slabs; ++s) {
    const std::uint32_t first = pairs_.offsets[slab_offsets_[s]];
    // First pass: which pairs touch (kept in pair_eval_ until the second pass replaces it by the order).
    std::uint32_t live = 0;
    for (Index a = slab_offsets_[s]; a < slab_offsets_[s + 1]; ++a) {
      for (std::uint32_t k = pairs_.offsets[a]; k < pairs_.offsets[a + 1]; ++k) {
        const Index b = pairs_.partners[k];
        pair_eval_[k] = norm(x[b] - x[a]) - (r[a] + r[b]) <= 0.0 ? 1 : 0;
        live += pair_eval_[k];
      }
    }
    std::uint32_t next_live = first, next_apart = first + live;
    slab_live_end_[s] = next_apart;
    for (Index a = slab_offsets_[s]; a < slab_offsets_[s + 1]; ++a) {
      wall_damping_[a] = normal_damping(params_.law, m[a]);
      for (std::uint32_t k = pairs_.offsets[a]; k < pairs_.offsets[a + 1]; ++k) {
        const Index b = pairs_.partners[k];
        const std::uint32_t e = pair_eval_[k] != 0 ? next_live++ : next_apart++;
        pair_eval_[k] = e;
        pair_owner_[e] = a;
        pair_partner_[e] = b;
        pair_damping_[e] = normal_damping(params_.law, m[a] * m[b] / (m[a] + m[b]));
        pair_history_.gap[e] = gap_one_step_back(a, b);
      }
    }
  }
  // Carry each surviving pair's history over. Old rows are sorted by partner, so a binary search finds the
  // pair; when the reordering swapped the pair's roles, the history is mirrored.
  if (!old_pairs.partners.empty()) {
#pragma omp parallel for schedule(static) num_threads(params_.n_threads)
    for (Index a = 0; a < n; ++a) {
      for (std::uint32_t k = pairs_.offsets[a]; k < pairs_.offsets[a + 1]; ++k) {
        Index old_a = sorted.order[a], old_b = sorted.order[pairs_.partners[k]];
        if (!index_at_build_.empty()) {
          old_a = index_at_build_[old_a], old_b = index_at_build_[old_b];
          if (old_a == kNoIndex || old_b == kNoIndex) continue;  // a new particle: no history yet
        }
        const Index row = std::min(old_a, old_b), partner = std::max(old_a, old_b);
        const auto begin = old_pairs.partners.begin() + old_pairs.offsets[row];
        const auto end = old_pairs.partners.begin() + old_pairs.offsets[row + 1];
        const auto found = std::lower_bound(begin, end, partner);
        if (found == end || *found != partner) continue;
        const std::size_t k_old = static_cast<std::size_t>(found - old_pairs.partners.begin());
        const std::uint32_t e_old = spare_eval_[k_old];
        if (!old_history.active(e_old)) continue;  // nothing to carry: the new history is already clear
        const bool same_roles = old_a < old_b;
        const ContactHistory h = old_history.get(e_old);
        pair_history_.set(pair_eval_[k], same_roles ? h : mirrored(h));
        if (rolling && old_history.has_rolling()) {
          const RollingHistory roll = old_history.get_rolling(e_old);
          pair_history_.set_rolling(pair_eval_[k], same_roles ? roll : mirrored(roll));
        }
      }
    }
  }
  index_at_build_.clear();
  slab_sums_.resize(n_slabs());
  for (SlabSums& sums : slab_sums_) sums.wall_force.assign(n_walls, Vec3{});

  build_wall_lists();
}

void DemSystem::build_wall_lists() {
  // Wall neighbour lists, slab by slab in particle order, with the walls where they are now.
  const std::size_t n_walls = walls_.size(), slabs = n_slabs();
  const double margin = params_.skin + (params_.law.has_adhesion() ? params_.law.adhesion_distance : 0.0);
  wall_point_at_build_.resize(n_walls);
  wall_list_offsets_.assign(n_walls * slabs + 1, 0);
  wall_list_.clear();
  for (std::size_t k = 0; k < n_walls; ++k) {
    const Vec3 point = walls_[k].point_at(time_), normal = walls_[k].normal;
    wall_point_at_build_[k] = point;
    for (std::size_t s = 0; s < slabs; ++s) {
      for (Index i = slab_offsets_[s]; i < slab_offsets_[s + 1]; ++i) {
        if (!ghost_.empty() && ghost_[i]) continue;  // its owner evaluates its wall contacts
        if (dot(particles_.position[i] - point, normal) - particles_.radius[i] <= margin)
          wall_list_.push_back(i);
      }
      wall_list_offsets_[k * slabs + s + 1] = static_cast<std::uint32_t>(wall_list_.size());
    }
  }
  estimate_slab_work();
}

void DemSystem::drop_pairs_evaluated_elsewhere() {
  const auto& id = particles_.id;
  std::uint32_t kept = 0;
  for (Index a = 0; a < pairs_.n_rows(); ++a) {
    const std::uint32_t begin = pairs_.offsets[a], end = pairs_.offsets[a + 1];
    pairs_.offsets[a] = kept;
    for (std::uint32_t k = begin; k < end; ++k) {
      const Index b = pairs_.partners[k];
      const bool keep =
          ghost_[a] == 0 && ghost_[b] == 0
              ? true
              : (ghost_[a] != 0 && ghost_[b] != 0 ? false : id[ghost_[a] ? b : a] < id[ghost_[a] ? a : b]);
      if (keep) pairs_.partners[kept++] = b;
    }
  }
  pairs_.offsets[pairs_.n_rows()] = kept;
  pairs_.partners.resize(kept);
}

template <bool kAdhesion, bool kRolling, bool kLedger>
void DemSystem::compute_slab_pairs_batched(std::size_t slab, double history_dt) {
  auto& p = particles_;
  SlabSums& sums = slab_sums_[slab];
  // The coordinates as flat doubles; an empty store (an engine built before its state is read) has none.
  auto flat = [](const std::vector<Vec3>& v) { return v.empty() ? nullptr : &v.front().x; };
  const ParticleArrays arrays{flat(p.position), flat(p.velocity), flat(p.angular_velocity), p.radius.data()};
  PairHistoryColumns& h = pair_history_;
  const auto columns = h.doubles();  // in PairChunk's order: g_T, f_CT, P, gap
  const auto rolling_columns = h.rolling_doubles();
  constexpr bool kDefault = !kAdhesion && !kRolling;
  ChunkResult out;
  // Adds the first n lanes of a chunk starting at pair k0 to the particles, in pair order: the dissipation of
  // every lane (a pair that separated during the step dissipates too), the forces of the acting lanes.
  auto scatter = [&](std::uint32_t k0, int n, unsigned acting) {
    if constexpr (kLedger) {
      for (int l = 0; l < n; ++l) {
        sums.dissipated.normal += out.dissipated_normal[l];
        sums.dissipated.friction += out.dissipated_friction[l];
        if constexpr (kRolling) sums.dissipated.rolling += out.dissipated_rolling[l];
        if constexpr (kAdhesion) sums.dissipated.adhesion += out.dissipated_adhesion[l];
      }
    }
    acting &= (1u << n) - 1u;
    while (acting != 0) {
      const int l = std::countr_zero(acting);
      acting &= acting - 1u;
      const Index a = pair_owner_[k0 + l], b = pair_partner_[k0 + l];
      const Vec3 f{out.fx[l], out.fy[l], out.fz[l]};
      p.force[a] += f;
      p.force[b] -= f;
      p.torque[a] += Vec3{out.tix[l], out.tiy[l], out.tiz[l]};
      p.torque[b] += Vec3{out.tjx[l], out.tjy[l], out.tjz[l]};
    }
  };
  auto chunk_at = [&](std::uint32_t k) {
    PairChunk c{&pair_owner_[k], &pair_partner_[k], &pair_damping_[k], &h.gtx[k],       &h.gty[k], &h.gtz[k],
                &h.ftx[k],       &h.fty[k],         &h.ftz[k],         &h.repulsion[k], &h.gap[k]};
    if constexpr (kAdhesion) c.engaged = &h.engaged[k];
    if constexpr (kRolling) {
      c.rax = &h.rax[k], c.ray = &h.ray[k], c.raz = &h.raz[k];
      c.rmx = &h.rmx[k], c.rmy = &h.rmy[k], c.rmz = &h.rmz[k];
    }
    return c;
  };
  auto evaluate = [&](const PairChunk& c) {
    if constexpr (kDefault) {
      return evaluate_pair_chunk<kLedger>(arrays, c, params_.law, history_dt, out);
    } else {
      return evaluate_pair_chunk_any<kAdhesion, kRolling, kLedger>(arrays, c, params_.law, history_dt, out);
    }
  };
  // An engaged pair acts apart too: a chunk is skipped only when none of its pairs is.
  auto none_engaged = [&](std::uint32_t k0) {
    if constexpr (!kAdhesion) return true;
    std::uint64_t bytes;
    static_assert(kPairLanes == 8);
    std::memcpy(&bytes, &h.engaged[k0], sizeof(bytes));
    return bytes == 0;
  };
  const std::uint32_t begin = pairs_.offsets[slab_offsets_[slab]],
                      end = pairs_.offsets[slab_offsets_[slab + 1]];
  const std::uint32_t live_end = slab_live_end_[slab];
  std::uint32_t k0 = begin;
  // Each chunk consumes one cache line of every double column: fetch the lines a few chunks ahead.
  constexpr std::uint32_t kAhead = 8 * kPairLanes;
  for (; k0 + kPairLanes <= end; k0 += kPairLanes) {
    if (k0 + kAhead < end) {
      const std::uint32_t f = k0 + kAhead;
      for (std::vector<double>* column : columns) __builtin_prefetch(column->data() + f, 1);
      if constexpr (kRolling)
        for (std::vector<double>* column : rolling_columns) __builtin_prefetch(column->data() + f, 1);
      __builtin_prefetch(&pair_damping_[f], 0);
    }
    // Past the pairs that touched at the build, whole chunks of apart pairs only need their gaps.
    if (k0 + kPairLanes > live_end && none_engaged(k0) &&
        skip_apart_chunk(arrays, &pair_owner_[k0], &pair_partner_[k0], &h.gap[k0]))
      continue;
    scatter(k0, kPairLanes, evaluate(chunk_at(k0)));
  }
  if (k0 < end) {
    // The last, partial chunk goes through a local copy padded with repeats of its first pair, so that the
    // kernel never touches the next slab's pairs (another thread's).
    const int n = static_cast<int>(end - k0);
    alignas(64) Index owner[kPairLanes], partner[kPairLanes];
    alignas(64) double damping[kPairLanes], tail[PairHistoryColumns::kDoubleColumns][kPairLanes];
    alignas(64) double rolling_tail[PairHistoryColumns::kRollingColumns][kPairLanes];
    alignas(64) std::uint8_t engaged_tail[kPairLanes];
    for (int l = 0; l < kPairLanes; ++l) {
      const std::uint32_t k = k0 + (l < n ? l : 0);
      owner[l] = pair_owner_[k], partner[l] = pair_partner_[k], damping[l] = pair_damping_[k];
      for (int c = 0; c < PairHistoryColumns::kDoubleColumns; ++c) tail[c][l] = (*columns[c])[k];
      if constexpr (kRolling)
        for (int c = 0; c < PairHistoryColumns::kRollingColumns; ++c)
          rolling_tail[c][l] = (*rolling_columns[c])[k];
      if constexpr (kAdhesion) engaged_tail[l] = h.engaged[k];
    }
    PairChunk c{owner,   partner, damping, tail[0], tail[1], tail[2],
                tail[3], tail[4], tail[5], tail[6], tail[7]};
    if constexpr (kAdhesion) c.engaged = engaged_tail;
    if constexpr (kRolling) {
      c.rax = rolling_tail[0], c.ray = rolling_tail[1], c.raz = rolling_tail[2];
      c.rmx = rolling_tail[3], c.rmy = rolling_tail[4], c.rmz = rolling_tail[5];
    }
    const unsigned acting = evaluate(c);
    for (int l = 0; l < n; ++l) {
      for (int col = 0; col < PairHistoryColumns::kDoubleColumns; ++col)
        (*columns[col])[k0 + l] = tail[col][l];
      if constexpr (kRolling)
        for (int col = 0; col < PairHistoryColumns::kRollingColumns; ++col)
          (*rolling_columns[col])[k0 + l] = rolling_tail[col][l];
      if constexpr (kAdhesion) h.engaged[k0 + l] = engaged_tail[l];
    }
    scatter(k0, n, acting);
  }
}

template <bool kAdhesion, bool kRolling, bool kLedger>
void DemSystem::compute_slab_pairs_reference(std::size_t slab, double history_dt) {
  const ContactLaw& law = params_.law;
  const double dt = params_.dt;
  auto& p = particles_;
  const auto& x = p.position;
  const auto& v = p.velocity;  // half-step velocities during a step
  const auto& w = p.angular_velocity;
  const auto& r = p.radius;
  const auto& kinematic = p.kinematic;
  SlabSums& sums = slab_sums_[slab];
  RollingHistory* no_rolling = nullptr;
  for (Index i = slab_offsets_[slab]; i < slab_offsets_[slab + 1]; ++i) {
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = r[i];
    Vec3 f_i, t_i;
    for (std::uint32_t k = pairs_.offsets[i]; k < pairs_.offsets[i + 1]; ++k) {
      const Index j = pairs_.partners[k];
      const Vec3 d = x[j] - xi;
      const double dist2 = norm2(d);
      const double touch = ri + r[j];
      // Apart now and at the last step: nothing to do, the history is already clear.
      const std::uint32_t e = pair_eval_[k];
      const bool active = pair_history_.active(e);
      if (dist2 > touch * touch && !active) continue;
      ContactHistory history = pair_history_.get(e);
      const double dist = std::sqrt(dist2);
      ContactGeometry geo;
      geo.normal = (1.0 / dist) * d;
      geo.gap = dist - touch;
      geo.lever_i = ri + 0.5 * geo.gap;
      geo.lever_j = r[j] + 0.5 * geo.gap;
      geo.relative_velocity =
          vi - v[j] + cross(wi, geo.lever_i * geo.normal) + cross(w[j], geo.lever_j * geo.normal);
      geo.relative_spin = wi - w[j];
      geo.damping = pair_damping_[e];
      geo.effective_radius = (kAdhesion || kRolling) ? ri * r[j] / touch : 0.0;
      double gap_before = geo.gap;
      if constexpr (kLedger) gap_before = active ? history.gap : norm(d - dt * (v[j] - vi)) - touch;
      const bool driven = kLedger && (kinematic[i] | kinematic[j]);
      const Vec3 force_before =
          driven ? force_before_step(history, geo.normal, gap_before, law, geo.effective_radius) : Vec3{};
      RollingHistory roll;
      if constexpr (kRolling) roll = pair_history_.get_rolling(e);
      const ContactResult result = evaluate_contact<kAdhesion, kRolling, kLedger>(
          geo, law, history, kRolling ? &roll : no_rolling, gap_before, history_dt);
      pair_history_.set(e, history);
      if constexpr (kRolling) pair_history_.set_rolling(e, roll);
      f_i += result.force_on_i;
      t_i += result.torque_on_i;
      p.force[j] -= result.force_on_i;
      p.torque[j] += result.torque_on_j;
      if constexpr (kLedger) {
        sums.add(result.dissipated);
        // A driven particle is a boundary: what the contact does on it is supplied by its driver.
        if (driven) {
          const Vec3 mean_force = 0.5 * (force_before + result.force_on_i);
          if (kinematic[i]) sums.wall_work -= dt * dot(mean_force, vi) + dt * dot(result.torque_on_i, wi);
          if (kinematic[j]) sums.wall_work += dt * dot(mean_force, v[j]) - dt * dot(result.torque_on_j, w[j]);
        }
      }
    }
    p.force[i] += f_i;
    p.torque[i] += t_i;
  }
}

template <bool kAdhesion, bool kRolling, bool kLedger>
void DemSystem::compute_slab_walls(std::size_t slab, double history_dt) {
  const std::size_t n_walls = walls_.size();
  const Index n = particles_.size();
  const double dt = params_.dt;
  auto& p = particles_;
  const auto& r = p.radius;
  const auto& v = p.velocity;
  const auto& w = p.angular_velocity;
  const auto& kinematic = p.kinematic;
  SlabSums& sums = slab_sums_[slab];
  RollingHistory* no_rolling = nullptr;
  const std::size_t slabs = n_slabs();
  // Wall by wall, the particles of the slab on its list.
  for (std::size_t k = 0; k < n_walls; ++k) {
    const Vec3 point = wall_point_[k], normal = wall_normal_[k];
    for (std::uint32_t c = wall_list_offsets_[k * slabs + slab]; c < wall_list_offsets_[k * slabs + slab + 1];
         ++c) {
      const Index i = wall_list_[c];
      const std::size_t slot = k * n + i;
      const Vec3 xi = p.position[i], vi = v[i], wi = w[i];
      const double ri = r[i];
      const double gap = dot(xi - point, normal) - ri;
      if (gap > 0.0 && !wall_active_[slot]) continue;
      ContactHistory& history = wall_history_[slot];
      ContactGeometry geo;
      geo.normal = -normal;
      geo.gap = gap;
      geo.lever_i = ri + 0.5 * gap;
      geo.lever_j = 0.5 * gap;
      geo.relative_velocity = vi + cross(wi, geo.lever_i * geo.normal) - wall_velocity_[k];
      geo.relative_spin = wi;
      geo.damping = wall_damping_[i];
      geo.effective_radius = ri;
      const double gap_before = wall_active_[slot] ? history.gap : gap - dot(dt * vi - wall_step_[k], normal);
      const bool moving = kLedger && (kinematic[i] || wall_moves_[k]);
      const Vec3 force_before =
          moving ? force_before_step(history, geo.normal, gap_before, wall_laws_[k], ri) : Vec3{};
      const ContactResult result = evaluate_contact<kAdhesion, kRolling, kLedger>(
          geo, wall_laws_[k], history, kRolling ? &wall_rolling_[slot] : no_rolling, gap_before, history_dt);
      wall_active_[slot] = history.active();
      p.force[i] += result.force_on_i;
      p.torque[i] += result.torque_on_i;
      sums.wall_force[k] -= result.force_on_i;
      if constexpr (kLedger) {
        sums.add(result.dissipated);
        if (moving) {
          const Vec3 mean_force = 0.5 * (force_before + result.force_on_i);
          sums.wall_work += dot(mean_force, wall_step_[k]);
          if (kinematic[i]) sums.wall_work -= dot(mean_force, dt * vi) + dt * dot(result.torque_on_i, wi);
        }
      }
    }
  }
}

template <bool kAdhesion, bool kRolling, bool kLedger>
void DemSystem::compute_slab(std::size_t slab, double history_dt) {
  slab_sums_[slab].reset();
  // The default law without driven particles goes through the SIMD kernel; every other combination through
  // the scalar reference kernel.
  if (!has_kinematic_ && use_batch_kernel_) {
    compute_slab_pairs_batched<kAdhesion, kRolling, kLedger>(slab, history_dt);
  } else {
    compute_slab_pairs_reference<kAdhesion, kRolling, kLedger>(slab, history_dt);
  }
  compute_slab_walls<kAdhesion, kRolling, kLedger>(slab, history_dt);
}

template <bool kAdhesion, bool kRolling, bool kLedger>
void DemSystem::compute_forces(double history_dt) {
  const std::size_t n_walls = walls_.size();
  // Wall kinematics over this step: position at t, displacement over the step, and the mean velocity over the
  // step (it matches the particles' half-step velocities).
  const double t0 = history_dt > 0.0 ? time_ - params_.dt : time_;
  for (std::size_t k = 0; k < n_walls; ++k) {
    wall_point_[k] = walls_[k].point_at(time_);
    wall_normal_[k] = walls_[k].normal;
    wall_step_[k] = walls_[k].point_at(t0 + params_.dt) - walls_[k].point_at(t0);
    wall_velocity_[k] = wall_step_[k] / params_.dt;
    wall_moves_[k] = wall_step_[k] == Vec3{} ? 0 : 1;
  }
#pragma omp parallel num_threads(params_.n_threads)
  {
    // Even slabs, then odd slabs: a slab writes only to itself and to the next slab, so the slabs of one
    // phase are independent. Each thread takes a contiguous run of each phase's slabs, split by that phase's
    // estimated work; the runs lie close to its block of the integration sweeps, so that its particles stay
    // in its core's cache (docs/dem.md, "Threads and determinism").
    const int t = thread_id(), n = team_size();
    for (int parity = 0; parity < 2; ++parity) {
      const std::size_t last = phase_slab_boundary(slab_work_prefix_, parity, t + 1, n);
      for (std::size_t s = phase_slab_boundary(slab_work_prefix_, parity, t, n); s < last; s += 2)
        compute_slab<kAdhesion, kRolling, kLedger>(s, history_dt);
#pragma omp barrier
    }
  }
  std::fill(wall_force_.begin(), wall_force_.end(), Vec3{});
  for (const SlabSums& sums : slab_sums_) {
    for (std::size_t k = 0; k < n_walls; ++k) wall_force_[k] += sums.wall_force[k];
    if constexpr (kLedger) {
      accumulated_.dissipated_normal += sums.dissipated.normal;
      accumulated_.dissipated_friction += sums.dissipated.friction;
      accumulated_.dissipated_rolling += sums.dissipated.rolling;
      accumulated_.dissipated_adhesion += sums.dissipated.adhesion;
      accumulated_.wall_work += sums.wall_work;
    }
  }
}

void DemSystem::step() {
  begin_step();
  finish_step();
}

void DemSystem::begin_step() {
  drift();
  evaluate_forces();
}

void DemSystem::drift() {
  const double dt = params_.dt;
  const double half = 0.5 * dt;
  const Vec3 g = params_.gravity;
  const double limit2 = 0.25 * params_.skin * params_.skin;
  auto& p = particles_;
  // Half kick, drift, the staleness test of the neighbour list, and the cleared force sums, in one sweep.
  int stale = 0;
#pragma omp parallel reduction(| : stale) num_threads(params_.n_threads)
  {
    const auto [first, last] = particle_block(thread_id(), team_size());
    for (Index i = first; i < last; ++i) {
      if (!p.kinematic[i]) {
        p.velocity[i] += half * (g + p.inverse_mass[i] * p.force[i]);
        p.angular_velocity[i] += (half * p.inverse_inertia[i]) * p.torque[i];
      }
      p.position[i] += dt * p.velocity[i];
      p.force[i] = Vec3{};
      p.torque[i] = Vec3{};
      stale |= norm2(p.position[i] - position_at_build_[i]) > limit2 ? 1 : 0;
    }
  }
  time_ += dt;
  ++step_count_;
  stale_ = stale != 0;
}

void DemSystem::evaluate_forces() {
  if (list_is_stale()) rebuild_neighbour_list();
  stale_ = false;
  (this->*compute_)(params_.dt);
}

void DemSystem::finish_step() {
  const double half = 0.5 * params_.dt;
  const Vec3 g = params_.gravity;
  auto& p = particles_;
#pragma omp parallel num_threads(params_.n_threads)
  {
    const auto [first, last] = particle_block(thread_id(), team_size());
    for (Index i = first; i < last; ++i) {
      if (p.kinematic[i]) continue;
      p.velocity[i] += half * (g + p.inverse_mass[i] * p.force[i]);
      p.angular_velocity[i] += (half * p.inverse_inertia[i]) * p.torque[i];
    }
  }
}

void DemSystem::estimate_slab_work() {
  // Relative costs per item, from the profile of the jammed benchmark box (docs/performance.md): a touching
  // pair through the chunk kernel, an apart pair in a skipped chunk, a particle's integration, a wall entry.
  constexpr double kLivePair = 1.0, kApartPair = 0.15, kParticle = 0.6, kWallEntry = 0.5;
  const std::size_t slabs = n_slabs();
  const std::size_t n_walls = walls_.size();
  slab_work_prefix_.assign(slabs + 1, 0.0);
  for (std::size_t s = 0; s < slabs; ++s) {
    const double first = pairs_.offsets[slab_offsets_[s]], end = pairs_.offsets[slab_offsets_[s + 1]];
    const double live = slab_live_end_[s] - first;
    double work = kParticle * (slab_offsets_[s + 1] - slab_offsets_[s]) + kLivePair * live +
                  kApartPair * (end - first - live);
    for (std::size_t k = 0; k < n_walls; ++k)
      work += kWallEntry * (wall_list_offsets_[k * slabs + s + 1] - wall_list_offsets_[k * slabs + s]);
    slab_work_prefix_[s + 1] = slab_work_prefix_[s] + work;
  }
}

std::pair<std::size_t, std::size_t> DemSystem::slab_block(int t, int n_threads) const {
  return {balanced_slab_boundary(slab_work_prefix_, t, n_threads),
          balanced_slab_boundary(slab_work_prefix_, t + 1, n_threads)};
}

std::pair<Index, Index> DemSystem::particle_block(int t, int n_threads) const {
  const auto [first, last] = slab_block(t, n_threads);
  return {slab_offsets_[first], slab_offsets_[last]};
}

EnergyLedger DemSystem::energy() const {
  EnergyLedger ledger = accumulated_;
  const auto& p = particles_;
  const Index n = p.size();
  const std::size_t n_walls = walls_.size();
  const bool rolling = params_.law.has_rolling();
  const bool ghosts = !ghost_.empty();
  for (Index i = 0; i < n; ++i) {
    if (p.kinematic[i] || (ghosts && ghost_[i])) continue;  // driven particles are boundaries, like walls
    ledger.kinetic_translational += 0.5 * p.mass[i] * norm2(p.velocity[i]);
    ledger.kinetic_rotational +=
        0.5 * norm2(p.angular_velocity[i]) / p.inverse_inertia[i];  // the inertia the particle moves with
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
      const RollingHistory roll = rolling ? pair_history_.get_rolling(pair_eval_[k]) : RollingHistory{};
      add(contact_energy(gap, p.radius[i] * p.radius[j] / touch, params_.law,
                         pair_history_.get(pair_eval_[k]), rolling ? &roll : nullptr));
    }
    if (ghosts && ghost_[i]) continue;  // its pairs here are this rank's; its walls its owner's
    for (std::size_t k = 0; k < n_walls; ++k) {
      const std::size_t slot = k * n + i;
      const double gap = dot(p.position[i] - walls_[k].point_at(time_), walls_[k].normal) - p.radius[i];
      add(contact_energy(gap, p.radius[i], wall_laws_[k], wall_history_[slot],
                         rolling ? &wall_rolling_[slot] : nullptr));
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
    if (!ghost_.empty() && ghost_[i]) continue;  // its walls are its owner's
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

ContactCensus DemSystem::contact_census() const {
  ContactCensus census;
  const double mu = params_.law.friction;
  for (std::size_t e = 0; e < pair_history_.size(); ++e) {
    const ContactHistory h = pair_history_.get(static_cast<std::uint32_t>(e));
    if (!(h.gap <= 0.0)) continue;
    ++census.n_touching;
    census.max_overlap = std::max(census.max_overlap, -h.gap);
    const double bound = mu * h.repulsion;
    if (bound > 0.0 && norm(h.tangential_force) >= bound * (1.0 - 1e-9)) ++census.n_sliding;
  }
  return census;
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

double DemSystem::max_overlap_evaluated() const {
  double overlap = 0.0;
  for (const double gap : pair_history_.gap) overlap = std::max(overlap, -gap);
  for (std::size_t slot = 0; slot < wall_history_.size(); ++slot)
    if (wall_active_[slot]) overlap = std::max(overlap, -wall_history_[slot].gap);
  return overlap;
}

}  // namespace pdamp::dem
