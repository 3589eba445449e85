#include "coupling/face_contact.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <map>

#include "core/error.hpp"

namespace pdamp::coupling {

InterfaceSurface make_interface(const fem::Mesh& mesh, const std::vector<fem::Quad4Face>& faces) {
  PDAMP_REQUIRE(!faces.empty(), "the coupling interface has no faces");
  InterfaceSurface surface;
  std::map<std::int32_t, std::int32_t> local;
  for (const fem::Quad4Face& face : faces)
    for (std::int32_t node : face.nodes) local.emplace(node, 0);
  for (auto& [node, index] : local) {
    index = static_cast<std::int32_t>(surface.nodes.size());
    surface.nodes.push_back(node);
    surface.reference.push_back(mesh.nodes[node]);
  }
  for (const fem::Quad4Face& face : faces) {
    std::array<std::int32_t, 4> f;
    for (int a = 0; a < 4; ++a) f[a] = local.at(face.nodes[a]);
    surface.faces.push_back(f);
  }
  return surface;
}

FaceContactField::FaceContactField(InterfaceSurface surface, const FaceContactParams& params)
    : surface_(std::move(surface)), params_(params) {
  PDAMP_REQUIRE(params_.dt > 0.0, "coupling: time step {} must be > 0", params_.dt);
  PDAMP_REQUIRE(params_.margin > 0.0, "coupling: face grid margin {} must be > 0", params_.margin);
  node_force_.assign(surface_.n_nodes(), Vec3{});
}

std::uint32_t FaceContactField::slot_of(std::uint64_t id) const {
  if (!id_to_slot_.empty()) return id < id_to_slot_.size() ? id_to_slot_[id] : UINT32_MAX;
  const auto it = std::lower_bound(slot_ids_.begin(), slot_ids_.end(), id);
  return it != slot_ids_.end() && *it == id ? static_cast<std::uint32_t>(it - slot_ids_.begin()) : UINT32_MAX;
}

void FaceContactField::prepare_slots(const dem::ParticleStore& particles) {
  const dem::Index n = particles.size();
  if (slot_ids_.empty() && n > 0) {
    // Slots are given once, by id; ids are stable while the engine reorders its particles.
    slot_ids_ = particles.id;
    std::sort(slot_ids_.begin(), slot_ids_.end());
    PDAMP_REQUIRE(std::adjacent_find(slot_ids_.begin(), slot_ids_.end()) == slot_ids_.end(),
                  "coupling: particle ids are not unique");
    const std::uint64_t max_id = slot_ids_.back();
    if (max_id < 4 * static_cast<std::uint64_t>(n) + 1024) {
      id_to_slot_.assign(max_id + 1, UINT32_MAX);
      for (std::size_t s = 0; s < slot_ids_.size(); ++s)
        id_to_slot_[slot_ids_[s]] = static_cast<std::uint32_t>(s);
    }
    slot_entry_.assign(n, UINT32_MAX);
    double r_max = 0.0;
    for (double r : particles.radius) r_max = std::max(r_max, r);
    const double range = params_.law.has_adhesion() ? params_.law.adhesion_distance : 0.0;
    search_radius_max_ = 1.5 * r_max + range;
  }
  PDAMP_REQUIRE(n == slot_ids_.size(), "coupling: the particle count changed from {} to {}", slot_ids_.size(),
                n);
}

bool FaceContactField::list_is_stale(const dem::ParticleStore& particles, std::span<const Vec3> node_position,
                                     std::int64_t particle_epoch) const {
  if (particle_epoch < 0 || particle_epoch != list_epoch_ || particles.size() != list_n_particles_)
    return true;
  if (list_positions_.size() != node_position.size()) return true;
  const double limit2 = 0.25 * params_.margin * params_.margin;
  for (std::size_t k = 0; k < node_position.size(); ++k)
    if (norm2(node_position[k] - list_positions_[k]) > limit2) return true;
  return false;
}

namespace {

/// Squared distance from p to the box [box[0], box[1]].
double box_distance2(const std::array<Vec3, 2>& box, const Vec3& p) {
  double d2 = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double d = std::max({box[0][c] - p[c], p[c] - box[1][c], 0.0});
    d2 += d * d;
  }
  return d2;
}

}  // namespace

