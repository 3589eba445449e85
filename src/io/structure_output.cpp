#include "io/structure_output.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"

namespace pdamp::io {
namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void write_mesh_vtu(const std::string& path, const fem::Mesh& mesh, const std::vector<double>& displacement,
                    const std::vector<double>& velocity) {
  VtuCells cells;
  for (const auto& hex : mesh.hexes) {
    for (std::int32_t node : hex) cells.connectivity.push_back(node);
    cells.offsets.push_back(static_cast<std::int64_t>(cells.connectivity.size()));
    cells.types.push_back(12);
  }
  write_vtu(path, mesh.nodes, cells,
            {VtuField{"displacement", 3, displacement}, VtuField{"velocity", 3, velocity}});
}

StructureOutput::StructureOutput(const std::string& directory, std::int32_t monitor_node,
                                 std::int64_t snapshot_every, std::int64_t n_steps, ProgressLine* progress,
                                 bool resume)
    : directory_(directory),
      monitor_(monitor_node),
      snapshot_every_(snapshot_every),
      n_steps_(n_steps),
      progress_(progress),
      pvd_((std::filesystem::path(directory) / "mesh.pvd").string()),
      start_seconds_(now_seconds()) {
  if (resume) return;
  const std::filesystem::path dir(directory);
  monitor_csv_ = std::make_unique<CsvWriter>((dir / "monitor.csv").string(),
                                             std::vector<std::string>{"t", "ux", "uy", "uz"});
  energy_csv_ = std::make_unique<CsvWriter>(
      (dir / "energy.csv").string(),
      std::vector<std::string>{"t", "kinetic", "strain", "external_work", "numerical_dissipation"});
}

void StructureOutput::operator()(const fem::StepView& view) {
  const fem::StructureState& s = view.state;
  const Vec3 u = view.displacement(monitor_);
  monitor_csv_->row({s.time, u.x, u.y, u.z});
  energy_csv_->row({s.time, s.kinetic_energy, s.strain_energy, s.external_work,
                    s.external_work - s.kinetic_energy - s.strain_energy});
  // A state that is no longer finite ends the run at this step, with its snapshot (docs/reliability.md).
  const std::string bad = s.first_non_finite();
  const bool finite = bad.empty();
  if (s.step % snapshot_every_ == 0 || s.step == n_steps_ || !finite) {
    const std::string name = fmt::format("mesh_{:05d}.vtu", snapshot_++);
    write_mesh_vtu((std::filesystem::path(directory_) / name).string(), view.model.mesh(), s.displacement,
                   s.velocity);
    pvd_.add(s.time, name);
    pvd_.write();
  }
  if (!finite) {
    throw Error(
        fmt::format("the state is not finite at step {} (t = {:.6g} s): {}; snapshot {} holds the state",
                    s.step, s.time, bad, snapshot_ - 1));
  }
  if (progress_ && (s.step % 50 == 0 || s.step == n_steps_)) {
    progress_->update({s.step, n_steps_, s.time, now_seconds() - start_seconds_, 0.0, 0.0, steps_before_});
  }
}

void StructureOutput::save_output(ArchiveWriter& a) const {
  a("output.monitor_bytes", monitor_csv_->length()), a("output.energy_bytes", energy_csv_->length());
  a("output.snapshot", snapshot_);
  pvd_.save(a, "output.pvd");
}

void StructureOutput::resume_output(ArchiveReader& a) {
  std::uint64_t monitor = 0, energy = 0;
  a("output.monitor_bytes", monitor), a("output.energy_bytes", energy), a("output.snapshot", snapshot_);
  pvd_.load(a, "output.pvd");
  const std::filesystem::path dir(directory_);
  monitor_csv_ = std::make_unique<CsvWriter>((dir / "monitor.csv").string(), 4, monitor);
  energy_csv_ = std::make_unique<CsvWriter>((dir / "energy.csv").string(), 5, energy);
}

void StructureOutput::set_steps_before(std::int64_t steps) {
  steps_before_ = steps;
}

}  // namespace pdamp::io
