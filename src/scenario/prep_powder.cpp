#include "scenario/prep_powder.hpp"

#include <algorithm>
#include <numbers>
#include <unordered_map>

#include "core/error.hpp"
#include "dem/particle_exchange.hpp"
#include "scenario/bed_cache.hpp"
#include "scenario/packing_preparation.hpp"

namespace pdamp::scenario {
namespace {

double sphere_volume(double r) {
  return 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

/// Each wall's prescribed motion (the plate's changes during a preparation; the walls' geometry does not).
template <class Archive>
void archive_motions(Archive& a, std::vector<dem::PlaneWall>& walls) {
  auto n = static_cast<std::uint64_t>(walls.size());
  a("prep.n_walls", n);
  if constexpr (Archive::kReading) {
    if (n != walls.size()) a.fail("a preparation with {} walls, this one has {}", n, walls.size());
  }
  for (dem::PlaneWall& w : walls) {
    auto kind = static_cast<std::int32_t>(w.motion.kind);
    a("prep.wall.kind", kind);
    w.motion.kind = static_cast<dem::WallMotion::Kind>(kind);
    a("prep.wall.velocity", w.motion.velocity), a("prep.wall.times", w.motion.times);
    a("prep.wall.displacements", w.motion.displacements);
  }
}

/// The head of a preparation engine's state: its params (law, stiffness, dt and gravity change between the
/// phases) and its walls' motions. Reading, `params` comes in with the threads to run on.
template <class Archive>
void archive_head(Archive& a, dem::DemParams& params, std::vector<dem::PlaneWall>& walls) {
  const int n_threads = params.n_threads;
  a("prep.params", params);
  if constexpr (Archive::kReading) params.n_threads = n_threads;
  archive_motions(a, walls);
}

/// The particle-particle contacts of one engine's neighbour list.
PairContacts list_contacts(const dem::DemSystem& system) {
  const dem::ParticleStore& p = system.particles();
  const dem::PairList& pairs = system.pair_list();
  PairContacts out;
  for (dem::Index i = 0; i < pairs.n_rows(); ++i) {
    for (std::uint32_t k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
      const dem::Index j = pairs.partners[k];
      const double overlap = p.radius[i] + p.radius[j] - norm(p.position[j] - p.position[i]);
      out.max_overlap = std::max(out.max_overlap, overlap);
      out.n_touching += overlap >= 0.0;
    }
  }
  return out;
}

/// The per-particle loops of the queries, over the particles `take` accepts (the owned ones on a rank).
template <class Take>
double kinetic_energy_of(const dem::ParticleStore& p, const Take& take) {
  double e = 0.0;
  for (dem::Index i = 0; i < p.size(); ++i)
    if (take(i)) e += 0.5 * p.mass[i] * norm2(p.velocity[i]);
  return e;
}
template <class Take>
double mass_of(const dem::ParticleStore& p, const Take& take) {
  double mass = 0.0;
  for (dem::Index i = 0; i < p.size(); ++i)
    if (take(i)) mass += p.mass[i];
  return mass;
}
template <class Take>
double highest_top_of(const dem::ParticleStore& p, const Take& take) {
  double top = 0.0;
  for (dem::Index i = 0; i < p.size(); ++i)
    if (take(i)) top = std::max(top, p.position[i].z + p.radius[i]);
  return top;
}
template <class Take>
RainTops rain_tops_of(const dem::ParticleStore& p, double landed_speed2, const Take& take) {
  RainTops tops;
  for (dem::Index i = 0; i < p.size(); ++i) {
    if (!take(i)) continue;
    double& top = norm2(p.velocity[i]) < landed_speed2 ? tops.landed : tops.falling;
    top = std::max(top, p.position[i].z + p.radius[i]);
  }
  return tops;
}
template <class Take>
double volume_in_box_of(const dem::ParticleStore& p, const Vec3& lo, const Vec3& hi, const Take& take) {
  double volume = 0.0;
  for (dem::Index i = 0; i < p.size(); ++i)
    if (take(i)) volume += sphere_volume_in_box(p.position[i], p.radius[i], lo, hi);
  return volume;
}
template <class Take>
double volume_below_of(const dem::ParticleStore& p, double z, const Take& take) {
  double below = 0.0;
  for (dem::Index i = 0; i < p.size(); ++i)
    if (take(i) && p.position[i].z < z) below += sphere_volume(p.radius[i]);
  return below;
}
/// The volume in each slice (not yet divided by the slice's).
template <class Take>
std::vector<double> slice_volumes_of(const dem::ParticleStore& p, double height, int n_slices,
                                     const Take& take) {
  std::vector<double> volumes(std::max(1, n_slices), 0.0);
  const double slice = height / static_cast<double>(volumes.size());
  for (dem::Index i = 0; i < p.size(); ++i) {
    if (!take(i)) continue;
    for (std::size_t k = 0; k < volumes.size(); ++k)
      volumes[k] += sphere_volume_in_slab(p.position[i].z, p.radius[i], k * slice, (k + 1) * slice);
  }
  return volumes;
}
std::vector<double> profile_of(std::vector<double> volumes, double area, double height) {
  const double slice = height / static_cast<double>(volumes.size());
  for (double& phi : volumes) phi /= area * slice;
  return volumes;
}
template <class Take>
double flow_fluctuation_of(const dem::ParticleStore& p, double rate, const Vec3& centre, const Take& take) {
  double sum = 0.0;
  for (dem::Index i = 0; i < p.size(); ++i)
    if (take(i)) sum += norm2(p.velocity[i] - rate * (p.position[i] - centre));
  return sum;
}
template <class Take>
std::vector<ParticleHeight> heights_of(const dem::ParticleStore& p, const Take& take) {
  std::vector<ParticleHeight> out;
  for (dem::Index i = 0; i < p.size(); ++i)
    if (take(i)) out.push_back(ParticleHeight{p.position[i].z, p.radius[i], p.id[i]});
  return out;
}
constexpr auto kEvery = [](dem::Index) { return true; };

/// Whether engine index i of a rank's engine is owned there (not a ghost).
struct OwnedHere {
  const std::vector<std::uint8_t>* ghost;
  bool operator()(dem::Index i) const { return ghost->empty() || (*ghost)[i] == 0; }
};

/// The stepping and the operations, which one engine and the decomposed powder offer under the same names.
template <class Powder>
class ForwardingPowder : public PrepPowder {
 public:
  explicit ForwardingPowder(Powder powder) : powder_(std::move(powder)) {}
  void begin_step() override { powder_.begin_step(); }
  void finish_step() override { powder_.finish_step(); }
  double time() const override { return powder_.time(); }
  const dem::DemParams& params() const override { return powder_.params(); }
  const std::vector<dem::PlaneWall>& walls() const override { return powder_.walls(); }
  Vec3 wall_force(std::size_t w) const override { return powder_.wall_force(w); }
  void set_wall_motion(std::size_t w, dem::WallMotion motion) override {
    powder_.set_wall_motion(w, std::move(motion));
  }
  void set_gravity(const Vec3& gravity) override { powder_.set_gravity(gravity); }
  void scale_rotational_inertia(double factor) override { powder_.scale_rotational_inertia(factor); }
  void set_contact_law(const dem::ContactLaw& law) override { powder_.set_contact_law(law); }
  void set_stiffness(double normal_stiffness, double tangential_stiffness, double dt) override {
    powder_.set_stiffness(normal_stiffness, tangential_stiffness, dt);
  }
  void add_particles(const std::vector<dem::ParticleInit>& particles) override {
    powder_.add_particles(particles);
  }
  void remove_particles(const std::vector<std::uint64_t>& ids) override { powder_.remove_particles(ids); }
  /// This rank's state: the params and the walls' motions, then the powder's own archive.
  void write_state(ArchiveWriter& a) override {
    dem::DemParams params = powder_.params();
    std::vector<dem::PlaneWall> walls = powder_.walls();
    archive_head(a, params, walls);
    powder_.archive_state(a);
  }

 protected:
  Powder powder_;
};

/// One engine: the queries as the protocol computed them before the ranks.
class EnginePowder final : public ForwardingPowder<dem::DemSystem> {
 public:
  explicit EnginePowder(dem::DemSystem system) : ForwardingPowder(std::move(system)) {}
  std::unique_ptr<PrepPowder> clone() const override { return std::make_unique<EnginePowder>(powder_); }
  std::int64_t step_count() const override { return powder_.step_count(); }
  double max_overlap() const override { return powder_.max_overlap(); }
  dem::ContactCensus contact_census() const override { return powder_.contact_census(); }
  PairContacts pair_contacts() const override { return list_contacts(powder_); }
  std::size_t n_particles() const override { return powder_.particles().size(); }
  double mass() const override { return mass_of(powder_.particles(), kEvery); }
  double kinetic_energy() const override { return kinetic_energy_of(powder_.particles(), kEvery); }
  double highest_top() const override { return highest_top_of(powder_.particles(), kEvery); }
  RainTops rain_tops(double landed_speed2) const override {
    return rain_tops_of(powder_.particles(), landed_speed2, kEvery);
  }
  double density_in_box(const Vec3& lo, const Vec3& hi) const override {
    const dem::ParticleStore& s = powder_.particles();
    return packing_density_in_box(s.position, s.radius, lo, hi);
  }
  double volume_below(double z) const override { return volume_below_of(powder_.particles(), z, kEvery); }
  std::vector<double> density_profile(double area, double height, int n_slices) const override {
    return profile_of(slice_volumes_of(powder_.particles(), height, n_slices, kEvery), area, height);
  }
  double surface_height(double size_x, double size_y, double cell) const override {
    const dem::ParticleStore& s = powder_.particles();
    return bed_surface_height(s.position, s.radius, size_x, size_y, cell);
  }
  std::vector<ParticleHeight> heights() const override { return heights_of(powder_.particles(), kEvery); }
  std::vector<dem::ParticleRecord> gathered() const override {
    const dem::ParticleStore& s = powder_.particles();
    std::vector<dem::ParticleRecord> out;
    out.reserve(s.size());
    for (dem::Index i = 0; i < s.size(); ++i) out.push_back(dem::particle_record(s, i));
    std::sort(out.begin(), out.end(),
              [](const dem::ParticleRecord& a, const dem::ParticleRecord& b) { return a.id < b.id; });
    return out;
  }
  double flow_fluctuation(double rate, const Vec3& centre) const override {
    return flow_fluctuation_of(powder_.particles(), rate, centre, kEvery);
  }
  void add_flow_drag(double drag, double rate, const Vec3& centre) override {
    const dem::ParticleStore& q = powder_.particles();
    for (dem::Index i = 0; i < q.size(); ++i)
      powder_.add_force(i, (-q.mass[i] * drag) * (q.velocity[i] - rate * (q.position[i] - centre)), Vec3{});
  }
  void save_bed(const std::string& path, const std::string& key) const override {
    scenario::save_bed(path, key, powder_.particles(), powder_.contact_state());
  }
  int rank() const override { return 0; }
  int n_ranks() const override { return 1; }
  dem::ParticleStore local_particles() const override { return powder_.particles(); }
  std::vector<int> local_contact_counts() const override { return powder_.contact_counts(); }
  const dem::DemSystem& engine() const { return powder_; }
};

/// The powder on the ranks: each query sums, maximises or counts over this rank's owned particles, then over
/// the ranks in rank order.
class RankPowder final : public ForwardingPowder<dem::DistributedDem> {
 public:
  RankPowder(const Communicator& comm, dem::DistributedDem powder)
      : ForwardingPowder(std::move(powder)), comm_(comm) {
    count();
  }
  std::unique_ptr<PrepPowder> clone() const override { return std::make_unique<RankPowder>(*this); }
  std::int64_t step_count() const override { return powder_.engine().step_count(); }
  double max_overlap() const override { return comm_.max(powder_.engine().max_overlap()); }
  dem::ContactCensus contact_census() const override {
    dem::ContactCensus census = powder_.engine().contact_census();
    std::vector<std::int64_t> counts{static_cast<std::int64_t>(census.n_touching),
                                     static_cast<std::int64_t>(census.n_sliding)};
    comm_.sum_in_place(counts);
    census.n_touching = static_cast<std::size_t>(counts[0]);
    census.n_sliding = static_cast<std::size_t>(counts[1]);
    census.max_overlap = comm_.max(census.max_overlap);
    return census;
  }
  PairContacts pair_contacts() const override {
    PairContacts out = list_contacts(powder_.engine());  // the pairs this rank evaluates, each pair once
    out.n_touching = static_cast<std::size_t>(comm_.sum(static_cast<std::int64_t>(out.n_touching)));
    out.max_overlap = comm_.max(out.max_overlap);
    return out;
  }
  std::size_t n_particles() const override { return n_particles_; }
  double mass() const override { return comm_.sum(mass_of(particles(), owned())); }
  double kinetic_energy() const override { return comm_.sum(kinetic_energy_of(particles(), owned())); }
  double highest_top() const override { return comm_.max(highest_top_of(particles(), owned())); }
  RainTops rain_tops(double landed_speed2) const override {
    const RainTops mine = rain_tops_of(particles(), landed_speed2, owned());
    return RainTops{comm_.max(mine.landed), comm_.max(mine.falling)};
  }
  double density_in_box(const Vec3& lo, const Vec3& hi) const override {
    return comm_.sum(volume_in_box_of(particles(), lo, hi, owned())) /
           ((hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z));
  }
  double volume_below(double z) const override { return comm_.sum(volume_below_of(particles(), z, owned())); }
  std::vector<double> density_profile(double area, double height, int n_slices) const override {
    std::vector<double> volumes = slice_volumes_of(particles(), height, n_slices, owned());
    comm_.sum_in_place(volumes);
    return profile_of(std::move(volumes), area, height);
  }
  double surface_height(double size_x, double size_y, double cell) const override {
    const dem::ParticleStore& p = particles();
    std::vector<Vec3> centres;
    std::vector<double> radii;
    for (dem::Index i = 0; i < p.size(); ++i) {
      if (!owned()(i)) continue;
      centres.push_back(p.position[i]);
      radii.push_back(p.radius[i]);
    }
    std::vector<double> tops = column_tops(centres, radii, size_x, size_y, cell);
    comm_.max_in_place(tops);
    double sum = 0.0;
    for (double h : tops) sum += h;
    return sum / static_cast<double>(tops.size());
  }
  std::vector<ParticleHeight> heights() const override {
    const std::vector<ParticleHeight> mine = heights_of(particles(), owned());
    std::vector<ParticleHeight> all;
    for (const auto& from_rank :
         comm_.exchange_records(std::vector<std::vector<ParticleHeight>>(comm_.size(), mine)))
      all.insert(all.end(), from_rank.begin(), from_rank.end());
    return all;
  }
  std::vector<dem::ParticleRecord> gathered() const override { return powder_.gather_all(); }
  double flow_fluctuation(double rate, const Vec3& centre) const override {
    return comm_.sum(flow_fluctuation_of(particles(), rate, centre, owned()));
  }
  void add_flow_drag(double drag, double rate, const Vec3& centre) override {
    const dem::ParticleStore& q = particles();
    for (dem::Index i = 0; i < q.size(); ++i) {
      if (owned()(i))
        powder_.add_force(i, (-q.mass[i] * drag) * (q.velocity[i] - rate * (q.position[i] - centre)), Vec3{});
    }
  }
  void add_particles(const std::vector<dem::ParticleInit>& particles) override {
    ForwardingPowder::add_particles(particles);
    count();
  }
  void remove_particles(const std::vector<std::uint64_t>& ids) override {
    ForwardingPowder::remove_particles(ids);
    count();
  }
  /// Rank 0 writes the gathered bed, each rank's particles in its engine's order and the ranks in order
  /// (so that on one rank the file is the engine's), with every rank's contacts.
  void save_bed(const std::string& path, const std::string& key) const override {
    const dem::ParticleStore owned_here = powder_.owned_particles();
    std::vector<dem::ParticleRecord> mine;
    for (dem::Index i = 0; i < owned_here.size(); ++i) mine.push_back(dem::particle_record(owned_here, i));
    const auto records = comm_.gather_records(mine);
    // The engine's pairs are those this rank evaluates, and its wall contacts its own particles' (a ghost's
    // wall slots are never active): each contact once over the ranks.
    const dem::ContactState state = powder_.engine().contact_state();
    const auto pairs = comm_.gather_records(state.pairs);
    const auto walls = comm_.gather_records(state.walls);
    if (comm_.rank() != 0) return;
    dem::ContactState whole;
    whole.time = state.time, whole.step_count = state.step_count;
    for (const auto& r : pairs) whole.pairs.insert(whole.pairs.end(), r.begin(), r.end());
    for (const auto& r : walls) whole.walls.insert(whole.walls.end(), r.begin(), r.end());
    dem::ParticleStore store;
    for (const auto& from_rank : records) {
      for (const dem::ParticleRecord& q : from_rank) {
        dem::append_particle(store, q);
        whole.bodies.push_back(dem::ContactState::Body{q.id, q.force, q.torque});
      }
    }
    scenario::save_bed(path, key, store, whole);
  }
  int rank() const override { return comm_.rank(); }
  int n_ranks() const override { return comm_.size(); }
  dem::ParticleStore local_particles() const override { return powder_.owned_particles(); }
  std::vector<int> local_contact_counts() const override { return powder_.owned_contact_counts(); }

 private:
  const dem::ParticleStore& particles() const { return powder_.engine().particles(); }
  OwnedHere owned() const { return OwnedHere{&powder_.engine().ghost_flags()}; }

  /// The particles over all ranks, counted whenever they change (the progress line asks every step).
  void count() {
    n_particles_ = static_cast<std::size_t>(comm_.sum(static_cast<std::int64_t>(powder_.n_owned())));
  }

  Communicator comm_;
  std::size_t n_particles_ = 0;
};

/// Rank r's share of the whole powder for the decomposition to start from: a contiguous block by index.
dem::ParticleStore share_of(const Communicator& comm, const dem::ParticleStore& all) {
  const std::size_t n = all.size();
  const auto r = static_cast<std::size_t>(comm.rank()), size = static_cast<std::size_t>(comm.size());
  dem::ParticleStore share;
  for (std::size_t i = r * n / size; i < (r + 1) * n / size; ++i)
    dem::append_particle(share, dem::particle_record(all, static_cast<dem::Index>(i)));
  return share;
}

}  // namespace

std::unique_ptr<PrepPowder> EnginePowderMaker::make(const dem::DemParams& params,
                                                    dem::ParticleStore particles,
                                                    std::vector<dem::PlaneWall> walls) const {
  return std::make_unique<EnginePowder>(dem::DemSystem(params, std::move(particles), std::move(walls)));
}

std::unique_ptr<PrepPowder> EnginePowderMaker::make_restored(const dem::DemParams& params,
                                                             dem::ParticleStore particles,
                                                             std::vector<dem::PlaneWall> walls,
                                                             const dem::ContactState& contacts) const {
  dem::DemSystem system(params, std::move(particles), std::move(walls));
  system.restore_contact_state(contacts);
  return std::make_unique<EnginePowder>(std::move(system));
}

std::unique_ptr<PrepPowder> EnginePowderMaker::read(ArchiveReader& a, const dem::DemParams& params,
                                                    std::vector<dem::PlaneWall> walls) const {
  dem::DemParams head = params;
  archive_head(a, head, walls);
  dem::DemSystem system(head, dem::ParticleStore{}, std::move(walls));
  system.archive_state(a);
  return std::make_unique<EnginePowder>(std::move(system));
}

std::unique_ptr<PrepPowder> RankPowderMaker::make(const dem::DemParams& params, dem::ParticleStore particles,
                                                  std::vector<dem::PlaneWall> walls) const {
  return std::make_unique<RankPowder>(comm_, dem::DistributedDem(comm_, params, share_of(comm_, particles),
                                                                 std::move(walls), decomposition_));
}

std::unique_ptr<PrepPowder> RankPowderMaker::make_restored(const dem::DemParams& params,
                                                           dem::ParticleStore particles,
                                                           std::vector<dem::PlaneWall> walls,
                                                           const dem::ContactState& contacts) const {
  // The saved forces in the store, which the decomposition moves with the particles.
  std::unordered_map<std::uint64_t, const dem::ContactState::Body*> body;
  for (const dem::ContactState::Body& b : contacts.bodies) body.emplace(b.id, &b);
  for (dem::Index i = 0; i < particles.size(); ++i) {
    const auto found = body.find(particles.id[i]);
    if (found == body.end()) continue;
    particles.force[i] = found->second->force;
    particles.torque[i] = found->second->torque;
  }
  return std::make_unique<RankPowder>(
      comm_, dem::DistributedDem(comm_, params, share_of(comm_, particles), std::move(walls), decomposition_,
                                 &contacts));
}

std::unique_ptr<PrepPowder> RankPowderMaker::read(ArchiveReader& a, const dem::DemParams& params,
                                                  std::vector<dem::PlaneWall> walls) const {
  dem::DemParams head = params;
  archive_head(a, head, walls);
  return std::make_unique<RankPowder>(comm_,
                                      dem::DistributedDem(comm_, head, std::move(walls), decomposition_, a));
}

const dem::DemSystem* engine_of(const PrepPowder& powder) {
  const auto* one = dynamic_cast<const EnginePowder*>(&powder);
  return one ? &one->engine() : nullptr;
}

}  // namespace pdamp::scenario