void FaceContactField::build_grid(std::span<const Vec3> node_position, double grow) {
  // Each face goes into every cell its bounding box, grown by `grow`, overlaps; a particle looks only into
  // the cell of its centre.
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  double extent = 0.0;
  std::vector<std::array<Vec3, 2>> boxes(surface_.faces.size());
  for (std::size_t f = 0; f < surface_.faces.size(); ++f) {
    Vec3 a{INFINITY, INFINITY, INFINITY}, b{-INFINITY, -INFINITY, -INFINITY};
    for (std::int32_t node : surface_.faces[f]) {
      const Vec3& x = node_position[node];
      for (int c = 0; c < 3; ++c) a[c] = std::min(a[c], x[c]), b[c] = std::max(b[c], x[c]);
    }
    for (int c = 0; c < 3; ++c) {
      extent = std::max(extent, b[c] - a[c]);
      lo[c] = std::min(lo[c], a[c] - grow), hi[c] = std::max(hi[c], b[c] + grow);
    }
    boxes[f] = {a, b};
  }
  Grid& g = grid_;
  g.lo = lo;
  g.cell = std::max(extent, grow);
  for (int c = 0; c < 3; ++c) g.dims[c] = std::max<std::int64_t>(1, std::ceil((hi[c] - lo[c]) / g.cell));
  const std::int64_t n_cells = g.dims[0] * g.dims[1] * g.dims[2];
  PDAMP_REQUIRE(n_cells < (std::int64_t{1} << 31), "coupling: face grid of {} cells is too large", n_cells);
  auto range_of = [&](const std::array<Vec3, 2>& box, int c) {
    const std::int64_t a =
        std::clamp<std::int64_t>(std::floor((box[0][c] - grow - lo[c]) / g.cell), 0, g.dims[c] - 1);
    const std::int64_t b =
        std::clamp<std::int64_t>(std::floor((box[1][c] + grow - lo[c]) / g.cell), 0, g.dims[c] - 1);
    return std::pair{a, b};
  };
  g.offsets.assign(n_cells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> fill;
    if (pass == 1) {
      for (std::int64_t k = 0; k < n_cells; ++k) g.offsets[k + 1] += g.offsets[k];
      g.faces.assign(g.offsets[n_cells], 0);
      fill.assign(g.offsets.begin(), g.offsets.end() - 1);
    }
    for (std::size_t f = 0; f < boxes.size(); ++f) {
      const auto [x0, x1] = range_of(boxes[f], 0);
      const auto [y0, y1] = range_of(boxes[f], 1);
      const auto [z0, z1] = range_of(boxes[f], 2);
      for (std::int64_t z = z0; z <= z1; ++z)
        for (std::int64_t y = y0; y <= y1; ++y)
          for (std::int64_t x = x0; x <= x1; ++x) {
            const std::int64_t cell = (z * g.dims[1] + y) * g.dims[0] + x;
            if (pass == 0)
              ++g.offsets[cell + 1];
            else
              g.faces[fill[cell]++] = static_cast<std::uint32_t>(f);
          }
    }
  }
  face_box_ = std::move(boxes);
  ++n_grid_builds_;
}

