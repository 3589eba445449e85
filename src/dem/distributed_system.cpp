#include "dem/distributed_system.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"

namespace pdamp::dem {
namespace {

struct ForceRecord {
  Vec3 force, torque;
};

/// The particles' bounding box over all ranks, a little enlarged so that the largest coordinate lies inside.
Box global_bounds(const Communicator& comm, const std::vector<Vec3>& positions) {
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::infinity(), hi[a] = -lo[a];
    for (const Vec3& x : positions) {
      const double c = a == 0 ? x.x : (a == 1 ? x.y : x.z);
      lo[a] = std::min(lo[a], c), hi[a] = std::max(hi[a], c);
    }
    lo[a] = -comm.max(-lo[a]), hi[a] = comm.max(hi[a]);
    const double pad = 1e-9 * std::max(hi[a] - lo[a], 1.0);
    lo[a] -= pad, hi[a] += pad;
  }
  return Box{Vec3{lo[0], lo[1], lo[2]}, Vec3{hi[0], hi[1], hi[2]}};
}

Decomposition balanced(const Communicator& comm, const DecompositionParams& p, const Box& bounds,
                       const std::vector<Vec3>& positions) {
  const CountBelow count = counting_over_ranks(comm, positions);
  return p.layout == Decomposition::Layout::kSlabs
             ? Decomposition::balanced_slabs(bounds, p.axis, comm.size(), count)
             : Decomposition::balanced_bisection(bounds, comm.size(), count);
}

}  // namespace

DistributedDem::DistributedDem(const Communicator& comm, const DemParams& params,
                               const ParticleStore& particles, std::vector<PlaneWall> walls,
                               const DecompositionParams& decomposition, const ContactState* restored)
    : comm_(comm), params_(params), walls_(std::move(walls)), decomposition_params_(decomposition) {
  update_halo(particles);
  bounds_ = global_bounds(comm_, particles.position);
  decomposition_ = balanced(comm_, decomposition_params_, bounds_, particles.position);
  if (restored) {
    // Every rank holds the whole state: each keeps the records of its particles (a pair's, of its lower id),
    // which migration then moves on with them.
    std::unordered_map<std::uint64_t, bool> here;
    for (Index i = 0; i < particles.size(); ++i) here.emplace(particles.id[i], true);
    ContactState mine;
    mine.time = restored->time, mine.step_count = restored->step_count;
    for (const ContactState::Pair& c : restored->pairs)
      if (here.contains(c.id_lower)) mine.pairs.push_back(c);
    for (const ContactState::Wall& c : restored->walls)
      if (here.contains(c.id)) mine.walls.push_back(c);
    redistribute(particles, std::move(mine), true);
  } else {
    redistribute(particles, ContactState{});
    // The initial forces: the engine's own are this rank's pairs and walls; the rest comes from the others.
    exchange_forces();
  }
  initial_total_ = comm_.sum(engine_->energy().initial_total);
}

DistributedDem::DistributedDem(const Communicator& comm, const DemParams& params,
                               std::vector<PlaneWall> walls, const DecompositionParams& decomposition,
                               ArchiveReader& a)
    : comm_(comm), params_(params), walls_(std::move(walls)), decomposition_params_(decomposition) {
  archive_state(a);
}

void DistributedDem::update_halo(const ParticleStore& owned) {
  double r_max = 0.0;
  for (const double r : owned.radius) r_max = std::max(r_max, r);
  r_max = comm_.max(r_max);
  halo_ = 2.0 * r_max + params_.skin + (params_.law.has_adhesion() ? params_.law.adhesion_distance : 0.0);
}

void DistributedDem::rebuild(ParticleStore owned, ContactState contacts, bool recompute) {
  carried_.add_accumulated(engine_->accumulated());
  update_halo(owned);
  redistribute(std::move(owned), std::move(contacts));
  if (recompute) {
    engine_->recompute_forces();
    exchange_forces();
  }
}

void DistributedDem::booking_the_jump(const std::function<void()>& change) {
  const double before = energy().current_total();
  change();
  initial_total_ += energy().current_total() - before;
}

void DistributedDem::add_particles(const std::vector<ParticleInit>& particles) {
  booking_the_jump([&] {
    ParticleStore owned = owned_particles();
    for (const ParticleInit& q : particles) {
      if (decomposition_.owner(q.position) == comm_.rank()) owned.add(q, params_.density);
    }
    rebuild(std::move(owned), engine_->contact_state(), true);
  });
}

