#include "dem/particle_exchange.hpp"

#include <algorithm>
#include <unordered_map>
#include <utility>

#include "core/error.hpp"

namespace pdamp::dem {
namespace {

/// The records every rank sent, in one vector sorted by `key` (records compare by their ids).
template <class Record, class Key>
void collect_sorted(const std::vector<std::vector<Record>>& arrived, Key key, std::vector<Record>& records) {
  records.clear();
  for (const std::vector<Record>& from_rank : arrived)
    records.insert(records.end(), from_rank.begin(), from_rank.end());
  std::sort(records.begin(), records.end(),
            [&key](const Record& a, const Record& b) { return key(a) < key(b); });
}

}  // namespace

ParticleRecord particle_record(const ParticleStore& p, Index i) {
  ParticleRecord r;
  r.id = p.id[i];
  r.position = p.position[i], r.velocity = p.velocity[i], r.angular_velocity = p.angular_velocity[i];
  r.force = p.force[i], r.torque = p.torque[i];
  r.radius = p.radius[i], r.mass = p.mass[i], r.inverse_mass = p.inverse_mass[i];
  r.inverse_inertia = p.inverse_inertia[i], r.kinematic = p.kinematic[i];
  return r;
}

void append_particle(ParticleStore& p, const ParticleRecord& r) {
  p.id.push_back(r.id);
  p.position.push_back(r.position), p.velocity.push_back(r.velocity);
  p.angular_velocity.push_back(r.angular_velocity);
  p.force.push_back(r.force), p.torque.push_back(r.torque);
  p.radius.push_back(r.radius), p.mass.push_back(r.mass), p.inverse_mass.push_back(r.inverse_mass);
  p.inverse_inertia.push_back(r.inverse_inertia), p.kinematic.push_back(r.kinematic);
}

void migrate(const Communicator& comm, const Decomposition& decomposition, ParticleStore& owned,
             ContactState& contacts) {
  const int n_ranks = comm.size(), self = comm.rank();
  PDAMP_REQUIRE(decomposition.n_ranks() == n_ranks, "migrate: a decomposition of {} ranks on {} ranks",
                decomposition.n_ranks(), n_ranks);

  // Where every owned particle goes.
  std::unordered_map<std::uint64_t, int> destination;
  destination.reserve(owned.size());
  for (Index i = 0; i < owned.size(); ++i) destination[owned.id[i]] = decomposition.owner(owned.position[i]);
  auto destination_of = [&](std::uint64_t id, const char* what) {
    const auto it = destination.find(id);
    PDAMP_REQUIRE(it != destination.end(),
                  "migrate: rank {} holds the history of {} but does not own particle {}", self, what, id);
    return it->second;
  };

  std::vector<std::vector<PairRecord>> pair_mail(n_ranks);
  for (const PairRecord& pair : contacts.pairs)
    pair_mail[destination_of(pair.id_lower, "a pair")].push_back(pair);
  std::vector<std::vector<WallRecord>> wall_mail(n_ranks);
  for (const WallRecord& wall : contacts.walls)
    wall_mail[destination_of(wall.id, "a wall contact")].push_back(wall);

  std::vector<std::vector<ParticleRecord>> particle_mail(n_ranks);
  std::vector<Index> kept;
  kept.reserve(owned.size());
  for (Index i = 0; i < owned.size(); ++i) {
    const int to = destination.at(owned.id[i]);
    if (to == self) {
      kept.push_back(i);
    } else {
      particle_mail[to].push_back(particle_record(owned, i));
    }
  }

  const std::vector<std::vector<ParticleRecord>> arrived = comm.exchange_records(particle_mail);
  const std::vector<std::vector<PairRecord>> pairs_arrived = comm.exchange_records(pair_mail);
  const std::vector<std::vector<WallRecord>> walls_arrived = comm.exchange_records(wall_mail);

  ParticleStore next;
  next.reserve(kept.size());
  for (const Index i : kept) append_particle(next, particle_record(owned, i));
  for (int r = 0; r < n_ranks; ++r) {
    for (const ParticleRecord& record : arrived[r]) append_particle(next, record);
  }
  owned = std::move(next);

  collect_sorted(
      pairs_arrived, [](const PairRecord& p) { return std::pair(p.id_lower, p.id_upper); }, contacts.pairs);
  collect_sorted(
      walls_arrived, [](const WallRecord& w) { return std::pair(w.wall, w.id); }, contacts.walls);
  contacts.bodies.resize(owned.size());
  for (Index i = 0; i < owned.size(); ++i) {
    contacts.bodies[i] = ContactState::Body{owned.id[i], owned.force[i], owned.torque[i]};
  }
}

GhostLayer exchange_ghosts(const Communicator& comm, const Decomposition& decomposition,
                           const ParticleStore& owned, double halo) {
  const int n_ranks = comm.size();
  PDAMP_REQUIRE(decomposition.n_ranks() == n_ranks,
                "exchange_ghosts: a decomposition of {} ranks on {} ranks", decomposition.n_ranks(), n_ranks);
  GhostLayer layer;
  layer.sent.assign(n_ranks, {});
  std::vector<std::vector<ParticleRecord>> mail(n_ranks);
  std::vector<int> ranks;
  for (Index i = 0; i < owned.size(); ++i) {
    decomposition.ghost_ranks(owned.position[i], halo, ranks);
    for (const int r : ranks) {
      // A particle not yet migrated may name this rank among its ghost ranks: it is owned here, not a ghost.
      if (r == comm.rank()) continue;
      mail[r].push_back(particle_record(owned, i));
      layer.sent[r].push_back(i);
    }
  }
  const std::vector<std::vector<ParticleRecord>> arrived = comm.exchange_records(mail);
  for (int r = 0; r < n_ranks; ++r) {
    for (const ParticleRecord& record : arrived[r]) {
      append_particle(layer.particles, record);
      layer.owner.push_back(r);
    }
  }
  return layer;
}

CountBelow counting_over_ranks(const Communicator& comm, const std::vector<Vec3>& positions) {
  return [&comm, &positions](const Box& within, int axis, const std::vector<double>& q) {
    std::vector<std::int64_t> counts(q.size(), 0);
    for (const Vec3& x : positions) {
      if (!within.contains(x)) continue;
      const double c = axis == 0 ? x.x : (axis == 1 ? x.y : x.z);
      for (std::size_t k = 0; k < q.size(); ++k) counts[k] += c < q[k] ? 1 : 0;
    }
    comm.sum_in_place(counts);
    return std::vector<double>(counts.begin(), counts.end());
  };
}

}  // namespace pdamp::dem