void FaceContactField::build_near_wall_list(const dem::ParticleStore& particles,
                                            std::span<const Vec3> node_position,
                                            std::int64_t particle_epoch) {
  // Until the list is stale a particle moves at most the margin from where it is now (margin / 2 since the
  // epoch began, which may have been up to margin / 2 before now) and a node at most margin / 2, so that the
  // distance from a particle to a face's box shrinks by at most 1.5 margin.
  const double slack = 1.5 * params_.margin;
  build_grid(node_position, search_radius_max_ + slack);
  const double range = params_.law.has_adhesion() ? params_.law.adhesion_distance : 0.0;

  // The old entries: their slots are freed, their committed contacts carried over to the new entries.
  NearWallList old = std::move(near_);
  std::vector<FaceContact> old_committed = std::move(committed_);
  std::vector<std::uint8_t> old_count = std::move(committed_count_);
  for (std::uint32_t s : old.slot) slot_entry_[s] = UINT32_MAX;
  std::vector<std::uint32_t> old_entry_of_slot(slot_ids_.size(), UINT32_MAX);
  for (std::size_t e = 0; e < old.slot.size(); ++e)
    if (old_count[e] > 0) old_entry_of_slot[old.slot[e]] = static_cast<std::uint32_t>(e);

  near_ = NearWallList{};
  const Grid& g = grid_;
  const dem::Index n = particles.size();
  for (dem::Index i = 0; i < n; ++i) {
    if (particles.kinematic[i] || (!excluded_.empty() && excluded_[i]))
      continue;  // driven particles are boundaries of the powder, not of the structure; ghosts are elsewhere
    const std::uint32_t slot = slot_of(particles.id[i]);
    PDAMP_REQUIRE(slot != UINT32_MAX, "coupling: unknown particle id {}", particles.id[i]);
    const Vec3 xp = particles.position[i];
    const double reach = particles.radius[i] * 1.5 + range + slack;
    const std::size_t first = near_.faces.size();
    bool inside = true;
    std::int64_t cell[3];
    for (int c = 0; c < 3; ++c) {
      cell[c] = static_cast<std::int64_t>(std::floor((xp[c] - g.lo[c]) / g.cell));
      inside = inside && cell[c] >= 0 && cell[c] < g.dims[c];
    }
    if (inside) {
      const std::int64_t c = (cell[2] * g.dims[1] + cell[1]) * g.dims[0] + cell[0];
      for (std::uint32_t k = g.offsets[c]; k < g.offsets[c + 1]; ++k) {
        const std::uint32_t f = g.faces[k];
        if (box_distance2(face_box_[f], xp) <= reach * reach)
          near_.faces.push_back(static_cast<std::int32_t>(f));
      }
    }
    if (near_.faces.size() == first && old_entry_of_slot[slot] == UINT32_MAX) continue;
    slot_entry_[slot] = static_cast<std::uint32_t>(near_.particle.size());
    near_.particle.push_back(i);
    near_.slot.push_back(slot);
    near_.offsets.push_back(static_cast<std::uint32_t>(near_.faces.size()));
  }

  const std::size_t n_entries = near_.particle.size();
  committed_.assign(n_entries * kMaxFaceContacts, FaceContact{});
  trial_.assign(n_entries * kMaxFaceContacts, FaceContact{});
  committed_count_.assign(n_entries, 0);
  trial_count_.assign(n_entries, 0);
  trial_written_.assign(n_entries, 0);
  for (std::size_t e = 0; e < n_entries; ++e) {
    const std::uint32_t from = old_entry_of_slot[near_.slot[e]];
    if (from == UINT32_MAX) continue;
    committed_count_[e] = old_count[from];
    std::copy_n(old_committed.begin() + from * kMaxFaceContacts, old_count[from],
                committed_.begin() + e * kMaxFaceContacts);
  }
  particle_force_.assign(n, Vec3{});
  particle_torque_.assign(n, Vec3{});
  entry_dissipated_.assign(n_entries, dem::ContactDissipation{});
  entry_wall_work_.assign(n_entries, 0.0);
  list_positions_.assign(node_position.begin(), node_position.end());
  list_epoch_ = particle_epoch;
  list_n_particles_ = n;
  ++n_list_builds_;
}

namespace {

struct Candidate {
  std::int32_t face;
  QuadProjection projection;
};
/// Whether the centre p lies behind the face at its interior closest point q (the normal there by the
/// right-hand rule, x_,xi x x_,eta, unnormalised: only its sign matters).
bool behind_face(const QuadPatch& patch, const QuadProjection& q, const Vec3& p) {
  if (q.feature != FaceFeature::interior) return false;
  const Vec3 n = cross(patch.e_xi + q.eta * patch.e_xieta, patch.e_eta + q.xi * patch.e_xieta);
  return dot(p - q.point, n) < 0.0;
}

/// Storage for one candidate that is not initialised (a particle fills a few of its 32 slots).
union CandidateSlot {
  Candidate c;
  CandidateSlot() {}
};

}  // namespace