void DistributedDem::remove_particles(const std::vector<std::uint64_t>& ids) {
  std::vector<std::uint64_t> gone = ids;
  std::sort(gone.begin(), gone.end());
  auto removed = [&](std::uint64_t id) { return std::binary_search(gone.begin(), gone.end(), id); };
  const ParticleStore all = owned_particles();
  ParticleStore owned;
  std::int64_t found = 0;
  for (Index i = 0; i < all.size(); ++i) {
    if (removed(all.id[i]))
      ++found;
    else
      append_particle(owned, particle_record(all, i));
  }
  found = comm_.sum(found);
  PDAMP_REQUIRE(found == static_cast<std::int64_t>(gone.size()) &&
                    std::adjacent_find(gone.begin(), gone.end()) == gone.end(),
                "remove_particles: {} ids given, {} distinct particles found", ids.size(), found);
  booking_the_jump([&] {
    ContactState contacts = engine_->contact_state();
    std::erase_if(contacts.pairs,
                  [&](const ContactState::Pair& c) { return removed(c.id_lower) || removed(c.id_upper); });
    std::erase_if(contacts.walls, [&](const ContactState::Wall& c) { return removed(c.id); });
    std::erase_if(contacts.bodies, [&](const ContactState::Body& c) { return removed(c.id); });
    rebuild(std::move(owned), std::move(contacts), true);
  });
}

void DistributedDem::set_contact_law(const ContactLaw& law) {
  const double range_before = params_.law.has_adhesion() ? params_.law.adhesion_distance : 0.0;
  const double range_after = law.has_adhesion() ? law.adhesion_distance : 0.0;
  booking_the_jump([&] {
    // Each engine changes its law as one engine does (which checks it). Only a longer adhesion range needs
    // more: longer lists and a wider halo, a rebuild; otherwise a rebuild's estimate of the new pairs' last
    // gaps would book a little other dissipation than one engine does.
    engine_->set_contact_law(law);
    params_.law = law;
    if (range_after > range_before) rebuild(owned_particles(), engine_->contact_state(), false);
  });
}

void DistributedDem::set_stiffness(double normal_stiffness, double tangential_stiffness, double dt) {
  if (!stiffness_changes(params_, normal_stiffness, tangential_stiffness, dt)) return;
  booking_the_jump([&] {
    // Each spring keeps the force it carries (as DemSystem::set_stiffness scales its histories).
    ContactState contacts = engine_->contact_state();
    const double scale = params_.law.tangential_stiffness / tangential_stiffness;
    for (ContactState::Pair& c : contacts.pairs) {
      c.history.tangential = scale * c.history.tangential;
      c.rolling.angle = scale * c.rolling.angle;
    }
    for (ContactState::Wall& c : contacts.walls) {
      c.history.tangential = scale * c.history.tangential;
      c.rolling.angle = scale * c.rolling.angle;
    }
    params_.law.normal_stiffness = normal_stiffness;
    params_.law.tangential_stiffness = tangential_stiffness;
    params_.dt = dt;
    rebuild(owned_particles(), std::move(contacts), true);
  });
}

void DistributedDem::set_gravity(const Vec3& gravity) {
  booking_the_jump([&] {
    params_.gravity = gravity;
    engine_->set_gravity(gravity);
  });
}

void DistributedDem::scale_rotational_inertia(double factor) {
  booking_the_jump([&] { engine_->scale_rotational_inertia(factor); });
}

void DistributedDem::set_wall_motion(std::size_t w, WallMotion motion) {
  PDAMP_REQUIRE(w < walls_.size(), "set_wall_motion: wall {} of {}", w, walls_.size());
  engine_->set_wall_motion(w, motion);
  walls_[w].motion = std::move(motion);
}

