#pragma once
// Contacts between particles and the structure's cavity faces (docs/model.md section 4): bilinear quads in
// their current configuration, found through a grid over the faces, the closest point by projection on each
// candidate, duplicates at edges and corners removed, and the powder's contact law (walls: r_j = 0,
// m_eff = m_i, r_eff = r_i, as for plane walls) evaluated with the wall's velocity interpolated at the
// contact point. The force on the particle is returned per particle; the opposite force is distributed to the
// face's nodes with the shape functions, f_j += N_j(xi) f.
//
// Iterations and histories: evaluate() always starts from the committed contact histories and writes trial
// histories beside them, so it can be called any number of times within a step (every coupling iteration)
// without advancing anything; commit() accepts the last evaluation. Histories belong to the particle (by id),
// not to a face: a contact is recognised at the next step by its position (the closest committed contact
// point within half the particle's radius), so a particle sliding onto a neighbouring face keeps its
// tangential history.
//
// Near-wall list: only about a tenth of a filled cavity's particles lie near a wall. At each build of the
// engine's neighbour list (the particle order changes, and every particle then moves less than the skin / 2
// until the next) and whenever a node has moved margin / 2, the field lists the particles that can reach a
// face before the next build, each with its candidate faces: those whose box, grown by the particle's search
// radius plus the motion still allowed to particle and nodes, holds the particle. Every evaluation in between
// visits only these entries and their candidates, with the faces' data computed once per evaluation; the
// results equal a search of every face for every particle (the reference path, a list rebuilt at each call).
//
// Candidates: the faces within r of the particle (or, its centre pushed through one, behind it), and those
// whose closest point lies within r/2 of one of its committed contacts (which they may continue or end);
// faces that can be neither are dropped before the de-duplication.
//
// De-duplication: the candidates of one particle are taken in order of distance; a candidate is dropped when
// its point lies inside the contact circle of one already kept, the circle where the particle's interaction
// sphere (radius r + adhesion distance) cuts the kept contact's tangent plane. At an edge or a corner of a
// flat or nearly flat wall every neighbouring face then yields the same contact once; a particle in a
// concave corner keeps one contact per wall, whose points lie far apart. At most kMaxFaceContacts per
// particle (a particle in a box corner touches three walls).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"
#include "coupling/quad_projection.hpp"
#include "dem/contact_law.hpp"
#include "dem/particles.hpp"
#include "fem/mesh.hpp"

namespace pdamp::coupling {

/// The coupling interface: quad faces over a compact numbering of their nodes.
struct InterfaceSurface {
  std::vector<std::int32_t> nodes;                 ///< mesh node of each interface node
  std::vector<std::array<std::int32_t, 4>> faces;  ///< interface-node indices, normal into the powder
  std::vector<Vec3> reference;                     ///< reference coordinates of the interface nodes [m]

  std::size_t n_nodes() const { return nodes.size(); }
  std::size_t n_dofs() const { return 3 * nodes.size(); }
};

/// The interface of a face set of the mesh (e.g. "cavity", normals into the cavity).
InterfaceSurface make_interface(const fem::Mesh& mesh, const std::vector<fem::Quad4Face>& faces);

inline constexpr int kMaxFaceContacts = 4;

/// Where the time of FaceContactField::evaluate goes, accumulated [s].
struct FaceContactTimings {
  double list_seconds = 0.0;       ///< near-wall list builds (with the face grid)
  double geometry_seconds = 0.0;   ///< the faces' data at the current node positions
  double contact_seconds = 0.0;    ///< projections and contact laws of the near-wall particles
  double reduction_seconds = 0.0;  ///< node forces and energies, in particle order
};

/// One particle-face contact as kept between steps.
struct FaceContact {
  Vec3 point;  ///< contact point on the face (closest point) at the last evaluation [m]
  dem::ContactHistory history;
  dem::RollingHistory rolling;
  std::int32_t face = -1;
  double xi = 0.0, eta = 0.0;
  Vec3 force_on_face;  ///< force the particle exerts on the face at the last evaluation [N]
};

/// The committed face contacts of one particle, as they travel with it to another rank
/// (FaceContactField::committed_contacts, replace_particles).
struct ParticleFaceContacts {
  std::uint64_t id = 0;
  Vec3 position;  ///< the particle's centre when the contacts were taken [m]
  std::uint8_t count = 0;
  std::array<FaceContact, kMaxFaceContacts> contacts{};
};

struct FaceContactParams {
  dem::ContactLaw law;  ///< the powder's law (wall friction may differ: law.friction)
  double dt = 0.0;      ///< s
  double margin = 0.0;  ///< grid margin [m]: the grid is rebuilt when a node moved margin/2 since
  int n_threads = 1;
};

class FaceContactField {
 public:
  FaceContactField(InterfaceSurface surface, const FaceContactParams& params);

