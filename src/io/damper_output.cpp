#include "io/damper_output.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "io/dem_output.hpp"
#include "io/structure_output.hpp"

namespace pdamp::io {

const std::vector<std::string>& damper_energy_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c;
    for (const std::string& name : energy_columns()) c.push_back("powder_" + name);
    for (const char* name :
         {"structure_kinetic", "structure_strain", "structure_external_work", "interface_work_on_structure",
          "interface_work_on_particles", "structure_numerical_dissipation", "total_closure"})
      c.push_back(name);
    return c;
  }();
  return columns;
}

DamperOutput::DamperOutput(const std::string& directory, ProgressLine* progress, bool resume, int rank,
                           int n_ranks)
    : directory_(directory),
      progress_(progress),
      rank_(rank),
      n_ranks_(n_ranks),
      pvd_((std::filesystem::path(directory) / "damper.pvd").string()) {
  if (resume || rank_ != 0) return;
  const std::filesystem::path dir(directory);
  monitor_ = std::make_unique<CsvWriter>((dir / "monitor.csv").string(),
                                         std::vector<std::string>{"t", "ux", "uy", "uz"});
  coupling_ = std::make_unique<CsvWriter>(
      (dir / "coupling.csv").string(),
      std::vector<std::string>{"t", "iterations", "criterion", "newton_iterations"});
  std::vector<std::string> columns = {"t"};
  for (const std::string& c : damper_energy_columns()) columns.push_back(c);
  energy_ = std::make_unique<CsvWriter>((dir / "energy.csv").string(), columns);
}

void DamperOutput::on_step(const scenario::DamperView& view) {
  if (rank_ != 0) return;
  const fem::StructureState& s = view.structure_state();
  const Vec3 u = s.node_displacement(view.monitor_node());
  monitor_->row({s.time, u.x, u.y, u.z});
  const coupling::CouplingStepReport& r = view.report();
  coupling_->row(
      {s.time, static_cast<double>(r.iterations), r.criterion, static_cast<double>(r.structural_iterations)});
}

void DamperOutput::on_series(const scenario::DamperView& view) {
  if (rank_ != 0) return;
  const fem::StructureState& s = view.structure_state();
  const dem::EnergyLedger powder = view.powder_energy();
  std::vector<double> row = energy_row(s.time, powder);
  const coupling::InterfaceEnergy w = view.interface_energy();
  const double numerical = s.external_work - s.kinetic_energy - s.strain_energy;
  // The coupled balance (initial + work of the loads) - (powder and structure energies + powder dissipation +
  // numerical dissipation): the powder's closure less the mismatch of the interface work seen from the two
  // sides (the structure's own balance holds by the definition of its numerical dissipation).
  const double total_closure = powder.closure() - (w.work_on_particles + w.work_on_structure);
  for (double v : {s.kinetic_energy, s.strain_energy, s.external_work, w.work_on_structure,
                   w.work_on_particles, numerical, total_closure})
    row.push_back(v);
  energy_->row(row);
}

void DamperOutput::on_snapshot(const scenario::DamperView& view, int index) {
  const std::filesystem::path dir(directory_);
  const std::string particles =
      write_particle_snapshot(directory_, index, rank_, n_ranks_, view.particles(), view.contact_counts());
  if (particles.empty()) return;  // another rank's piece; rank 0 writes the rest
  const std::string mesh = fmt::format("mesh_{:05d}.vtu", index);
  const fem::StructureState& s = view.structure_state();
  write_mesh_vtu((dir / mesh).string(), view.mesh(), s.displacement, s.velocity);
  pvd_.add(s.time, particles, 0);
  pvd_.add(s.time, mesh, 1);
  pvd_.write();
}

void DamperOutput::save_output(ArchiveWriter& a) const {
  a("output.monitor_bytes", monitor_->length()), a("output.coupling_bytes", coupling_->length());
  a("output.energy_bytes", energy_->length());
  pvd_.save(a, "output.pvd");
}

void DamperOutput::resume_output(ArchiveReader& a) {
  std::uint64_t monitor = 0, coupling = 0, energy = 0;
  a("output.monitor_bytes", monitor), a("output.coupling_bytes", coupling), a("output.energy_bytes", energy);
  pvd_.load(a, "output.pvd");
  const std::filesystem::path dir(directory_);
  monitor_ = std::make_unique<CsvWriter>((dir / "monitor.csv").string(), 4, monitor);
  coupling_ = std::make_unique<CsvWriter>((dir / "coupling.csv").string(), 4, coupling);
  energy_ =
      std::make_unique<CsvWriter>((dir / "energy.csv").string(), 1 + damper_energy_columns().size(), energy);
}

void DamperOutput::on_progress(const scenario::Progress& progress) {
  if (progress_) progress_->update(progress);
}

}  // namespace pdamp::io