template <bool kAdhesion, bool kRolling>
void FaceContactField::evaluate_entry(const dem::ParticleStore& particles, std::uint32_t e,
                                      std::span<const Vec3> x, std::span<const Vec3> step,
                                      double history_dt) {
  const dem::Index i = near_.particle[e];
  assert(particles.id[i] == slot_ids_[near_.slot[e]]);
  const FaceContact* before = &committed_[e * kMaxFaceContacts];
  const int n_before = committed_count_[e];
  FaceContact* after = &trial_[e * kMaxFaceContacts];
  trial_written_[e] = 0;

  const Vec3 xp = particles.position[i];
  const dem::ContactLaw& law = params_.law;
  const double r = particles.radius[i];
  const double range = kAdhesion ? law.adhesion_distance : 0.0;
  const double reach = r + range;         // the interaction sphere
  const double search = reach + 0.5 * r;  // candidates, also to see contacts end
  const double r2 = r * r;
  // Whether the box [lo, hi] lies within r/2 of a committed contact point.
  auto near_committed = [&](const Vec3& lo, const Vec3& hi) {
    for (int b = 0; b < n_before; ++b) {
      if (box_distance2({lo, hi}, before[b].point) < 0.25 * r2) return true;
    }
    return false;
  };
  constexpr int kMaxCandidates = 32;
  CandidateSlot slots[kMaxCandidates];
  Candidate* const candidates = &slots[0].c;
  static_assert(sizeof(CandidateSlot) == sizeof(Candidate));
  int n_candidates = 0;
  for (std::uint32_t k = near_.offsets[e]; k < near_.offsets[e + 1]; ++k) {
    const std::int32_t f = near_.faces[k];
    const FaceGeometry& face = face_geometry_[f];
    // Cheap rejection: the face's bounding box is farther than the search radius, so the face is too. For
    // the walls of a box cavity, axis-aligned up to the deformation, the box is nearly the face itself.
    double d2 = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double d = std::max({face.lo[c] - xp[c], xp[c] - face.hi[c], 0.0});
      d2 += d * d;
    }
    if (d2 >= search * search) continue;
    // Only two kinds of candidates can become contacts: those within r (or, the centre pushed through the
    // face, behind it), and those continuing a committed contact, whose point lies within r/2 of the
    // committed one. Any other is dropped here, before the projection where its box tells (the box's
    // distance bounds the face's; "in front" by the plane through the face's centre, which decides alike
    // wherever the face is nearer than r to that plane), else after it.
    if (d2 > r2 && dot(xp - face.patch.centre, face.normal) >= 0.0 && !near_committed(face.lo, face.hi))
      continue;
    const QuadProjection q = project_on_quad(face.corners, face.patch, xp);
    if (q.distance2 >= search * search) continue;
    if (q.distance2 > r2 && !behind_face(face.patch, q, xp) && !near_committed(q.point, q.point)) continue;
    Candidate cand{f, q};
    if (n_candidates < kMaxCandidates) {
      candidates[n_candidates++] = cand;
    } else {  // keep the closest
      auto far =
          std::max_element(candidates, candidates + n_candidates, [](const Candidate& a, const Candidate& b) {
            return a.projection.distance2 < b.projection.distance2;
          });
      if (cand.projection.distance2 < far->projection.distance2) *far = cand;
    }
  }
  // Closest first; ties broken by face index so that the result does not depend on the candidates' order.
  std::sort(candidates, candidates + n_candidates, [](const Candidate& a, const Candidate& b) {
    return a.projection.distance2 != b.projection.distance2 ? a.projection.distance2 < b.projection.distance2
                                                            : a.face < b.face;
  });
  int kept[kMaxFaceContacts];
  int n_kept = 0;
  const double tiny2 = 1e-18 * r * r;
  for (int k = 0; k < n_candidates && n_kept < kMaxFaceContacts; ++k) {
    bool duplicate = false;
    for (int m = 0; m < n_kept; ++m) {
      const QuadProjection& o = candidates[kept[m]].projection;
      const double circle2 = std::max(reach * reach - o.distance2, tiny2);
      if (norm2(candidates[k].projection.point - o.point) < circle2) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) kept[n_kept++] = k;
  }

  // Evaluate; each kept contact continues the nearest committed contact within r/2.
  bool matched[kMaxFaceContacts] = {false, false, false, false};
  const double dt = params_.dt;
  const bool ledger = history_dt > 0.0;
  const Vec3 v = particles.velocity[i], w = particles.angular_velocity[i];
  const double damping = normal_damping(law, particles.mass[i]);
  int n_after = 0;
  Vec3 force, torque;
  dem::ContactDissipation dissipated;
  double wall_work = 0.0;
  for (int m = 0; m < n_kept; ++m) {
    const Candidate& cand = candidates[kept[m]];
    const QuadProjection& q = cand.projection;
    int match = -1;
    double best = 0.25 * r * r;
    for (int b = 0; b < n_before; ++b) {
      const double d2 = norm2(before[b].point - q.point);
      if (!matched[b] && d2 < best) best = d2, match = b;
    }
    const bool active_before = match >= 0 && before[match].history.active();
    const auto& nodes = surface_.faces[cand.face];
    const std::array<Vec3, 4>& corners = face_geometry_[cand.face].corners;
    const double d = std::sqrt(q.distance2);
    const bool behind = behind_face(face_geometry_[cand.face].patch, q, xp);
    dem::ContactGeometry geo;
    geo.gap = behind ? -d - r : d - r;
    if (geo.gap > 0.0 && !active_before) continue;  // neither touching nor held by adhesion
    if (behind || d == 0.0) {
      geo.normal = -quad_normal(corners, q.xi, q.eta);  // the centre is behind the face: push it back out
    } else {
      geo.normal = (1.0 / d) * (q.point - xp);
    }
    if (match >= 0) matched[match] = true;
    FaceContact& contact = after[n_after];
    contact.history = match >= 0 ? before[match].history : dem::ContactHistory{};
    contact.rolling = match >= 0 ? before[match].rolling : dem::RollingHistory{};
    if (!active_before) contact.history = dem::ContactHistory{}, contact.rolling = dem::RollingHistory{};
    const auto shape = quad_shape(q.xi, q.eta);
    Vec3 wall_step;
    for (int a = 0; a < 4; ++a) wall_step += shape[a] * step[nodes[a]];
    geo.lever_i = r + 0.5 * geo.gap;
    geo.lever_j = 0.5 * geo.gap;
    geo.relative_velocity = v + cross(w, geo.lever_i * geo.normal) - (1.0 / dt) * wall_step;
    geo.relative_spin = w;
    geo.damping = damping;
    geo.effective_radius = r;
    dem::ContactResult result;
    if (ledger) {
      const double gap_before =
          active_before ? contact.history.gap : geo.gap + dot(dt * v - wall_step, geo.normal);
      const Vec3 f_before = force_before_step(contact.history, geo.normal, gap_before, law, r);
      result = dem::evaluate_contact<kAdhesion, kRolling, true>(geo, law, contact.history, &contact.rolling,
                                                                gap_before, history_dt);
      dissipated.normal += result.dissipated.normal;
      dissipated.friction += result.dissipated.friction;
      dissipated.rolling += result.dissipated.rolling;
      dissipated.adhesion += result.dissipated.adhesion;
      wall_work += dot(0.5 * (f_before + result.force_on_i), wall_step);
    } else {
      result = dem::evaluate_contact<kAdhesion, kRolling, false>(geo, law, contact.history, &contact.rolling,
                                                                 geo.gap, 0.0);
    }
    force += result.force_on_i;
    torque += result.torque_on_i;
    if (!contact.history.active()) continue;  // the contact ended this step: its history is erased
    contact.point = q.point;
    contact.face = cand.face;
    contact.xi = q.xi;
    contact.eta = q.eta;
    contact.force_on_face = -result.force_on_i;
    ++n_after;
  }
  particle_force_[i] = force;
  particle_torque_[i] = torque;
  entry_dissipated_[e] = dissipated;
  entry_wall_work_[e] = wall_work;
  if (n_after == 0 && n_before == 0) return;
  trial_count_[e] = static_cast<std::uint8_t>(n_after);
  trial_written_[e] = 1;
}

