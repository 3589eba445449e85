#include "io/dem_output.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "core/error.hpp"
#include "dem/dem_system.hpp"

namespace pdamp::io {

const std::vector<std::string>& energy_columns() {
  static const std::vector<std::string> columns = {"kinetic_translational",
                                                   "kinetic_rotational",
                                                   "gravitational",
                                                   "normal_spring",
                                                   "tangential_spring",
                                                   "rolling_spring",
                                                   "adhesion",
                                                   "wall_work",
                                                   "dissipated_normal",
                                                   "dissipated_friction",
                                                   "dissipated_rolling",
                                                   "dissipated_adhesion",
                                                   "closure"};
  return columns;
}

std::vector<double> energy_row(double t, const dem::EnergyLedger& e) {
  return {t,
          e.kinetic_translational,
          e.kinetic_rotational,
          e.gravitational,
          e.normal_spring,
          e.tangential_spring,
          e.rolling_spring,
          e.adhesion,
          e.wall_work,
          e.dissipated_normal,
          e.dissipated_friction,
          e.dissipated_rolling,
          e.dissipated_adhesion,
          e.closure()};
}

DemOutput::DemOutput(const std::string& directory, std::vector<std::uint64_t> traced_ids,
                     ProgressLine* progress, int rank, int n_ranks)
    : directory_(directory),
      rank_(rank),
      n_ranks_(n_ranks),
      traced_ids_(std::move(traced_ids)),
      progress_(progress),
      pvd_((std::filesystem::path(directory) / "particles.pvd").string()) {}

void DemOutput::on_series(const scenario::PowderView& system) {
  const std::filesystem::path dir(directory_);
  const double t = system.time();
  if (!energy_) {
    std::vector<std::string> columns = {"t"};
    for (const std::string& c : energy_columns()) columns.push_back(c);
    energy_ = std::make_unique<CsvWriter>((dir / "energy.csv").string(), columns);
    columns = {"t"};
    for (const dem::PlaneWall& w : system.walls()) {
      for (const char* c : {"fx", "fy", "fz", "dx", "dy", "dz"}) columns.push_back(w.name + "_" + c);
    }
    walls_ = std::make_unique<CsvWriter>((dir / "walls.csv").string(), columns);
    if (!traced_ids_.empty()) {
      for (std::uint64_t id : traced_ids_) {
        PDAMP_REQUIRE(system.index_of(id) < system.particles().size(), "trace: particle id {} does not exist",
                      id);
      }
      traced_index_.assign(traced_ids_.size(), 0);
      trajectories_ = std::make_unique<CsvWriter>(
          (dir / "trajectories.csv").string(),
          std::vector<std::string>{"t", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"});
    }
  }
  energy_->row(energy_row(t, system.energy()));
  std::vector<double> wall_row = {t};
  for (std::size_t k = 0; k < system.walls().size(); ++k) {
    const Vec3 f = system.wall_force(k);
    const Vec3 d = system.walls()[k].motion.displacement(t);
    for (double v : {f.x, f.y, f.z, d.x, d.y, d.z}) wall_row.push_back(v);
  }
  walls_->row(wall_row);
  if (trajectories_) {
    const auto& p = system.particles();
    for (std::size_t k = 0; k < traced_index_.size(); ++k) {
      // The engine sorts its particles at list builds: look the particle up again when it has moved.
      if (traced_index_[k] >= p.size() || p.id[traced_index_[k]] != traced_ids_[k])
        traced_index_[k] = system.index_of(traced_ids_[k]);
      const std::uint32_t i = traced_index_[k];
      const Vec3 x = p.position[i], v = p.velocity[i], w = p.angular_velocity[i];
      trajectories_->row(
          {t, static_cast<double>(traced_ids_[k]), x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z});
    }
  }
}

void write_particle_vtu(const std::string& path, const scenario::PowderView& powder) {
  write_particle_vtu(path, powder.particles(), powder.contact_counts());
}

namespace {

/// The point arrays of a particle snapshot: radius, velocity, angular velocity, contact count, id.
std::vector<VtuField> particle_fields(const dem::ParticleStore& p, const std::vector<int>& counts) {
  const std::size_t n = p.size();
  VtuField radius{"radius", 1, p.radius};
  VtuField velocity{"velocity", 3, {}}, spin{"angular_velocity", 3, {}}, contacts{"contact_count", 1, {}},
      id{"id", 1, {}};
  velocity.values.reserve(3 * n);
  spin.values.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      velocity.values.push_back(p.velocity[i][k]);
      spin.values.push_back(p.angular_velocity[i][k]);
    }
    id.values.push_back(static_cast<double>(p.id[i]));
  }
  for (int c : counts) contacts.values.push_back(c);
  return {radius, velocity, spin, contacts, id};
}

}  // namespace

void write_particle_vtu(const std::string& path, const dem::ParticleStore& p,
                        const std::vector<int>& counts) {
  write_vtu(path, p.position, {}, particle_fields(p, counts));
}

std::string write_particle_pieces(const std::string& stem, int rank, int n_ranks,
                                  const dem::ParticleStore& particles,
                                  const std::vector<int>& contact_counts) {
  const std::filesystem::path base(stem);
  const std::string name = base.filename().string();
  if (n_ranks == 1) {
    write_particle_vtu(stem + ".vtu", particles, contact_counts);
    return name + ".vtu";
  }
  write_particle_vtu(fmt::format("{}_r{}.vtu", stem, rank), particles, contact_counts);
  if (rank != 0) return {};
  std::vector<std::string> pieces;
  for (int r = 0; r < n_ranks; ++r) pieces.push_back(fmt::format("{}_r{}.vtu", name, r));
  write_pvtu(stem + ".pvtu", particle_fields(dem::ParticleStore{}, {}), pieces);
  return name + ".pvtu";
}

std::string write_particle_snapshot(const std::string& directory, int index, int rank, int n_ranks,
                                    const dem::ParticleStore& particles,
                                    const std::vector<int>& contact_counts) {
  return write_particle_pieces(
      (std::filesystem::path(directory) / fmt::format("particles_{:05d}", index)).string(), rank, n_ranks,
      particles, contact_counts);
}

void DemOutput::on_snapshot(const scenario::PowderView& system, int index) {
  const std::string name = write_particle_snapshot(directory_, index, rank_, n_ranks_, system.particles(),
                                                   system.contact_counts());
  if (name.empty()) return;
  pvd_.add(system.time(), name);
  pvd_.write();
}

void DemOutput::save_output(ArchiveWriter& a) const {
  PDAMP_REQUIRE(energy_ && walls_, "dem output: a checkpoint before the first series row");
  a("output.energy_bytes", energy_->length()), a("output.walls_bytes", walls_->length());
  const std::uint64_t trajectories = trajectories_ ? trajectories_->length() : 0;
  a("output.trajectories_bytes", trajectories);
  a("output.walls_columns", walls_->n_columns());
  pvd_.save(a, "output.pvd");
}

void DemOutput::resume_output(ArchiveReader& a) {
  std::uint64_t energy = 0, walls = 0, trajectories = 0;
  std::size_t wall_columns = 0;
  a("output.energy_bytes", energy), a("output.walls_bytes", walls),
      a("output.trajectories_bytes", trajectories);
  a("output.walls_columns", wall_columns);
  pvd_.load(a, "output.pvd");
  const std::filesystem::path dir(directory_);
  energy_ = std::make_unique<CsvWriter>((dir / "energy.csv").string(), 1 + energy_columns().size(), energy);
  walls_ = std::make_unique<CsvWriter>((dir / "walls.csv").string(), wall_columns, walls);
  if (!traced_ids_.empty()) {
    traced_index_.assign(traced_ids_.size(), 0);
    trajectories_ = std::make_unique<CsvWriter>((dir / "trajectories.csv").string(), 11, trajectories);
  }
}

void DemOutput::on_progress(const scenario::Progress& progress) {
  if (progress_) progress_->update(progress);
}

}  // namespace pdamp::io
