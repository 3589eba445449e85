#pragma once
// Writes what a structure run reports: monitor.csv (t,ux,uy,uz of the monitor node, every step), energy.csv
// (kinetic, strain, external work, and their difference: the numerical dissipation), and mesh_NNNNN.vtu
// snapshots with the displacement and velocity fields, collected in mesh.pvd.
#include <memory>
#include <string>

#include "fem/runner.hpp"
#include "io/csv.hpp"
#include "io/progress.hpp"
#include "io/vtu.hpp"

namespace pdamp::io {

class StructureOutput {
 public:
  StructureOutput(const std::string& directory, std::int32_t monitor_node, std::int64_t snapshot_every,
                  std::int64_t n_steps, ProgressLine* progress);
  void operator()(const fem::StepView& view);

 private:
  std::string directory_;
  std::int32_t monitor_;
  std::int64_t snapshot_every_, n_steps_;
  ProgressLine* progress_;
  std::unique_ptr<CsvWriter> monitor_csv_, energy_csv_;
  PvdCollection pvd_;
  int snapshot_ = 0;
  double start_seconds_ = 0.0;
};

/// One mesh snapshot: hexahedra with point fields displacement and velocity.
void write_mesh_vtu(const std::string& path, const fem::Mesh& mesh, const std::vector<double>& displacement,
                    const std::vector<double>& velocity);

}  // namespace pdamp::io