void DistributedDem::redistribute(ParticleStore owned, ContactState contacts, bool restore) {
  restore = restore || engine_ != nullptr;
  migrate(comm_, decomposition_, owned, contacts);
  if (comm_.size() > 1 && load_imbalance(comm_.all_gather(static_cast<std::int64_t>(owned.size()))) >
                              decomposition_params_.rebalance_imbalance) {
    bounds_ = global_bounds(comm_, owned.position);
    decomposition_ = balanced(comm_, decomposition_params_, bounds_, owned.position);
    migrate(comm_, decomposition_, owned, contacts);
    ++n_rebalances_;
  }
  const GhostLayer layer = exchange_ghosts(comm_, decomposition_, owned, halo_);

  ParticleStore local = owned;
  std::vector<std::uint8_t> ghost(owned.size(), 0);
  for (Index k = 0; k < layer.particles.size(); ++k) {
    append_particle(local, particle_record(layer.particles, k));
    ghost.push_back(1);
    contacts.bodies.push_back(
        ContactState::Body{layer.particles.id[k], layer.particles.force[k], layer.particles.torque[k]});
  }
  if (engine_) {
    engine_->rebuild_on(params_, std::move(local), walls_, std::move(ghost), contacts);
  } else {
    engine_ = std::make_unique<DemSystem>(params_, std::move(local), walls_, std::move(ghost));
    if (restore) engine_->restore_contact_state(contacts);
  }
  // The engine must never rebuild its own list (its particle order is what the exchange lists index): a new
  // engine is fresh, its walls' lists built where the walls are now.
  PDAMP_REQUIRE(!engine_->list_is_stale(),
                "rank {}: a redistributed engine's neighbour lists are stale at once", comm_.rank());

  std::unordered_map<std::uint64_t, Index> index;
  const ParticleStore& p = engine_->particles();
  index.reserve(p.size());
  for (Index i = 0; i < p.size(); ++i) index.emplace(p.id[i], i);
  n_owned_ = owned.size();
  ghost_index_.resize(layer.particles.size());
  for (Index k = 0; k < layer.particles.size(); ++k) ghost_index_[k] = index.at(layer.particles.id[k]);
  ghost_owner_ = layer.owner;
  sent_index_.assign(comm_.size(), {});
  sent_count_.assign(comm_.size(), 0);
  ghost_count_.assign(comm_.size(), 0);
  for (int r = 0; r < comm_.size(); ++r) {
    for (const Index i : layer.sent[r]) sent_index_[r].push_back(index.at(owned.id[i]));
    sent_count_[r] = sent_index_[r].size();
  }
  for (const int owner : ghost_owner_) ++ghost_count_[owner];
  ++n_redistributions_;
}

DistributedDem& DistributedDem::operator=(const DistributedDem& other) {
  if (this == &other) return *this;
  comm_ = other.comm_;
  params_ = other.params_;
  walls_ = other.walls_;
  decomposition_params_ = other.decomposition_params_;
  halo_ = other.halo_;
  bounds_ = other.bounds_;
  decomposition_ = other.decomposition_;
  if (engine_ && other.engine_)
    *engine_ = *other.engine_;  // copy-assigned, so that its storage is reused
  else
    engine_ = other.engine_ ? std::make_unique<DemSystem>(*other.engine_) : nullptr;
  n_owned_ = other.n_owned_;
  ghost_index_ = other.ghost_index_;
  ghost_owner_ = other.ghost_owner_;
  sent_index_ = other.sent_index_;
  sent_count_ = other.sent_count_;
  ghost_count_ = other.ghost_count_;
  carried_ = other.carried_;
  initial_total_ = other.initial_total_;
  n_redistributions_ = other.n_redistributions_;
  n_rebalances_ = other.n_rebalances_;
  timings_ = other.timings_;
  listener_ = other.listener_;
  return *this;
}

namespace {

using clock = std::chrono::steady_clock;
/// Adds the time since the last call to `total`.
struct Lap {
  clock::time_point last = clock::now();
  void operator()(double& total) {
    const auto now = clock::now();
    total += std::chrono::duration<double>(now - last).count();
    last = now;
  }
};

}  // namespace

void DistributedDem::step() {
  begin_step();
  finish_step();
}

void DistributedDem::begin_step() {
  Lap lap;
  engine_->drift();
  lap(timings_.drift);
  if (comm_.any(engine_->list_is_stale())) {
    if (listener_) listener_->before_redistribution(*this);
    carried_.add_accumulated(engine_->accumulated());
    redistribute(owned_particles(), engine_->contact_state());
    if (listener_) listener_->after_redistribution(*this);
  }
  lap(timings_.redistribute);
  engine_->evaluate_forces();
  lap(timings_.forces);
  return_ghost_forces();
  lap(timings_.exchange);
}

void DistributedDem::finish_step() {
  Lap lap;
  send_totals();
  lap(timings_.exchange);
  engine_->finish_step();
  lap(timings_.kick);
}

void DistributedDem::return_ghost_forces() {
  if (comm_.is_serial()) return;
  const int n_ranks = comm_.size();
  const ParticleStore& p = engine_->particles();
  // Back: each ghost's force from this rank's pairs, to its owner, in the order the owner sent it.
  std::vector<std::vector<ForceRecord>> back(n_ranks);
  for (std::size_t k = 0; k < ghost_index_.size(); ++k) {
    back[ghost_owner_[k]].push_back(ForceRecord{p.force[ghost_index_[k]], p.torque[ghost_index_[k]]});
  }
  const std::vector<std::vector<ForceRecord>> partial = comm_.exchange_records_known(back, sent_count_);
  for (int r = 0; r < n_ranks; ++r) {
    PDAMP_REQUIRE(partial[r].size() == sent_index_[r].size(),
                  "rank {}: {} ghost forces from rank {}, {} sent", comm_.rank(), partial[r].size(), r,
                  sent_index_[r].size());
    for (std::size_t k = 0; k < partial[r].size(); ++k) {
      engine_->add_force(sent_index_[r][k], partial[r][k].force, partial[r][k].torque);
    }
  }
}