  /// Evaluates every particle-face contact: particles at their current positions with their current (during
  /// a step: half-step) velocities, faces at node_position, having moved by node_step over the step (the
  /// wall velocity is node_step/dt, matching the particles' half-step velocities). history_dt = dt advances
  /// the trial histories by one step from the committed ones; 0 evaluates the initial state (no advance, no
  /// energy booked).
  ///
  /// `particle_epoch` names the particle order and promises that since the epoch began no particle has
  /// moved more than params.margin / 2 (the DEM engine's neighbour-list builds: DemSystem::n_list_builds()).
  /// Within one epoch the near-wall list is kept: only the particles that can reach a face by the epoch's end
  /// are visited, each against its own candidate faces. A negative epoch (the default) promises nothing and
  /// rebuilds the list at every call: the reference path, which the kept list must reproduce bit for bit.
  void evaluate(const dem::ParticleStore& particles, std::span<const Vec3> node_position,
                std::span<const Vec3> node_step, double history_dt, std::int64_t particle_epoch = -1);
  /// Accepts the last evaluation's histories.
  void commit();

  /// Every particle's committed contacts (particles with none are left out), with its position in
  /// `particles`, the store of the last evaluation.
  std::vector<ParticleFaceContacts> committed_contacts(const dem::ParticleStore& particles) const;
  /// Starts over on another particle set (a decomposed powder's engine after a redistribution): new slots for
  /// `particles`, the committed contacts of `contacts` (ids in `particles`), no others. Particles whose
  /// `excluded` flag is set (ghosts: their owner evaluates them) are never evaluated; empty excludes none.
  /// The next evaluation rebuilds the near-wall list.
  void replace_particles(const dem::ParticleStore& particles, std::span<const std::uint8_t> excluded,
                         std::span<const ParticleFaceContacts> contacts);
  /// Sets the exclusion flags alone (a field read back from an archive, whose flags are the engine's ghosts).
  void restore_excluded(std::span<const std::uint8_t> excluded) {
    excluded_.assign(excluded.begin(), excluded.end());
  }

  /// Results of the last evaluation, per particle index of the store passed in (zero for particles away
  /// from the faces).
  const std::vector<Vec3>& particle_force() const { return particle_force_; }
  const std::vector<Vec3>& particle_torque() const { return particle_torque_; }
  /// The particle indices of the near-wall list, ascending: every particle whose force or torque can be
  /// non-zero.
  std::span<const dem::Index> near_wall_particles() const { return near_.particle; }
  /// Force on each interface node (node-major, 3 per node) from the last evaluation [N].
  const std::vector<Vec3>& node_force() const { return node_force_; }
  /// Dissipated energy and the work the faces' motion did on the particles in the last evaluation [J].
  const dem::ContactDissipation& dissipated() const { return dissipated_; }
  double wall_work() const { return wall_work_; }

  /// Committed state: energy held in the contacts, contact counts, overlaps.
  dem::ContactEnergy committed_energy(const dem::ParticleStore& particles) const;
  /// Touching contacts (g_N <= 0) of each particle index, committed.
  std::vector<int> contact_counts(const dem::ParticleStore& particles) const;
  std::size_t n_touching() const;
  double max_overlap() const;
  /// The committed contacts of the particle with index i in `particles`.
  std::span<const FaceContact> contacts_of(const dem::ParticleStore& particles, dem::Index i) const;

  const InterfaceSurface& surface() const { return surface_; }
  std::int64_t n_grid_builds() const { return n_grid_builds_; }
  /// Near-wall list builds so far, and the candidate faces of the last one.
  std::int64_t n_list_builds() const { return n_list_builds_; }
  std::size_t n_candidates() const { return near_.faces.size(); }
  const FaceContactTimings& timings() const { return timings_; }
  void reset_timings() { timings_ = {}; }
  /// Reads or writes every member that changes while the field runs (core/archive.hpp): the grid, the slots,
  /// the near-wall list and its committed and trial contacts, the last evaluation's results.
  template <class Archive>
  void archive_state(Archive& a) {
    a("faces.grid.lo", grid_.lo), a("faces.grid.cell", grid_.cell), a("faces.grid.dims", grid_.dims);
    a("faces.grid.offsets", grid_.offsets), a("faces.grid.faces", grid_.faces);
    a("faces.face_box", face_box_), a("faces.face_geometry", face_geometry_);
    a("faces.n_grid_builds", n_grid_builds_), a("faces.n_list_builds", n_list_builds_);
    a("faces.id_to_slot", id_to_slot_), a("faces.slot_ids", slot_ids_), a("faces.slot_entry", slot_entry_);
    a("faces.near.particle", near_.particle), a("faces.near.slot", near_.slot);
    a("faces.near.offsets", near_.offsets), a("faces.near.faces", near_.faces);
    a("faces.list_positions", list_positions_), a("faces.list_epoch", list_epoch_);
    a("faces.list_n_particles", list_n_particles_), a("faces.committed", committed_),
        a("faces.trial", trial_);
    a("faces.committed_count", committed_count_), a("faces.trial_count", trial_count_);
    a("faces.trial_written", trial_written_), a("faces.particle_force", particle_force_);
    a("faces.particle_torque", particle_torque_), a("faces.entry_dissipated", entry_dissipated_);
    a("faces.entry_wall_work", entry_wall_work_), a("faces.node_force", node_force_);
    a("faces.dissipated", dissipated_), a("faces.wall_work", wall_work_), a("faces.timings", timings_);
  }