void FaceContactField::evaluate(const dem::ParticleStore& particles, std::span<const Vec3> node_position,
                                std::span<const Vec3> node_step, double history_dt,
                                std::int64_t particle_epoch) {
  PDAMP_REQUIRE(node_position.size() == surface_.n_nodes() && node_step.size() == surface_.n_nodes(),
                "coupling: {} interface node positions for {} nodes", node_position.size(),
                surface_.n_nodes());
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  auto t0 = Clock::now();
  prepare_slots(particles);
  if (list_is_stale(particles, node_position, particle_epoch))
    build_near_wall_list(particles, node_position, particle_epoch);
  timings_.list_seconds += since(t0);
  t0 = Clock::now();
  // Each face's data at these positions, once per evaluation rather than once per particle.
  const std::size_t n_faces = surface_.faces.size();
  face_geometry_.resize(n_faces);
  for (std::size_t f = 0; f < n_faces; ++f) {
    const auto& nodes = surface_.faces[f];
    FaceGeometry& face = face_geometry_[f];
    face.corners = {node_position[nodes[0]], node_position[nodes[1]], node_position[nodes[2]],
                    node_position[nodes[3]]};
    face.patch = quad_patch(face.corners);
    face.normal = cross(face.patch.e_xi, face.patch.e_eta);
    face.lo = face.hi = face.corners[0];
    for (int a = 1; a < 4; ++a)
      for (int c = 0; c < 3; ++c)
        face.lo[c] = std::min(face.lo[c], face.corners[a][c]),
        face.hi[c] = std::max(face.hi[c], face.corners[a][c]);
  }
  timings_.geometry_seconds += since(t0);
  t0 = Clock::now();
  const auto n_entries = static_cast<std::uint32_t>(near_.particle.size());
  const bool adhesion = params_.law.has_adhesion(), rolling = params_.law.has_rolling();
#pragma omp parallel for schedule(dynamic, 64) num_threads(params_.n_threads)
  for (std::uint32_t e = 0; e < n_entries; ++e) {
    if (adhesion && rolling)
      evaluate_entry<true, true>(particles, e, node_position, node_step, history_dt);
    else if (adhesion)
      evaluate_entry<true, false>(particles, e, node_position, node_step, history_dt);
    else if (rolling)
      evaluate_entry<false, true>(particles, e, node_position, node_step, history_dt);
    else
      evaluate_entry<false, false>(particles, e, node_position, node_step, history_dt);
  }
  timings_.contact_seconds += since(t0);
  t0 = Clock::now();
  // Reductions in particle order (the entries are): the same sums whatever the thread count.
  std::fill(node_force_.begin(), node_force_.end(), Vec3{});
  dissipated_ = dem::ContactDissipation{};
  wall_work_ = 0.0;
  for (std::uint32_t e = 0; e < n_entries; ++e) {
    if (!trial_written_[e]) continue;
    const dem::ContactDissipation& d = entry_dissipated_[e];
    dissipated_.normal += d.normal;
    dissipated_.friction += d.friction;
    dissipated_.rolling += d.rolling;
    dissipated_.adhesion += d.adhesion;
    wall_work_ += entry_wall_work_[e];
    for (int k = 0; k < trial_count_[e]; ++k) {
      const FaceContact& contact = trial_[e * kMaxFaceContacts + k];
      const auto shape = quad_shape(contact.xi, contact.eta);
      const auto& nodes = surface_.faces[contact.face];
      for (int a = 0; a < 4; ++a) node_force_[nodes[a]] += shape[a] * contact.force_on_face;
    }
  }
  timings_.reduction_seconds += since(t0);
}