void DistributedDem::send_totals() {
  if (comm_.is_serial()) return;
  const int n_ranks = comm_.size();
  const ParticleStore& p = engine_->particles();
  // The owners' totals to their ghosts.
  std::vector<std::vector<ForceRecord>> out(n_ranks);
  for (int r = 0; r < n_ranks; ++r) {
    for (const Index i : sent_index_[r]) out[r].push_back(ForceRecord{p.force[i], p.torque[i]});
  }
  const std::vector<std::vector<ForceRecord>> total = comm_.exchange_records_known(out, ghost_count_);
  std::vector<std::size_t> next(n_ranks, 0);
  for (std::size_t k = 0; k < ghost_index_.size(); ++k) {
    const ForceRecord& f = total[ghost_owner_[k]][next[ghost_owner_[k]]++];
    engine_->set_force(ghost_index_[k], f.force, f.torque);
  }
}

EnergyLedger DistributedDem::energy() const {
  EnergyLedger sum = engine_->energy();
  sum.add_accumulated(carried_);
  std::vector<double> values;
  for (const double* term : sum.terms()) values.push_back(*term);
  comm_.sum_in_place(values);
  std::size_t k = 0;
  for (double* term : sum.terms()) *term = values[k++];
  sum.initial_total = initial_total_;
  return sum;
}

Vec3 DistributedDem::wall_force(std::size_t w) const {
  const Vec3 f = engine_->wall_force(w);
  std::vector<double> v{f.x, f.y, f.z};
  comm_.sum_in_place(v);
  return Vec3{v[0], v[1], v[2]};
}

namespace {

/// Every rank's `mine`, on every rank, sorted by id.
std::vector<ParticleRecord> all_of(const Communicator& comm, const std::vector<ParticleRecord>& mine) {
  const std::vector<std::vector<ParticleRecord>> all =
      comm.exchange_records(std::vector<std::vector<ParticleRecord>>(comm.size(), mine));
  std::vector<ParticleRecord> records;
  for (const auto& from_rank : all) records.insert(records.end(), from_rank.begin(), from_rank.end());
  std::sort(records.begin(), records.end(),
            [](const ParticleRecord& a, const ParticleRecord& b) { return a.id < b.id; });
  return records;
}

}  // namespace

std::vector<ParticleRecord> DistributedDem::gather_all() const {
  const ParticleStore owned = owned_particles();
  std::vector<ParticleRecord> mine;
  for (Index i = 0; i < owned.size(); ++i) mine.push_back(particle_record(owned, i));
  return all_of(comm_, mine);
}

std::vector<ParticleRecord> DistributedDem::gather(const std::vector<std::uint64_t>& ids) const {
  std::vector<std::uint64_t> wanted = ids;
  std::sort(wanted.begin(), wanted.end());
  const ParticleStore& p = engine_->particles();
  const std::vector<std::uint8_t>& ghost = engine_->ghost_flags();
  std::vector<ParticleRecord> mine;
  for (Index i = 0; i < p.size(); ++i) {
    if ((ghost.empty() || ghost[i] == 0) && std::binary_search(wanted.begin(), wanted.end(), p.id[i])) {
      mine.push_back(particle_record(p, i));
    }
  }
  return all_of(comm_, mine);
}

ParticleStore DistributedDem::owned_particles() const {
  const ParticleStore& p = engine_->particles();
  const std::vector<std::uint8_t>& ghost = engine_->ghost_flags();
  ParticleStore owned;
  for (Index i = 0; i < p.size(); ++i) {
    if (ghost.empty() || ghost[i] == 0) append_particle(owned, particle_record(p, i));
  }
  return owned;
}

std::vector<int> DistributedDem::owned_contact_counts() const {
  std::vector<int> counts = engine_->contact_counts();
  // A pair with a ghost counted here counts for the ghost's owner too.
  std::vector<std::vector<std::int32_t>> back(comm_.size());
  for (std::size_t k = 0; k < ghost_index_.size(); ++k)
    back[ghost_owner_[k]].push_back(counts[ghost_index_[k]]);
  const std::vector<std::vector<std::int32_t>> arrived = comm_.exchange_records_known(back, sent_count_);
  for (int r = 0; r < comm_.size(); ++r) {
    for (std::size_t k = 0; k < arrived[r].size(); ++k) counts[sent_index_[r][k]] += arrived[r][k];
  }
  const std::vector<std::uint8_t>& ghost = engine_->ghost_flags();
  std::vector<int> owned;
  for (Index i = 0; i < counts.size(); ++i) {
    if (ghost.empty() || ghost[i] == 0) owned.push_back(counts[i]);
  }
  return owned;
}

}  // namespace pdamp::dem