 private:
  struct Grid {
    Vec3 lo;
    double cell = 0.0;
    std::array<std::int64_t, 3> dims{0, 0, 0};
    std::vector<std::uint32_t> offsets, faces;  // CSR cell -> faces
  };
  /// The near-wall list (CSR): entry e is the particle of index particle[e] (slot[e]), which may reach the
  /// faces faces[offsets[e] ...) before the list is stale. Its committed and trial contacts are the blocks
  /// e * kMaxFaceContacts of committed_ and trial_.
  struct NearWallList {
    std::vector<dem::Index> particle;
    std::vector<std::uint32_t> slot;
    std::vector<std::uint32_t> offsets{0};
    std::vector<std::int32_t> faces;
  };
  /// A face at the current node positions, laid out for the projections of every particle near it: its
  /// corners, the bilinear map in monomial form and its bounding box.
  struct FaceGeometry {
    std::array<Vec3, 4> corners;
    QuadPatch patch;
    Vec3 normal;  // at the centre, x_,xi x x_,eta, unnormalised
    Vec3 lo, hi;  // the bounding box: no point of the face is nearer than it
  };

  void build_grid(std::span<const Vec3> node_position, double grow);
  bool list_is_stale(const dem::ParticleStore& particles, std::span<const Vec3> node_position,
                     std::int64_t particle_epoch) const;
  void build_near_wall_list(const dem::ParticleStore& particles, std::span<const Vec3> node_position,
                            std::int64_t particle_epoch);
  std::uint32_t slot_of(std::uint64_t id) const;
  void prepare_slots(const dem::ParticleStore& particles);
  template <bool kAdhesion, bool kRolling>
  void evaluate_entry(const dem::ParticleStore& particles, std::uint32_t e, std::span<const Vec3> x,
                      std::span<const Vec3> step, double history_dt);

  InterfaceSurface surface_;
  FaceContactParams params_;
  double search_radius_max_ = 0.0;  ///< largest r + adhesion distance + r/2 (the candidates' reach)
  Grid grid_;
  std::vector<std::array<Vec3, 2>> face_box_;  // per face, its bounding box at the last grid build
  std::vector<FaceGeometry> face_geometry_;    // per face, at the last evaluation
  std::int64_t n_grid_builds_ = 0, n_list_builds_ = 0;

  std::vector<std::uint8_t> excluded_;  ///< per particle index: never evaluated (replace_particles)

  // Slots: one per particle, by id (stable while the engine reorders its particles).
  std::vector<std::uint32_t> id_to_slot_;
  std::vector<std::uint64_t> slot_ids_;
  std::vector<std::uint32_t> slot_entry_;  // slot -> near-wall entry, UINT32_MAX when away from the faces

  // The near-wall list, the node positions and particle epoch it was built at, and its entries' contacts.
  NearWallList near_;
  std::vector<Vec3> list_positions_;
  std::int64_t list_epoch_ = -1;
  dem::Index list_n_particles_ = 0;
  std::vector<FaceContact> committed_, trial_;  // kMaxFaceContacts per entry
  std::vector<std::uint8_t> committed_count_, trial_count_;
  std::vector<std::uint8_t> trial_written_;

  // Results of the last evaluation: per particle index, and per entry for the ordered reductions.
  std::vector<Vec3> particle_force_, particle_torque_;
  std::vector<dem::ContactDissipation> entry_dissipated_;
  std::vector<double> entry_wall_work_;
  std::vector<Vec3> node_force_;
  dem::ContactDissipation dissipated_;
  double wall_work_ = 0.0;
  FaceContactTimings timings_;
};

}  // namespace pdamp::coupling