void FaceContactField::commit() {
  const std::size_t n = committed_count_.size();
#pragma omp parallel for schedule(static) num_threads(params_.n_threads)
  for (std::size_t e = 0; e < n; ++e) {
    if (!trial_written_[e]) continue;
    const int count = trial_count_[e];
    for (int k = 0; k < count; ++k) committed_[e * kMaxFaceContacts + k] = trial_[e * kMaxFaceContacts + k];
    committed_count_[e] = static_cast<std::uint8_t>(count);
    trial_written_[e] = 0;
  }
}

std::vector<ParticleFaceContacts> FaceContactField::committed_contacts(
    const dem::ParticleStore& particles) const {
  std::vector<ParticleFaceContacts> records;
  if (slot_ids_.empty()) return records;
  for (dem::Index i = 0; i < particles.size(); ++i) {
    const std::span<const FaceContact> contacts = contacts_of(particles, i);
    if (contacts.empty()) continue;
    ParticleFaceContacts r;
    r.id = particles.id[i];
    r.position = particles.position[i];
    r.count = static_cast<std::uint8_t>(contacts.size());
    std::copy(contacts.begin(), contacts.end(), r.contacts.begin());
    records.push_back(r);
  }
  return records;
}

void FaceContactField::replace_particles(const dem::ParticleStore& particles,
                                         std::span<const std::uint8_t> excluded,
                                         std::span<const ParticleFaceContacts> contacts) {
  PDAMP_REQUIRE(excluded.empty() || excluded.size() == particles.size(),
                "coupling: {} exclusion flags for {} particles", excluded.size(), particles.size());
  excluded_.assign(excluded.begin(), excluded.end());
  slot_ids_.clear();
  id_to_slot_.clear();
  slot_entry_.clear();
  prepare_slots(particles);
  // The contacts as entries of a list without candidates: the next evaluation's list build carries them over.
  const dem::Index n = particles.size();
  std::vector<dem::Index> index_of_slot(slot_ids_.size(), 0);
  for (dem::Index i = 0; i < n; ++i) index_of_slot[slot_of(particles.id[i])] = i;
  near_ = NearWallList{};
  committed_.assign(contacts.size() * kMaxFaceContacts, FaceContact{});
  committed_count_.assign(contacts.size(), 0);
  for (std::size_t e = 0; e < contacts.size(); ++e) {
    const ParticleFaceContacts& r = contacts[e];
    const std::uint32_t slot = slot_of(r.id);
    PDAMP_REQUIRE(slot != UINT32_MAX, "coupling: face contacts of particle {}, which is not here", r.id);
    slot_entry_[slot] = static_cast<std::uint32_t>(e);
    near_.particle.push_back(index_of_slot[slot]);
    near_.slot.push_back(slot);
    near_.offsets.push_back(0);
    committed_count_[e] = r.count;
    std::copy_n(r.contacts.begin(), r.count, committed_.begin() + e * kMaxFaceContacts);
  }
  trial_.assign(committed_.size(), FaceContact{});
  trial_count_.assign(contacts.size(), 0);
  trial_written_.assign(contacts.size(), 0);
  particle_force_.assign(n, Vec3{});
  particle_torque_.assign(n, Vec3{});
  entry_dissipated_.assign(contacts.size(), dem::ContactDissipation{});
  entry_wall_work_.assign(contacts.size(), 0.0);
  list_epoch_ = -1;
  list_n_particles_ = n;
}

std::span<const FaceContact> FaceContactField::contacts_of(const dem::ParticleStore& particles,
                                                           dem::Index i) const {
  if (slot_ids_.empty()) return {};
  const std::uint32_t s = slot_of(particles.id[i]);
  if (s == UINT32_MAX || slot_entry_[s] == UINT32_MAX) return {};
  const std::uint32_t e = slot_entry_[s];
  return {committed_.data() + e * kMaxFaceContacts, committed_count_[e]};
}

dem::ContactEnergy FaceContactField::committed_energy(const dem::ParticleStore& particles) const {
  dem::ContactEnergy total;
  const bool rolling = params_.law.has_rolling();
  for (dem::Index i = 0; i < particles.size(); ++i) {
    for (const FaceContact& c : contacts_of(particles, i)) {
      const dem::ContactEnergy e = dem::contact_energy(c.history.gap, particles.radius[i], params_.law,
                                                       c.history, rolling ? &c.rolling : nullptr);
      total.normal_spring += e.normal_spring;
      total.tangential_spring += e.tangential_spring;
      total.rolling_spring += e.rolling_spring;
      total.adhesion += e.adhesion;
    }
  }
  return total;
}

std::vector<int> FaceContactField::contact_counts(const dem::ParticleStore& particles) const {
  std::vector<int> counts(particles.size(), 0);
  for (dem::Index i = 0; i < particles.size(); ++i)
    for (const FaceContact& c : contacts_of(particles, i)) counts[i] += c.history.gap <= 0.0 ? 1 : 0;
  return counts;
}

std::size_t FaceContactField::n_touching() const {
  std::size_t count = 0;
  for (std::size_t s = 0; s < committed_count_.size(); ++s)
    for (int k = 0; k < committed_count_[s]; ++k)
      count += committed_[s * kMaxFaceContacts + k].history.gap <= 0.0;
  return count;
}

double FaceContactField::max_overlap() const {
  double overlap = 0.0;
  for (std::size_t s = 0; s < committed_count_.size(); ++s)
    for (int k = 0; k < committed_count_[s]; ++k)
      overlap = std::max(overlap, -committed_[s * kMaxFaceContacts + k].history.gap);
  return overlap;
}

}  // namespace pdamp::coupling
